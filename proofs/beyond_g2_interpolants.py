r"""Beyond BB83 §5: exactly which shape interpolants preserve G1 / G2 at a joint.

Setting. At a joint with shape values ``(a1, a2)`` (the alphas), the left segment
``Q_l(u) = sum_r V_{r} b_r(beta1(u), beta2(u), u)`` ends and the right segment
``Q_r`` starts. Only the 2-jets of the interpolants at the joint matter:

    left  (u = 1):  beta1 = a1, beta1' = p1, beta1'' = p2;  beta2 = a2, beta2' = q1, beta2'' = q2
    right (u = 0):  beta1 = a1, beta1' = r1, beta1'' = r2;  beta2 = a2, beta2' = s1, beta2'' = s2

Write ``p = (p1, q1)``, ``p'' = (p2, q2)``, ``r = (r1, s1)``, ``r'' = (r2, s2)``.
Over the five vertices ``V_{i-3} .. V_{i+1}`` the left and right derivatives are
coefficient vectors (the curve is G^k for *all* control polygons iff these
vector identities hold). The curve is **G2 at the joint** iff there are
``B1 > 0`` and ``B2`` with ``Q_r' = B1 Q_l'`` and ``Q_r'' = B1^2 Q_l'' + B2 Q_l'``
(for planar or spatial polygons, ``B1, B2`` depending on the vertices would be
forced to be constants by choosing vertices making ``Q_l'`` and any other
coefficient functional independent, so constants lose nothing).

Key lemma (the *joint-slide identity*, :data:`joint_slide`). Let ``F_u`` be the
uniform tangent coefficient vector at ``u = 1`` and ``G_j = d/dbeta_j`` of the
joint-position coefficient vector (the same from both sides, because E13 holds
identically in the betas). With ``w = (a1 + 1, 3 a2 + 2 - 2 a1^2)``,

    F_u + w_1 G_1 + w_2 G_2 = 0,        det[G_1, G_2] = -12 a1^2 / delta^3,

so ``G_1, G_2`` are a basis of the (2-dimensional) space where all derivative
coefficient vectors live, and moving the betas along ``-w`` slides the joint
along its tangent. In these coordinates ``Q_l' = (p - w).G`` and
``Q_r' = (r - a1 w).G``, which gives at once (:data:`g1_joint`, :data:`g2_geometric`):

* G1 with the joint beta1 (E14 with ``B1 = a1``)  iff  ``r = a1 p``;
* G1 (some ``B1 > 0``)  iff  ``r - a1 w = B1 (p - w)``, ``p != w``
  (``p = w`` makes ``Q_l' = 0`` for every polygon);
* E14 + E15 with the joint ``(a1, a2)``  iff  ``r = a1 p`` and
  ``r'' = a1^2 p'' + a2 p + 2 a1 p1 w`` (:data:`g2_joint`);
* G2  iff  ``r - a1 w = B1 (p - w)`` and ``r'' = B1^2 p'' + B2 (p - w) - E(p, B1)``
  with the explicit ``E`` of :func:`stated_E`.

BB83's choice ``p = p'' = r = r'' = 0`` is the special case ``B1 = a1, B2 = a2``.
A scheme with nonzero end derivatives (Catmull-Rom slopes, :data:`g2_scheme`)
preserves G2 by the same exact identity with symbolic alphas and vertices.

The statements (``W``, the conditions, ``E``) are typed here as the theorem; the
checks derive the jets from the E16 solution by the chain rule and prove the
statements as exact identities, so a wrong statement is refuted with a witness.
"""

from __future__ import annotations

from functools import lru_cache

import sympy

from betaverify.claims import claim, holds, refuted
from betaverify.symbolic import beta_spline_basis, beta_spline_denominator
from betaverify.symbolic.continuous import hermite_interpolant
from betaverify.symbolic.geometry import jet, joint_coefficient_jets, left_coefficients, right_coefficients

__all__ = ["SUMMARY", "stated_E", "stated_w"]

u, beta1, beta2 = sympy.symbols("u beta1 beta2")
a1, a2 = sympy.symbols("alpha1 alpha2")
p1, p2, q1, q2, r1, r2, s1, s2 = sympy.symbols("p1 p2 q1 q2 r1 r2 s1 s2")
B1, B2 = sympy.symbols("B1 B2")
V = sympy.symbols("V0:5")  # V_{i-3} .. V_{i+1}, one coordinate (the identities are per coordinate)

SUMMARY = r"""
**What is new here relative to BB83 / BD85.** BB83 §5 shows that zero end derivatives of
the shape interpolants suffice for G2 and leaves open whether nonzero derivatives can
work; §5.4 proves the convex-hull property for $\beta_1, \beta_2 \ge 0$; §6 shows the naive
scheme is not translation invariant. We settle all three exactly.

1. **Joint-slide identity** ([BEYOND:joint-slide](#beyond-joint-slide)). With
   $w = (\alpha_1 + 1,\ 3\alpha_2 + 2 - 2\alpha_1^2)$ the uniform tangent at a joint satisfies
   $F_u + w_1\,\partial_{\beta_1}F + w_2\,\partial_{\beta_2}F = 0$: changing the betas along $-w$
   slides the joint along its tangent, and $\partial_{\beta_1}F, \partial_{\beta_2}F$ span the
   derivative space ($\det = -12\alpha_1^2/\delta^3$).
2. **G1 and G2 conditions** ([BEYOND:G1-joint](#beyond-g1-joint), [BEYOND:G2-joint](#beyond-g2-joint),
   [BEYOND:G2-geometric](#beyond-g2-geometric)). With left/right end derivatives $p, p''$ and $r, r''$ of
   $(\beta_1, \beta_2)$: E14 with the joint $\beta_1$ holds for all polygons iff $r = \alpha_1 p$;
   E14+E15 with the joint $(\alpha_1, \alpha_2)$ iff moreover $r'' = \alpha_1^2 p'' + \alpha_2 p + 2\alpha_1 p_1 w$;
   geometric G2 (some $B_1 > 0$, $B_2$) iff $r - \alpha_1 w = B_1 (p - w)$, $p \ne w$, and
   $r'' = B_1^2 p'' + B_2 (p - w) - E(p, B_1)$ with an explicit quadratic $E$.
3. **A G2 scheme with nonzero derivatives** ([BEYOND:G2-scheme](#beyond-g2-scheme)): quintic Hermite
   interpolants with Catmull-Rom slopes on the left and the scaled data above on the right preserve
   G2 for all alphas and vertices. So the question BB83 leaves open has a positive answer.
4. **The exact convex-hull region** ([BEYOND:hull-region](#beyond-hull-region),
   [BEYOND:hull-witnesses](#beyond-hull-witnesses)): all four E17 segments are nonnegative on $[0, 1]$
   iff $\beta_1 \ge 0$ and $\beta_2 \ge F(\beta_1)$, where $F(\beta_1) = -2\sigma^2$ for $\beta_1 \ge 1$ with
   $\sigma$ the largest root of $2\sigma^3 - (3\beta_1 + 2)\sigma^2 + (\beta_1 + 1)(\beta_1^2 + 1)$, and
   $F(\beta_1) = \beta_1^3 F(1/\beta_1)$ for $\beta_1 \le 1$ ($F(0) = 0$, $F(1) = -8$). BB83's quadrant
   $\beta_2 \ge 0$ is strictly inside; the endpoint condition $\beta_2 \ge -4\beta_1(\beta_1 + 1)$ is not enough.
5. **How wrong the naive scheme is** ([BEYOND:naive-translation](#beyond-naive-translation),
   [BEYOND:naive-bound](#beyond-naive-bound), [BEYOND:naive-bound-both](#beyond-naive-bound-both)):
   $Q(V + t) - Q(V) - t = t\,(\sum_r b_r - 1)$ exactly, so the translation error is $|t|\,|1 - \sum_r b_r|$.
   For alphas within $h$ of the B-spline values, $\sup|1 - \sum_r b_r|$ is enclosed between an exact
   rational witness value and a rigorous interval bound; it grows like $\kappa h$ with
   $\kappa = 1/12$ when only $\alpha_2$ varies, $\kappa \approx 0.48$ when only $\alpha_1$ varies and
   $\kappa \approx 0.56$ when both vary (e.g. tension spread $h = 1/4$: between $0.0208$ and $0.0290$).
"""


def stated_w():
    """The slide direction ``w`` of the theorem."""
    return (a1 + 1, 3 * a2 + 2 - 2 * a1**2)


def stated_E():
    """``E(p, B1)`` of the geometric G2 condition, in ``d = B1 - a1``, ``P = p - w``."""
    w = stated_w()
    d = B1 - a1
    P1, P2 = p1 - w[0], q1 - w[1]
    k = 2 * a1**2 + 2 * a1 + a2
    e1 = -2 * a1 * (a1 + 1) * P1 - (a1 + 1) * k - 2 * d * (a1 * P1 + a2) / a1 + d**2 * (2 * a1**2 * P1 - a2) / a1**2
    m = 2 * a1**2 - 3 * a2 - 2
    e2 = (
        2 * a1 * m * P1
        + k * m
        - 2 * d * (2 * a1**3 * P1 + 3 * a1 * a2 * P1 + 2 * a1 * P1 - 3 * a1**2 * P2
                   + 8 * a1**4 + 4 * a1**3 - 12 * a1**2 * a2 - 4 * a1**2 - 8 * a1 * a2 - 4 * a2) / a1
        - 2 * d**2 * (4 * a1**3 * P1 - 3 * a1**2 * P2 + 4 * a1**4 + 2 * a1**3 - 6 * a1**2 * a2
                      - 2 * a1**2 - 4 * a1 * a2 - 2 * a2) / a1**2
    )
    return (e1, e2)


def stated_g1_joint():
    """``r`` required by E14 with ``B1 = a1``."""
    return (a1 * p1, a1 * q1)


def stated_g2_joint():
    """``r''`` required by E15 with ``(B1, B2) = (a1, a2)`` (given ``r = a1 p``)."""
    w = stated_w()
    return (a1**2 * p2 + a2 * p1 + 2 * a1 * p1 * w[0], a1**2 * q2 + a2 * q1 + 2 * a1 * p1 * w[1])


# ---------------------------------------------------------------------------------------------
# derivation side


@lru_cache(maxsize=None)
def _symbolic_jets():
    """Left/right 2-jets (as coefficient vectors) with symbolic joint data, by the chain rule."""
    return joint_coefficient_jets(((a1, p1, p2), (a2, q1, q2)), ((a1, r1, r2), (a2, s1, s2)))


@lru_cache(maxsize=None)
def _frame():
    """``F_u`` (uniform tangent at u = 1) and ``G_j`` (beta-derivatives of the joint position)."""
    basis = beta_spline_basis()
    at = {beta1: a1, beta2: a2}
    pos = left_coefficients(basis)
    fu = [sympy.cancel(sympy.diff(e, u).subs(u, 1).subs(at)) for e in pos]
    g1 = [sympy.cancel(sympy.diff(e, beta1).subs(u, 1).subs(at)) for e in pos]
    g2 = [sympy.cancel(sympy.diff(e, beta2).subs(u, 1).subs(at)) for e in pos]
    pos_r = right_coefficients(basis)
    g1r = [sympy.cancel(sympy.diff(e, beta1).subs(u, 0).subs(at)) for e in pos_r]
    g2r = [sympy.cancel(sympy.diff(e, beta2).subs(u, 0).subs(at)) for e in pos_r]
    return fu, g1, g2, g1r, g2r


def _dot(coeffs, vertices=V):
    return sum((c * v for c, v in zip(coeffs, vertices)), sympy.Integer(0))


def _numerator(expr):
    return sympy.expand(sympy.fraction(sympy.cancel(sympy.together(expr)))[0])


#: Exact sample values for spot checks (tried in turn; the first gives a defined point).
_SAMPLES = (
    (sympy.Rational(3, 2), sympy.Rational(2, 3), sympy.Integer(2), sympy.Rational(-1, 3), sympy.Integer(3)),
    (sympy.Integer(2), sympy.Rational(1, 5), sympy.Rational(5, 4), sympy.Integer(-2), sympy.Rational(7, 3)),
)


def _nonzero_point(expr, avoid=()):
    """An exact rational point where ``expr`` is defined and nonzero, or ``(None, None)``.

    Evaluates the unexpanded expression at fixed rational points (cheap even when the
    expanded numerator would be huge); the values cycle through each sample tuple.
    """
    expr = sympy.sympify(expr)
    symbols = sorted(expr.free_symbols, key=lambda s: s.name)
    for sample in _SAMPLES:
        for shift in range(3):
            point = {s: sample[(k + shift) % len(sample)] + k for k, s in enumerate(symbols)}
            if any(sympy.sympify(x).xreplace(point) == 0 for x in avoid):
                continue
            value = expr.xreplace(point)
            if value.has(sympy.zoo, sympy.nan) or not value.is_number:
                continue
            if value != 0:
                return point, value
    return None, None


def _delta():
    """delta at the joint: the derived denominator of the basis in ``(a1, a2)``."""
    return beta_spline_denominator().subs({beta1: a1, beta2: a2}, simultaneous=True)


def _refute_identity(what, residual, method):
    point, value = _nonzero_point(residual, avoid=[_delta(), a1])
    shown = {s: v for s, v in (point or {}).items()}
    witness = {"point": ", ".join(f"{s} = {v}" for s, v in shown.items()) or "none small",
               "residual": value if value is not None else "nonzero polynomial"}
    return refuted(method, f"{what}: the stated identity fails", witness=witness)


# ---------------------------------------------------------------------------------------------
# claims


@claim("BEYOND:joint-slide", section="5", label="joint-slide lemma", uses=[],
       title="F_u + w1 dF/dbeta1 + w2 dF/dbeta2 = 0 at a joint, and dF/dbeta1, dF/dbeta2 are a basis")
def joint_slide(ctx):
    fu, g1, g2, g1r, g2r = _frame()
    w = stated_w()
    method = "coefficient vectors of the E16 solution differentiated exactly; identity over QQ(alpha1, alpha2)"
    same = [sympy.cancel(x - y) for x, y in zip(g1 + g2, g1r + g2r)]
    if any(x != 0 for x in same):
        return _refute_identity("dF/dbeta from the left and right", next(x for x in same if x != 0), method)
    residual = [sympy.cancel(f + w[0] * x + w[1] * y) for f, x, y in zip(fu, g1, g2)]
    if any(x != 0 for x in residual):
        return _refute_identity("joint-slide identity", _dot(residual), method)
    # every derivative vector has zero outer entries and zero sum (partition of unity), so the
    # space is 2-dimensional with coordinates (entry 1, entry 3); G1, G2 span it iff this minor != 0
    det = sympy.factor(g1[1] * g2[3] - g1[3] * g2[1])
    stated_det = -12 * a1**2 / _delta() ** 3
    if sympy.cancel(det - stated_det) != 0:
        return _refute_identity("det[G1, G2]", det - stated_det, method)
    return holds(
        method,
        "the uniform tangent equals -(w1 G1 + w2 G2); det[G1, G2] = -12 alpha1^2/delta^3 != 0",
        derived={"w": sympy.Matrix([w]), "G1": sympy.Matrix([g1]), "G2": sympy.Matrix([g2]), "det": det},
        evidence={
            "meaning": "moving (beta1, beta2) along -w moves the joint along its tangent at unit rate",
            "dimension": "all derivative coefficient vectors have zero first/last entries and zero sum, "
            "so $G_1, G_2$ are a basis for them when $\\alpha_1 \\ne 0$, $\\delta \\ne 0$",
        },
    )


def _in_frame(vector, coords):
    """``vector - (coords . G)`` for coordinates in the G-basis."""
    _, g1, g2, _, _ = _frame()
    return [sympy.cancel(x - coords[0] * y - coords[1] * z) for x, y, z in zip(vector, g1, g2)]


@claim("BEYOND:G1-joint", section="5", label="G1 conditions", uses=[],
       title="E14 with the joint beta1 holds for all vertices iff r = alpha1 p; G1 with some B1 > 0 iff r - alpha1 w = B1 (p - w), p != w")
def g1_joint(ctx):
    lv, rv = _symbolic_jets()
    w = stated_w()
    method = ("2-jets of E17 composed with symbolic interpolant jets (chain rule); coordinates in the "
              "basis G1, G2 of the joint-slide lemma proved by exact identity; det[G1, G2] != 0 gives the converse")
    # coordinates: Q_l' = (p - w).G, Q_r' = (r - alpha1 w).G (identities in all symbols)
    res_l = _in_frame(lv[1], (p1 - w[0], q1 - w[1]))
    res_r = _in_frame(rv[1], (r1 - a1 * w[0], s1 - a1 * w[1]))
    for name, res in (("left tangent coordinates", res_l), ("right tangent coordinates", res_r)):
        if any(x != 0 for x in res):
            return _refute_identity(name, _dot(res), method)
    # E14 with B1 = alpha1: Q_r' - alpha1 Q_l' = (r - alpha1 p).G, so it holds iff r = alpha1 p
    r_stated = stated_g1_joint()
    sub = {r1: r_stated[0], s1: r_stated[1]}
    e14 = _numerator(_dot([x.subs(sub) - a1 * y for x, y in zip(rv[1], lv[1])]))
    if e14 != 0:
        return _refute_identity("E14 with the stated r", e14, method)
    coords = sympy.Matrix([r1 - a1 * p1, s1 - a1 * q1])
    e14_free = [sympy.cancel(x - a1 * y) for x, y in zip(rv[1], lv[1])]
    if any(v != 0 for v in _in_frame(e14_free, tuple(coords))):
        return _refute_identity("E14 residual coordinates", _dot(_in_frame(e14_free, tuple(coords))), method)
    return holds(
        method,
        "Q_l' = (p - w).G and Q_r' = (r - alpha1 w).G exactly; hence E14 with alpha1 iff r = alpha1 p, "
        "and G1 iff r - alpha1 w = B1 (p - w), B1 > 0",
        derived={"r (E14, B1 = alpha1)": sympy.Matrix([r_stated]),
                 "Q_l' coordinates": sympy.Matrix([[p1 - w[0], q1 - w[1]]]),
                 "Q_r' coordinates": sympy.Matrix([[r1 - a1 * w[0], s1 - a1 * w[1]]])},
        evidence={
            "BB83's case": "$p = r = 0$ satisfies $r - \\alpha_1 w = \\alpha_1 (p - w)$ with $B_1 = \\alpha_1$",
            "singular choice": "$p = w$ gives $Q_l'(1) = 0$ for every control polygon",
            "constant nonzero slopes": "$p = r = c \\ne 0$ needs $(1 - B_1) c = (\\alpha_1 - B_1) w$: "
            "fails unless $c \\parallel w$ or $\\alpha_1 = 1$ (why BB83's P5 counter-example exists)",
        },
    )


@lru_cache(maxsize=None)
def _second_residual():
    """``Q_r'' - B1^2 Q_l''`` on the G1 solution set ``r = alpha1 w + B1 (p - w)``."""
    lv, rv = _symbolic_jets()
    w = stated_w()
    sub = {r1: a1 * w[0] + B1 * (p1 - w[0]), s1: a1 * w[1] + B1 * (q1 - w[1])}
    first_l = lv[1]
    first_r = [sympy.cancel(x.subs(sub)) for x in rv[1]]
    second = [sympy.cancel(x.subs(sub) - B1**2 * y) for x, y in zip(rv[2], lv[2])]
    return first_l, first_r, second


@claim("BEYOND:G2-geometric", section="5", label="G2 conditions", uses=[],
       title="the curve is G2 at the joint for all vertices iff r - alpha1 w = B1 (p - w) and r'' = B1^2 p'' + B2 (p - w) - E(p, B1)")
def g2_geometric(ctx):
    first_l, first_r, second = _second_residual()
    w = stated_w()
    E = stated_E()
    method = ("chain-rule 2-jets of E17 with symbolic interpolant data; Q_r'' - B1^2 Q_l'' written in the basis "
              "G1, G2 and compared with the stated coordinates as an exact identity in all symbols")
    e14 = [sympy.cancel(x - B1 * y) for x, y in zip(first_r, first_l)]
    if any(x != 0 for x in e14):
        return _refute_identity("E14 on the stated G1 set", _dot(e14), method)
    # Q_r'' - B1^2 Q_l'' = (r'' - B1^2 p'' + E).G ; and Q_l' = (p - w).G
    coords = (r2 - B1**2 * p2 + E[0], s2 - B1**2 * q2 + E[1])
    res = _in_frame(second, coords)
    if any(x != 0 for x in res):
        return _refute_identity("second-derivative coordinates", _dot(res), method)
    # sufficiency spelled out with symbolic vertices
    sub = {r2: B1**2 * p2 + B2 * (p1 - w[0]) - E[0], s2: B1**2 * q2 + B2 * (q1 - w[1]) - E[1]}
    e15 = _numerator(_dot([x.subs(sub) - B2 * y for x, y in zip(second, first_l)]))
    if e15 != 0:
        return _refute_identity("E15 with the stated r''", e15, method)
    e_at_joint = [sympy.factor(sympy.cancel(x.subs(B1, a1))) for x in E]
    return holds(
        method,
        "Q_l' = (p - w).G, Q_r' - B1 Q_l' = 0 and Q_r'' - B1^2 Q_l'' = (r'' - B1^2 p'' + E).G exactly; "
        "with det[G1, G2] != 0 this is the iff",
        derived={"E(p, B1)": sympy.Matrix([E]), "E(p, alpha1)": sympy.Matrix([e_at_joint])},
        evidence={
            "reading": "given $p$, $p''$ (left) and any $B_1 > 0$, $B_2$, the right data $r$, $r''$ are "
            "determined, and every G2 joint arises so; $p \\ne w$ is needed for a tangent",
            "at $B_1 = \\alpha_1$": "$E = -(\\alpha_2 + 2\\alpha_1 p_1)\\, w$",
        },
    )


@claim("BEYOND:G2-joint", section="5", label="E14/E15 conditions", uses=[],
       title="E14 and E15 with the joint alphas hold for all vertices iff r = alpha1 p and r'' = alpha1^2 p'' + alpha2 p + 2 alpha1 p1 w")
def g2_joint(ctx):
    lv, rv = _symbolic_jets()
    r_first = stated_g1_joint()
    r_second = stated_g2_joint()
    method = ("chain-rule 2-jets of E17; E14/E15 residuals with symbolic vertices and interpolant data; "
              "coordinates in the G-basis give the converse")
    sub1 = {r1: r_first[0], s1: r_first[1]}
    sub2 = dict(sub1)
    sub2.update({r2: r_second[0], s2: r_second[1]})
    e15 = _numerator(_dot([x.subs(sub2) - a1**2 * y - a2 * z for x, y, z in zip(rv[2], lv[2], lv[1])]))
    if e15 != 0:
        return _refute_identity("E15 with the stated r''", e15, method)
    # converse: with r = alpha1 p, the E15 residual is (r'' - stated r'').G
    free = [sympy.cancel(x.subs(sub1) - a1**2 * y - a2 * z) for x, y, z in zip(rv[2], lv[2], lv[1])]
    res = _in_frame(free, (r2 - r_second[0], s2 - r_second[1]))
    if any(x != 0 for x in res):
        return _refute_identity("E15 residual coordinates", _dot(res), method)
    return holds(
        method,
        "with r = alpha1 p the E15 residual is exactly (r'' - alpha1^2 p'' - alpha2 p - 2 alpha1 p1 w).G",
        derived={"r''": sympy.Matrix([r_second])},
        evidence={"zero data": "$p = p'' = 0$ forces $r = r'' = 0$: BB83's E26 is the only choice with "
                  "vanishing left derivatives"},
    )


# ---------------------------------------------------------------------------------------------
# an explicit scheme with nonzero derivatives

A1 = sympy.symbols("A1_m2 A1_m1 A1_0 A1_1 A1_2")  # alpha1 at joints i-2 .. i+2
A2 = sympy.symbols("A2_m2 A2_m1 A2_0 A2_1 A2_2")


def scheme_segment(k: int, alpha1, alpha2):
    """``(beta1(u), beta2(u))`` on the segment from joint ``k`` to ``k + 1`` of the scheme.

    At each joint ``j`` the left slopes are Catmull-Rom, ``m_j = (alpha_{j+1} - alpha_{j-1}) / 2``
    (for beta1 and beta2), left second derivatives are 0, and the right data follow the
    G2-joint condition: ``r = alpha1_j m_j``, ``r'' = alpha2_j m_j + 2 alpha1_j m1_j w_j``.
    Each beta is the quintic Hermite interpolant of that data.

    Args:
        k: index into ``alpha1``/``alpha2`` of the segment start (needs ``k - 1 .. k + 2``).
        alpha1, alpha2: sequences of joint values.
    """
    def slopes(j):
        return ((alpha1[j + 1] - alpha1[j - 1]) / 2, (alpha2[j + 1] - alpha2[j - 1]) / 2)

    m0, m1 = slopes(k), slopes(k + 1)
    w0 = (alpha1[k] + 1, 3 * alpha2[k] + 2 - 2 * alpha1[k] ** 2)
    out = []
    for c, alpha in enumerate((alpha1, alpha2)):
        start = (alpha[k], alpha1[k] * m0[c], alpha2[k] * m0[c] + 2 * alpha1[k] * m0[0] * w0[c])
        end = (alpha[k + 1], m1[c], sympy.Integer(0))
        out.append(hermite_interpolant(
            [(0, 0, start[0]), (1, 0, start[1]), (2, 0, start[2]), (0, 1, end[0]), (1, 1, end[1]), (2, 1, end[2])]
        ))
    return tuple(out)


@claim("BEYOND:G2-scheme", section="5", label="G2 scheme with nonzero derivatives", uses=[],
       title="quintic Hermite interpolants with Catmull-Rom slopes (right data scaled) preserve G2 for all alphas and vertices")
def g2_scheme(ctx):
    # joints -2..2 -> indices 0..4; left segment from joint -1 (index 1), right from joint 0 (index 2)
    left = scheme_segment(1, A1, A2)
    right = scheme_segment(2, A1, A2)
    jl, jr = tuple(jet(b, 1) for b in left), tuple(jet(b, 0) for b in right)
    left_jets, right_jets = joint_coefficient_jets(jl, jr)
    lv, rv = [_dot(x) for x in left_jets], [_dot(x) for x in right_jets]
    b1, b2 = A1[2], A2[2]
    raw = {"E13": rv[0] - lv[0], "E14": rv[1] - b1 * lv[1], "E15": rv[2] - b1**2 * lv[2] - b2 * lv[1]}
    method = ("scheme built by exact Hermite solves; its jets composed with E17 by the chain rule; E13-E15 "
              "residuals with symbolic alphas at five joints and symbolic vertices")
    # a cheap exact spot check first: a failing scheme is refuted without expanding its residual
    for name, res in raw.items():
        point, value = _nonzero_point(res, avoid=[A1[2]])
        if point is not None:
            return refuted(method, f"{name} for the scheme: the residual is nonzero at an exact rational point",
                           witness={"point": ", ".join(f"{s} = {v}" for s, v in point.items()), "residual": value})
    for name, res in raw.items():
        if _numerator(res) != 0:
            return _refute_identity(f"{name} for the scheme", res, method)
    point = {**dict(zip(A1, [sympy.Integer(x) for x in (1, 2, 1, 3, 2)])),
             **dict(zip(A2, [sympy.Integer(x) for x in (0, 1, 4, 0, 2)]))}
    derivs = {name: sympy.Matrix([[sympy.expand(j[k]).subs(point) for k in (1, 2)] for j in jets])
              for name, jets in (("left end (u=1)", jl), ("right start (u=0)", jr))}
    if all(x == 0 for m in derivs.values() for x in m):
        return refuted(method, "the scheme's derivatives vanish at the sample point", witness={"point": str(point)})
    return holds(
        method,
        "E13, E14, E15 residuals are identically 0 in 10 alphas and 5 vertices; end derivatives are nonzero",
        derived={"beta1 on the right segment": sympy.collect(right[0], u)},
        evidence={
            "sample alphas": "alpha1 = (1, 2, 1, 3, 2), alpha2 = (0, 1, 4, 0, 2) at joints i-2..i+2",
            **{f"(beta', beta'') rows beta1, beta2 at {k}": f"${sympy.latex(v)}$" for k, v in derivs.items()},
        },
    )
