"""BB83 §5 and program P5: C2 betas do not give G2 curves.

P5 interpolates the betas with the quintic whose value is ``p1`` at ``u = 0``
and ``p2`` at ``u = 1`` and whose first and second derivatives are ``d1u`` and
``d2u`` at *both* ends. The interpolant is derived here from those six
conditions (:func:`hermite_interpolant`); the printed listing kept only its
``u^3``, ``u^4``, ``u^5`` terms, which are compared with the derived ones.

Reading of P5 (documented in the transcription note): ``d1lft`` is the first
u-derivative at ``u = 1`` of the left segment ``v0 b_{-2} + v1 b_{-1} + v2 b_0 +
v3 b_1`` whose betas end at the joint values (alcc = 5, a2cc = 2); ``d1rgh`` the
derivative at ``u = 0`` of the right segment ``v1 b_{-2} + v2 b_{-1} + v3 b_0 + v4
b_1`` whose betas start there. Only ``v1, v2, v3`` appear because

* ``b_{-2} = 2 beta1^3 (1-u)^3 / delta`` has a triple zero at ``u = 1`` and
  ``b_1 = 2u^3/delta`` a triple zero at ``u = 0`` *whatever* ``beta(u)`` is, so
  they and their first derivatives vanish at those ends (v0, v4 drop out);
* a first derivative at the joint needs only the 1-jet ``(beta, beta')`` there,
  which the end conditions fix to ``(alpha_joint, d1u)`` independently of the far
  joint's alpha (alml, a2ml, alpl, a2pl drop out) and of ``d2u``.

The check computes with v0, v4, the far alphas and d2u symbolic and proves this.

Numbers: for each printed decimal ``p`` with ``d`` decimals, the exact value
``s sqrt(r)`` (``r`` rational) rounds to ``p`` iff ``|sqrt(r) - |p|| <= h``,
``h = 10^-d / 2``, decided by the exact inequalities ``(|p| - h)^2 <= r <= (|p| + h)^2``.
The same quantities are also computed in IEEE float64 in the program's order
(float, sum of squares, sqrt, divide) for comparison.

§5 prose: linear, cubic Hermite (zero end slopes: our choice, the paper does not
say) and quintic Hermite with constant nonzero end derivatives (P5's d1u, d2u)
each fail G2. For exact data the order of geometric continuity reached at the
joint is computed exactly: G0 (positions), G1 (unit tangents: ``a x b = 0``,
``a.b > 0``), G2 (curvature vectors ``K = dT/ds``, rational).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import mpmath
import sympy

from betaverify.claims import claim, erratum, holds, refuted, undecided
from betaverify.checks import compare_forms
from betaverify.symbolic import sides_at
from betaverify.symbolic.continuous import hermite_interpolant
from betaverify.symbolic.geometry import (
    cross,
    curve_jet,
    curvature_vector,
    dot,
    g2_rule,
    interpolant_from,
    joint_residuals,
)

u = sympy.Symbol("u")
p1, p2, d1u, d2u = sympy.symbols("p1 p2 d1u d2u")
v0, v1, v2, v3, v4 = sympy.symbols("v0 v1 v2 v3 v4")
alml, alpl, a2ml, a2pl = sympy.symbols("alml alpl a2ml a2pl")


def end_derivative_hermite(d1: sympy.Expr, d2: sympy.Expr) -> sympy.Expr:
    """The quintic in ``u`` with value ``p1`` at 0, ``p2`` at 1, first derivative ``d1``
    and second derivative ``d2`` at both ends."""
    return hermite_interpolant([(0, 0, p1), (0, 1, p2), (1, 0, d1), (1, 1, d1), (2, 0, d2), (2, 1, d2)])


@claim("BB83:P5-hermite", section="Appendix", label="P5 (Hermite)", uses=["P5-hermite"],
       title="the surviving u^3, u^4, u^5 terms of P5's Hermite match the quintic with end derivatives d1u, d2u")
def p5_hermite(ctx):
    entry = ctx.entry("P5-hermite")
    derived = sympy.Poly(end_derivative_hermite(d1u, d2u), u)
    top = sum(derived.coeff_monomial(u**k) * u**k for k in range(3, 6))
    lost = sum(derived.coeff_monomial(u**k) * u**k for k in range(3))
    outcome = compare_forms(
        {"fragment": entry.expr("fragment")},
        {"fragment": top},
        domains=ctx.domains(),
        method="six end conditions (p1, p2; d1u, d2u at both ends) solved exactly; printed terms compared "
        "with the derived u^3..u^5 part in Q[p1, p2, d1u, d2u, u]",
        what="P5 Hermite (surviving terms)",
        printed_latex={"fragment": entry.latex("fragment")},
    )
    if outcome.verdict.value != "holds":
        return outcome
    return holds(
        outcome.method,
        "the three surviving terms agree exactly with the derived quintic; the lost leading terms are forced to be "
        "p1 + d1u u + d2u u^2/2 by the conditions at u = 0",
        printed=dict(outcome.printed),
        derived={"quintic": sympy.collect(derived.as_expr(), u), "lost terms (u^0..u^2)": lost},
    )


def joint_first_derivatives(entry) -> dict[str, object]:
    """Left (u = 1) and right (u = 0) first derivatives at the P5 joint, derived.

    Far vertices, far alphas and ``d2u`` are kept symbolic so their absence from the
    result is proved, not assumed.
    """
    alcc, a2cc, d1 = entry.parameter("alcc"), entry.parameter("a2cc"), entry.parameter("d1u")
    interp = interpolant_from(end_derivative_hermite(d1, d2u), p1, p2)
    left = curve_jet([v0, v1, v2, v3, alml, alcc, a2ml, a2cc], sympy.Integer(1), interp)[0][1]
    right = curve_jet([v1, v2, v3, v4, alcc, alpl, a2cc, a2pl], sympy.Integer(0), interp)[0][1]
    d2 = entry.parameter("d2u")
    return {
        "d1lft": sympy.expand(sympy.cancel(left.subs(d2u, d2))),
        "d1rgh": sympy.expand(sympy.cancel(right.subs(d2u, d2))),
        "free": {"d1lft": left.free_symbols, "d1rgh": right.free_symbols},
    }


def _derivative_claim(ctx, key: str, names: Sequence[str], what: str):
    entry = ctx.entry(key)
    derived = joint_first_derivatives(entry)
    outcome = compare_forms(
        {n: entry.expr(n) for n in names},
        {n: derived[n] for n in names},
        domains=ctx.domains(),
        method="E17 basis derived from E16, betas by the quintic derived from P5's end conditions; first derivative "
        "at the joint by the chain rule with v0, v4, far alphas and d2u symbolic; exact identity in Q[v1, v2, v3]",
        what=what,
        printed_latex={n: entry.latex(n) for n in names},
    )
    free = {n: ", ".join(sorted(s.name for s in derived["free"][n])) for n in names}
    evidence = {f"symbols left in {n} (v0, v4, far alphas, d2u absent)": free[n] for n in names}
    evidence["why v0 and v4 drop out"] = (r"$b_{-2} = 2 \beta_1^3 (1-u)^3/\delta$ vanishes to third order at $u = 1$ and "
                                          r"$b_1 = 2u^3/\delta$ at $u = 0$, for any $\beta(u)$")
    evidence["why far alphas drop out"] = "beta(joint) and beta'(joint) = d1u are fixed by the end conditions alone"
    return type(outcome)(**{**outcome.__dict__, "evidence": outcome.evidence + tuple(evidence.items())})


@claim("BB83:P5-d1lft", section="Appendix", label="P5 (d22)", uses=["P5-run1"],
       title="the printed exact left first derivative at the joint of the P5 counter-example (d22)")
def p5_d1lft(ctx):
    return _derivative_claim(ctx, "P5-run1", ["d1lft"], "P5 d1lft")


@claim("BB83:P5-d1rgh", section="Appendix", label="P5 (d23)", uses=["P5-run1"],
       title="the printed exact right first derivative at the joint of the P5 counter-example (d23)")
def p5_d1rgh(ctx):
    return _derivative_claim(ctx, "P5-run1", ["d1rgh"], "P5 d1rgh")


@claim("BB83:P5-control", section="Appendix", label="P5 (d38, d39)", uses=["P5-run0"],
       title="the printed exact left and right first derivatives of the zero-derivative control run of P5 (d38, d39)")
def p5_control(ctx):
    return _derivative_claim(ctx, "P5-run0", ["d1lft", "d1rgh"], "P5 control run")


# ------------------------------------------------------------------------------------ numbers

NUMBER_NAMES = ("lbot", "ld1", "ld2", "rbot", "rd1", "rd2")


def exact_quantities(lsd, rsd) -> dict[str, tuple[int, sympy.Rational]]:
    """Each printed quantity as ``(sign, square)``: the value is ``sign * sqrt(square)``."""
    out = {}
    for side, (x, y) in (("l", lsd), ("r", rsd)):
        n2 = x**2 + y**2
        out[f"{side}bot"] = (1, n2)
        out[f"{side}d1"] = (int(sympy.sign(x)), x**2 / n2)
        out[f"{side}d2"] = (int(sympy.sign(y)), y**2 / n2)
    return out


def float64_pipeline(lsd, rsd) -> dict[str, float]:
    """The program's float steps in IEEE double: float(), x^2 + y^2, sqrt, x / bot."""
    out = {}
    for side, (x, y) in (("l", lsd), ("r", rsd)):
        fx, fy = float(Fraction(int(x.p), int(x.q))), float(Fraction(int(y.p), int(y.q)))
        bot = math.sqrt(fx**2 + fy**2)
        out[f"{side}bot"], out[f"{side}d1"], out[f"{side}d2"] = bot, fx / bot, fy / bot
    return out


def rounds_to(printed, sign: int, square: sympy.Rational) -> bool:
    """Whether ``sign * sqrt(square)`` rounds to the printed decimal (exact test)."""
    h = sympy.Rational(1, 2 * 10**printed.decimals)
    p = abs(printed.value)
    if printed.value != 0 and int(sympy.sign(printed.value)) != sign:
        return False
    low = max(p - h, 0)
    return low**2 <= square <= (p + h) ** 2


def _matching_digits(a: str, b: str) -> int:
    """Leading significant digits two decimal strings share."""
    da = a.lstrip("-").replace(".", "").lstrip("0")
    db = b.lstrip("-").replace(".", "").lstrip("0")
    k = 0
    for x, y in zip(da, db):
        if x != y:
            break
        k += 1
    return k


def _sixteen_digits(x: float) -> str:
    """``x`` to 16 significant digits, trailing zeros dropped (the printed style)."""
    text = f"{x:.16g}"
    if "e" not in text and "." in text:
        text = text.rstrip("0").rstrip(".")
    return text


def _points(entry):
    m = entry.matrix("points")
    return [tuple(m.row(k)) for k in range(m.rows)]


def _tangent_claim(ctx, key: str, expect_equal: bool):
    entry = ctx.entry(key)
    derived = joint_first_derivatives(entry)
    pts = _points(entry)
    coords = [{v1: pts[0][c], v2: pts[1][c], v3: pts[2][c]} for c in range(2)]
    lsd = tuple(sympy.Rational(derived["d1lft"].subs(c)) for c in coords)
    rsd = tuple(sympy.Rational(derived["d1rgh"].subs(c)) for c in coords)
    exact = exact_quantities(lsd, rsd)
    doubles = float64_pipeline(lsd, rsd)
    mpmath.mp.dps = 40
    wrong, evidence, float_mismatch = [], {}, 0
    for name in NUMBER_NAMES:
        printed = entry.number(name)
        sign, square = exact[name]
        ok = rounds_to(printed, sign, square)
        hp = mpmath.mpf(sign) * mpmath.sqrt(mpmath.mpf(square.p) / square.q)
        # The program prints 16 significant digits and drops trailing zeros; render the double that way.
        shown = _sixteen_digits(doubles[name])
        d_ok = shown == printed.text
        evidence[name] = (f"printed {printed.text}; exact {mpmath.nstr(hp, 22)} "
                          f"({'rounds to every printed digit' if ok else 'does NOT round to the printed digits'}); "
                          f"IEEE float64 in program order {doubles[name]!r}, 16 digits {shown} "
                          f"({'same as printed' if d_ok else f'differs from printed after {_matching_digits(shown, printed.text)} significant digits'})")
        float_mismatch += not d_ok
        if not ok:
            wrong.append((name, printed, hp))
    c = cross(lsd, rsd)[2]
    same = c == 0 and dot(lsd, rsd) > 0
    evidence["left derivative (exact)"] = sympy.Matrix(lsd).T
    evidence["right derivative (exact)"] = sympy.Matrix(rsd).T
    evidence["cross product z (exact)"] = c
    evidence["points"] = f"v1, v2, v3 = {pts}"
    method = ("derived joint derivatives evaluated exactly at the printed points; each printed decimal certified by "
              "exact rational bounds on the square of the value; mpmath (40 digits) and IEEE float64 shown")
    tangents = "identical" if same else "different"
    if wrong:
        return erratum(
            method, f"printed {', '.join(n for n, _, _ in wrong)} not the correctly rounded value",
            correction={n: mpmath.nstr(hp, len(p.text)) for n, p, hp in wrong},
            witness={n: sides_at("", p.text, mpmath.nstr(hp, 25), other_name="exact") for n, p, hp in wrong},
            evidence=evidence,
        )
    if same != expect_equal:
        return refuted(method, f"the unit tangents are {tangents}, contrary to the program's comment",
                       witness={"cross product z": c, "points": str(pts)}, evidence=evidence)
    return holds(method, f"all 6 printed numbers are the correctly rounded exact values (IEEE float64 in program order "
                 f"gives {6 - float_mismatch} of 6); unit tangents exactly {tangents} (cross product {c})", evidence=evidence)


@claim("BB83:P5-tangents", section="Appendix", label="P5 (d32-d37)", uses=["P5-run1"],
       title="for (-2,4), (-3,2), (1,1) the printed lengths and unit tangents; left and right tangents differ")
def p5_tangents(ctx):
    return _tangent_claim(ctx, "P5-run1", expect_equal=False)


@claim("BB83:P5-control-tangents", section="Appendix", label="P5 (d48-d53)", uses=["P5-run0"],
       title="with zero end derivatives the printed lengths and unit tangents; left and right tangents agree")
def p5_control_tangents(ctx):
    return _tangent_claim(ctx, "P5-run0", expect_equal=True)


# ------------------------------------------------------------------------------------ §5 prose

#: Candidate exact data: five 2-D vertices (P5's points in the middle) and joint values
#: (alpha1, alpha2) at the left, centre and right joints.
CANDIDATES = [
    {"vertices": [(0, 0), (-2, 4), (-3, 2), (1, 1), (2, -1)], "alpha1": (1, 5, 2), "alpha2": (0, 2, 1)},
    {"vertices": [(0, 0), (1, 2), (3, 3), (5, 2), (6, 0)], "alpha1": (2, 1, 3), "alpha2": (1, 0, 4)},
    {"vertices": [(1, 0), (0, 2), (2, 5), (6, 4), (7, 1)], "alpha1": (1, 3, 1), "alpha2": (3, 1, 0)},
]


#: Degrees of the two-point interpolants :func:`scheme_interpolant` builds (end derivatives of orders 0..k).
HERMITE_DEGREES = (1, 3, 5)


def scheme_interpolant(degree: int, d1: sympy.Expr = 0, d2: sympy.Expr = 0) -> sympy.Expr:
    """Interpolant in ``p1, p2, u`` of the given degree: end values, then first-derivative
    conditions ``d1`` at both ends (degree >= 3), then second ``d2`` (degree >= 5)."""
    conditions = [(0, 0, p1), (0, 1, p2)]
    if degree >= 3:
        conditions += [(1, 0, sympy.sympify(d1)), (1, 1, sympy.sympify(d1))]
    if degree >= 5:
        conditions += [(2, 0, sympy.sympify(d2)), (2, 1, sympy.sympify(d2))]
    if degree not in HERMITE_DEGREES:
        raise ValueError(f"degree {degree}: expected 1, 3 or 5 (values, slopes, second derivatives)")
    return hermite_interpolant(conditions)


def continuity_order(interpolant: sympy.Expr, data: dict) -> dict[str, object]:
    """Exact G0/G1/G2 status at the joint for 2-D data, with the jets."""
    interp = interpolant_from(interpolant, p1, p2)
    (al, ac, ar), (bl, bc, br) = data["alpha1"], data["alpha2"]
    verts = data["vertices"]
    # One symbolic-vertex jet per side (the jets are linear in the vertices), then both coordinates.
    sym = sympy.symbols("w0:5")
    left_jet = curve_jet([*sym[0:4], al, ac, bl, bc], sympy.Integer(1), interp)[0]
    right_jet = curve_jet([*sym[1:5], ac, ar, bc, br], sympy.Integer(0), interp)[0]
    coords = [dict(zip(sym, (sympy.Integer(v[c]) for v in verts))) for c in range(2)]
    lj = [tuple(sympy.Rational(left_jet[k].subs(x)) for x in coords) for k in range(3)]
    rj = [tuple(sympy.Rational(right_jet[k].subs(x)) for x in coords) for k in range(3)]
    g0 = lj[0] == rj[0]
    g1 = g0 and cross(lj[1], rj[1])[2] == 0 and dot(lj[1], rj[1]) > 0
    kl, kr = curvature_vector(lj[1], lj[2]), curvature_vector(rj[1], rj[2])
    g2 = g1 and tuple(kl) == tuple(kr)
    order = 2 if g2 else 1 if g1 else 0 if g0 else -1
    return {"order": order, "left": lj, "right": rj, "K": (kl, kr)}


def degree_scheme_fails(degree: int, name: str, choice: str, d1: sympy.Expr = 0, d2: sympy.Expr = 0):
    """:func:`scheme_fails` for the interpolant of the printed ``degree`` (:func:`scheme_interpolant`
    with ``d1``, ``d2``); open for a degree that no two-point interpolant with the same derivative
    orders at both ends has, since the scheme it names is then not determined."""
    if degree not in HERMITE_DEGREES:
        return undecided(f"{name}: the printed degree {degree} is not that of a two-point interpolant matching "
                         f"derivatives of orders 0..k at both ends (degree 2k + 1: {', '.join(map(str, HERMITE_DEGREES))}), "
                         "so the scheme it names is not determined")
    return scheme_fails(scheme_interpolant(degree, d1, d2), name, choice)


def scheme_fails(interpolant: sympy.Expr, name: str, choice: str):
    """holds with an exact witness if some candidate data break G2; else decide by the symbolic E13-E15 residuals."""
    method = (f"{name} betas (derived from end conditions: {choice}) in the derived E17 basis; jets at the joint "
              "exact; G1 by cross and dot product of the first derivatives, G2 by the exact curvature vector dT/ds")
    for data in CANDIDATES:
        status = continuity_order(interpolant, data)
        if status["order"] < 2:
            fails = {0: "G1", 1: "G2", -1: "G0"}[status["order"]]
            lj, rj = status["left"], status["right"]
            kl, kr = status["K"]
            return holds(method, f"{name}: exact witness where {fails} is the first order that fails at the joint", evidence={
                "interpolant": sympy.collect(sympy.expand(interpolant), u),
                "witness vertices v0..v4": str(data["vertices"]),
                "witness alpha1 (left, centre, right joint)": str(data["alpha1"]),
                "witness alpha2 (left, centre, right joint)": str(data["alpha2"]),
                "first failing order": fails,
                "Q_{i-1}(1), Q_i(0)": f"{lj[0]}, {rj[0]}",
                "Q_{i-1}'(1), Q_i'(0)": f"{lj[1]}, {rj[1]}",
                "cross product z of the tangents": cross(lj[1], rj[1])[2],
                "K left, K right": f"{tuple(kl)}, {tuple(kr)}",
            })
    symbols = sympy.symbols("V0:5 A0:3 B0:3")
    V, A, B = symbols[:5], symbols[5:8], symbols[8:]
    result = joint_residuals(interpolant_from(interpolant, p1, p2), g2_rule,
                             [*V[0:4], A[0], A[1], B[0], B[1]], [*V[1:5], A[1], A[2], B[1], B[2]])
    if all(r == 0 for r in result["residuals"]):
        return refuted(method, f"{name}: G2 holds for every candidate, and E13-E15 hold identically",
                       witness={"every vertex and alpha": "E13-E15 residuals cancel to 0 for symbolic data",
                                "candidates tried": str(CANDIDATES)})
    return undecided(f"{name}: no candidate data break G2 and E13-E15 do not hold identically")


@claim("BB83:5-linear-fails", section="5", label="§5 (linear)", uses=["5-other-schemes"],
       title="linear interpolation of the betas does not preserve G2 (exact witness)")
def linear_fails(ctx):
    entry = ctx.entry("5-other-schemes")
    return degree_scheme_fails(int(entry.parameter("linear_degree")), "linear interpolation", "end values only")


@claim("BB83:5-cubic-hermite-fails", section="5", label="§5 (cubic Hermite)", uses=["5-other-schemes"],
       title="cubic Hermite interpolation of the betas (zero end slopes) does not preserve G2 (exact witness)")
def cubic_fails(ctx):
    entry = ctx.entry("5-other-schemes")
    return degree_scheme_fails(int(entry.parameter("cubic_degree")), "cubic Hermite",
                               "end values, zero first derivatives at both ends (our choice)")


@claim("BB83:5-quintic-constant-derivative-fails", section="5", label="§5 (quintic, constant derivatives)",
       uses=["5-other-schemes", "P5-run1"],
       title="quintic Hermite with constant nonzero end derivatives (P5's d1u = 5, d2u = 3) does not preserve G2")
def quintic_fails(ctx):
    entry, run = ctx.entry("5-other-schemes"), ctx.entry("P5-run1")
    d1, d2 = run.parameter("d1u"), run.parameter("d2u")
    return degree_scheme_fails(int(entry.parameter("quintic_degree")), "quintic Hermite with constant end derivatives",
                               f"end values, first derivative {d1} and second derivative {d2} at both ends (P5's values)", d1, d2)
