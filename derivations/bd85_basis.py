"""BD85, derivation of the Beta2-spline basis: the G2 system with beta1 = 1 solved
exactly to the coefficient matrix C (E11), the basis functions (E12) and gamma (E13)."""

import sympy

from betaverify.claims import claim
from betaverify.checks import compare_forms
from betaverify.symbolic import SEGMENT_NAMES, SEGMENTS, beta2_basis, coefficient_matrix

u, beta2 = sympy.symbols("u beta2")
METHOD = "G2 system with beta1 = 1 (BD85 E8-E10 as joint rules) plus normalisation, solved exactly over QQ(beta2)"


def derived_gamma() -> sympy.Expr:
    """1 / (the monic least common denominator of all derived coefficients)."""
    coefficients = coefficient_matrix(beta2_basis())
    denominator = sympy.lcm_list([sympy.fraction(sympy.cancel(c))[1] for c in coefficients])
    return 1 / sympy.Poly(denominator, beta2).monic().as_expr()


@claim("BD85:E13", section="Derivation of the Beta2-spline basis functions", label="E13", uses=["E13"],
       title="gamma = 1/(beta2 + 12) is the common factor of the Beta2-spline basis")
def e13(ctx):
    entry = ctx.entry("E13")
    return compare_forms(
        {"gamma": entry.expr("gamma")},
        {"gamma": derived_gamma()},
        domains=ctx.domains(),
        method=METHOD + "; gamma is 1 over the monic common denominator of the coefficients",
        what="E13",
    )


@claim("BD85:E11", section="Derivation of the Beta2-spline basis functions", label="E11", uses=["E11"],
       title="the coefficient matrix C(beta2) of the Beta2-spline basis")
def e11(ctx):
    printed = ctx.entry("E11").matrix("C")
    if printed.shape != (4, 4):
        raise ValueError(f"E11 must be a 4x4 matrix, the transcription has shape {printed.shape}")
    derived = coefficient_matrix(beta2_basis())
    names = [f"C[{g},{r}]" for g in range(4) for r in SEGMENTS]
    return compare_forms(
        {n: printed[k // 4, k % 4] for k, n in enumerate(names)},
        {n: derived[k // 4, k % 4] for k, n in enumerate(names)},
        domains=ctx.domains(),
        method=METHOD + "; compared entry by entry (row g = power of u, column = b_-2 .. b_1)",
        what="E11",
    )


@claim("BD85:E12", section="Derivation of the Beta2-spline basis functions", label="E12", uses=["E12"],
       title="the Beta2-spline basis functions b_-2 .. b_1")
def e12(ctx):
    entry = ctx.entry("E12")
    return compare_forms(
        {n: entry.expr(n) for n in SEGMENT_NAMES.values()},
        {SEGMENT_NAMES[r]: b for r, b in beta2_basis().items()},
        domains=ctx.domains(),
        method=METHOD,
        what="E12",
        printed_latex={n: entry.latex(n) for n in SEGMENT_NAMES.values()},
        avoid=[beta2 + 12],
    )
