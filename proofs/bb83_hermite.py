"""BB83 §5, §5.4, §5.6: the quintic Hermite interpolant E26 of the joint values.

The interpolant is derived, not typed: the polynomial of degree 5 whose value is
``alpha_{i-1}`` at ``u = 0`` and ``alpha_i`` at ``u = 1`` and whose first and
second derivatives vanish at both ends (:func:`quintic_hermite` solves the six
linear conditions). The printed expanded, bracketed and nested (§5.6) forms,
the printed constraint equations, the printed derivative (§5.4) and the printed
midpoint value are compared with it exactly.

Range (``E26-range``): if ``P(u) = alpha_{i-1} w_0(u) + alpha_i w_1(u)`` with
``w_0 + w_1 = 1`` and ``0 <= w_1(u) <= 1`` on ``[0, 1]``, then ``P(u)`` is a convex
combination of the two joint values, hence in ``[min alpha, max alpha]``. The
bound on ``w_1`` is certified exactly by its Bernstein coefficients on ``[0, 1]``
(a polynomial lies in the convex hull of its Bernstein coefficients), and
independently by ``w_1(0) = 0``, ``w_1(1) = 1`` and ``w_1' = c u^2 (1-u)^2`` with ``c > 0``.
"""

from __future__ import annotations

import sympy

from betaverify.claims import claim, holds, refuted, undecided
from betaverify.checks import compare_forms
from betaverify.symbolic import format_point
from betaverify.symbolic.continuous import quintic_hermite

u = sympy.Symbol("u")
alpha_im1, alpha_i, alpha_ip1 = sympy.symbols("alpha_im1 alpha_i alpha_ip1")
COEFFS = sympy.symbols("Ha Hb Hc Hd He Hf")


def derived_e26() -> sympy.Expr:
    """E26 derived from its six end conditions."""
    return quintic_hermite(alpha_im1, alpha_i)


@claim("BB83:E26", section="5", label="E26", uses=["E26"],
       title="E26 (expanded and bracketed) is the quintic with end values alpha_{i-1}, alpha_i and zero first and second end derivatives")
def e26(ctx):
    entry = ctx.entry("E26")
    derived = derived_e26()
    return compare_forms(
        {n: entry.expr(n) for n in ("expanded", "bracketed")},
        {n: derived for n in ("expanded", "bracketed")},
        domains=ctx.domains(),
        method="six linear end conditions on a general quintic solved exactly; printed minus derived expanded to 0 in Q[alpha, u]",
        what="E26",
        printed_latex={n: entry.latex(n) for n in ("expanded", "bracketed")},
    )


def _condition_residuals() -> dict[str, sympy.Expr]:
    """``required value - H^{(k)}(at)`` for the general quintic ``H = a + b u + ... + f u^5``."""
    h = sum(c * u**k for k, c in enumerate(COEFFS))
    required = {(0, 0): alpha_im1, (0, 1): alpha_i}
    out = {}
    for order in range(3):
        for at in (0, 1):
            value = required.get((order, at), sympy.Integer(0))
            out[f"d{order}_at{at}"] = value - sympy.diff(h, u, order).subs(u, at)
    return out


@claim("BB83:E26-constraints", section="5", label="E26 (constraints)", uses=["E26-constraints"],
       title="the six printed end conditions are the derivatives of a + bu + ... + fu^5 at 0 and 1 set to the required values")
def e26_constraints(ctx):
    entry = ctx.entry("E26-constraints")
    derived = _condition_residuals()
    return compare_forms(
        {n: entry.equation(n) for n in derived},
        derived,
        domains=ctx.domains(),
        method="each condition 'value = H^(k)(end)' differentiated from the general quintic and compared exactly as lhs - rhs",
        what="E26 end conditions",
    )


@claim("BB83:E26-factored", section="5.6", label="E26 (factored)", uses=["E26-factored"],
       title="the nested form alpha_{i-1} + (alpha_i - alpha_{i-1})[10 + (6u - 15)u]u^3 equals E26")
def e26_factored(ctx):
    entry = ctx.entry("E26-factored")
    return compare_forms(
        {"H": entry.expr("H")},
        {"H": derived_e26()},
        domains=ctx.domains(),
        method="exact identity in Q[alpha, u] against the quintic derived from its end conditions",
        what="E26 nested form",
        printed_latex={"H": entry.latex("H")},
    )


@claim("BB83:5.4-hermite-derivative", section="5.4", label="E26 (derivative)", uses=["5.4-hermite"],
       title="the u-derivative of E26 is 30(alpha_i - alpha_{i-1})u^2(1-u)^2 (and the restated E26 equals the derived one)")
def hermite_derivative(ctx):
    entry = ctx.entry("5.4-hermite")
    derived = derived_e26()
    slope = sympy.diff(derived, u)
    outcome = compare_forms(
        {"beta": entry.expr("beta"), "derivative": entry.expr("derivative")},
        {"beta": derived, "derivative": slope},
        domains=ctx.domains(),
        method="derivative of the quintic derived from its end conditions; exact identity in Q[alpha, u]",
        what="§5.4 form of E26 and its derivative",
        printed_latex={n: entry.latex(n) for n in ("beta", "derivative")},
    )
    if outcome.verdict.value != "holds":
        return outcome
    return holds(
        outcome.method,
        outcome.summary + "; zeros only at u = 0, 1, each of even multiplicity, so the slope keeps one sign on [0, 1]",
        printed=dict(outcome.printed),
        derived={"derivative": sympy.factor(slope)},
        evidence={"roots of the slope in u (multiplicity)": str(sympy.roots(sympy.Poly(slope, u)))},
    )


@claim("BB83:5.4-hermite-midpoint", section="5.4", label="E26 at u = 0.5", uses=["5.4-hermite"],
       title="the printed value of the interpolated beta at u = 0.5 as the mean of two joint values")
def hermite_midpoint(ctx):
    entry = ctx.entry("5.4-hermite")
    at = entry.parameter("u_mid")
    return compare_forms(
        {"midpoint": entry.expr("midpoint")},
        {"midpoint": sympy.expand(derived_e26().subs(u, at))},
        domains=ctx.domains(),
        method=f"the quintic derived from its end conditions evaluated exactly at u = {at}",
        what="E26 at the midpoint",
        printed_latex={"midpoint": entry.latex("midpoint")},
    )


def bernstein_coefficients(p: sympy.Expr, var: sympy.Symbol = u) -> list[sympy.Rational]:
    """Bernstein coefficients on ``[0, 1]`` of the polynomial ``p`` in its own degree:
    ``b_k = sum_{j <= k} C(k, j) / C(n, j) a_j`` for ``p = sum_j a_j var^j``."""
    poly = sympy.Poly(p, var)
    n = poly.degree()
    a = [poly.coeff_monomial(var**j) for j in range(n + 1)]
    return [sum(sympy.binomial(k, j) / sympy.binomial(n, j) * a[j] for j in range(k + 1)) for k in range(n + 1)]


def range_certificate(printed: sympy.Expr):
    """Decide whether ``printed`` (in alpha_{i-1}, alpha_i, u) stays between the two alphas on [0, 1].

    Returns:
        ``("holds", evidence)``, ``("fails", witness)`` or ``("open", reason)``.
    """
    poly = sympy.Poly(sympy.expand(printed), alpha_im1, alpha_i)
    if poly.total_degree() > 1 or poly.coeff_monomial(1) != 0:
        # Not a weighted combination of the alphas: at alpha = 0 the value must be 0.
        rest = sympy.expand(printed.subs({alpha_im1: 0, alpha_i: 0}))
        for k in range(65):
            if rest.subs(u, sympy.Rational(k, 64)) != 0:
                return "fails", {alpha_im1: 0, alpha_i: 0, u: sympy.Rational(k, 64)}
        return "open", "the printed form is not linear in the alphas"
    w0 = poly.coeff_monomial(alpha_im1)
    w1 = poly.coeff_monomial(alpha_i)
    total = sympy.expand(w0 + w1 - 1)
    if total != 0:
        for k in range(65):
            t = sympy.Rational(k, 64)
            if total.subs(u, t) != 0:
                return "fails", {alpha_im1: 1, alpha_i: 1, u: t}
    bern = bernstein_coefficients(w1)
    if all(0 <= b <= 1 for b in bern):
        slope = sympy.factor(sympy.diff(w1, u))
        return "holds", {
            "weights": f"$P = \\alpha_{{i-1}} (1 - s) + \\alpha_i s$, $s = {sympy.latex(sympy.factor(w1))}$",
            "Bernstein coefficients of s on [0,1]": ", ".join(sympy.latex(b) for b in bern) + " (all in [0, 1])",
            "slope certificate": f"$s(0) = {w1.subs(u, 0)}$, $s(1) = {w1.subs(u, 1)}$, $s' = {sympy.latex(slope)}$",
        }
    for k in range(257):
        t = sympy.Rational(k, 256)
        value = w1.subs(u, t)
        if value < 0 or value > 1:
            return "fails", {alpha_im1: 0, alpha_i: 1, u: t}
    return "open", "Bernstein coefficients leave [0, 1] but no rational sample point leaves the range"


@claim("BB83:E26-range", section="5.4", label="E26 (range)", uses=["E26"],
       title="for u in [0, 1], E26 stays between alpha_{i-1} and alpha_i (so beta_i >= 0 when the alphas are)")
def e26_range(ctx):
    entry = ctx.entry("E26")
    printed = entry.expr("expanded")
    status, data = range_certificate(printed)
    method = "exact convex-combination certificate: weights summing to 1, Bernstein coefficients of the weight in [0, 1]"
    if status == "holds":
        return holds(method, "E26 is a convex combination of alpha_{i-1}, alpha_i for every u in [0, 1] (exact certificate)",
                     printed={"expanded": entry.latex("expanded")}, evidence=data)
    if status == "fails":
        value = sympy.expand(printed.subs(data))
        return refuted(method, f"the printed E26 leaves the range of the alphas: value {value} at the witness",
                       witness={"point": format_point(data), "value": value},
                       printed={"expanded": entry.latex("expanded")})
    return undecided(data)
