"""BB83 §5.1: locality of continuously-shaped Beta-splines.

A continuously-shaped curve with vertices ``V_0..V_M`` has the segments
``Q_i``, ``i = 2..M-1`` (E10 indexing: ``Q_i = sum_r V_{i+r} b_r``, ``r = -2..1``),
and joints ``j = 2..M``: joint ``j`` is ``Q_j(0) = Q_{j-1}(1)`` and carries
``alpha1_j, alpha2_j`` (§5: the alpha values of the joint between ``Q_{j-1}`` and
``Q_j``). On ``Q_i`` the betas are the quintic Hermite interpolants (E26,
derived from their six end conditions) from ``alpha_i`` at ``u = 0`` to
``alpha_{i+1}`` at ``u = 1``:

    Q_i(u) = sum_r V_{i+r} b_r(H(alpha1_i, alpha1_{i+1}; u), H(alpha2_i, alpha2_{i+1}; u), u).

A segment is *affected* by a parameter ``p`` when ``dQ_i/dp`` is not identically
zero (as a function of ``u``, the vertices and the alphas). ``dQ_i/dp = 0``
identically exactly when ``p`` does not occur in ``Q_i`` (the curve is built
symbolically, so absence is structural and exact); non-vanishing is certified
by one exact rational point where the derivative is nonzero.
"""

from __future__ import annotations

import sympy

from betaverify.claims import claim, holds, refuted
from betaverify.symbolic.constraints import SEGMENTS
from betaverify.symbolic.continuous import continuous_segments, quintic_hermite

u = sympy.Symbol("u")

#: Last vertex index of the test curve: 9 vertices, 6 segments, 7 joints; the
#: vertices 3..5 and joints 3..7 are far enough from the ends to see the full effect.
LAST = 8
SEGMENT_RANGE = range(2, LAST)  # Q_2 .. Q_{LAST-1}
JOINTS = range(2, LAST + 1)


def vertex(k: int) -> sympy.Symbol:
    return sympy.Symbol(f"Vx{k}")


def alpha(which: int, j: int) -> sympy.Symbol:
    return sympy.Symbol(f"alpha{which}_{j}")


#: The parameter value at which non-vanishing is certified.
U_TEST = sympy.Rational(2, 5)


def curve(at: sympy.Expr = u) -> dict[int, sympy.Expr]:
    """The continuously-shaped segments ``Q_i`` at ``u = at``, symbolic in vertices
    and alphas (``at = u``: as functions of ``u``)."""
    out = {}
    for i in SEGMENT_RANGE:
        h1 = quintic_hermite(alpha(1, i), alpha(1, i + 1)).subs(u, at)
        h2 = quintic_hermite(alpha(2, i), alpha(2, i + 1)).subs(u, at)
        seg = continuous_segments(h1, h2, u)
        out[i] = sum(vertex(i + r) * seg[r].subs(u, at) for r in SEGMENTS)
    return out


def _point(i: int) -> dict[sympy.Symbol, sympy.Rational]:
    """A generic admissible point (beta1 > 0, beta2 >= 0) for every symbol but ``u``."""
    values = {}
    for j in JOINTS:
        values[alpha(1, j)] = sympy.Rational(j + 1, 3)
        values[alpha(2, j)] = sympy.Rational(j * j % 7, 2)
    for k in range(LAST + 1):
        values[vertex(k)] = sympy.Rational(k * k + 1, k + 2)
    return values


def nonzero_derivative(q: sympy.Expr, p: sympy.Symbol, i: int) -> sympy.Rational | None:
    """``dq/dp`` at an exact generic point, or None if ``p`` does not occur in ``q``.

    Every other symbol is replaced by a rational first (exact arithmetic), the
    derivative of the remaining function of ``p`` is taken symbolically and
    evaluated at a rational ``p``."""
    if p not in q.free_symbols:
        return None
    point = _point(i)
    at = point.pop(p)
    num, den = (sympy.Poly(x, p) for x in sympy.fraction(sympy.cancel(sympy.together(q.xreplace(point)))))
    value = (num.diff(p).eval(at) * den.eval(at) - num.eval(at) * den.diff(p).eval(at)) / den.eval(at) ** 2
    if not value.is_Rational:
        raise ValueError(f"dQ_{i}/d{p} did not evaluate to an exact rational: {value}")
    return value


def affected(q_by_segment, p: sympy.Symbol) -> tuple[list[int], dict[int, sympy.Rational]]:
    """The segments on which ``p`` has a not identically zero effect, with certificates.

    ``q_by_segment`` maps ``i`` to ``(Q_i(u), Q_i(U_TEST))``: occurrence is read off
    the symbolic segment, the certificate is computed on its value at ``U_TEST``."""
    hit, values = [], {}
    for i, (q, q_at) in q_by_segment.items():
        if p not in q.free_symbols:
            continue
        d = nonzero_derivative(q_at, p, i)
        if d is None:
            raise ValueError(f"{p} occurs in Q_{i}(u) but not in Q_{i}({U_TEST}); pick another test point")
        if d != 0:
            hit.append(i)
            values[i] = d
        else:
            raise ValueError(f"{p} occurs in Q_{i} but its derivative vanished at the test point; pick another point")
    return hit, values


def _curves():
    symbolic, at = curve(), curve(U_TEST)
    return {i: (symbolic[i], at[i]) for i in symbolic}


def _consecutive(indices) -> bool:
    return list(indices) == list(range(min(indices), max(indices) + 1))


@claim("BB83:5.1-vertex-locality", section="5.1", label="§5.1 locality (vertices)", uses=["5.1-vertex-locality"],
       title="moving one control vertex changes exactly four consecutive segments of a continuously-shaped curve")
def vertex_locality(ctx):
    entry = ctx.entry("5.1-vertex-locality")
    printed = entry.count("segments")
    consecutive = entry.parameter("consecutive")
    q = _curves()
    interior = range(3, LAST - 2)  # vertices whose four segments all exist on the test curve
    found = {k: affected(q, vertex(k)) for k in range(LAST + 1)}
    counts = {k: len(found[k][0]) for k in interior}
    runs = {k: _consecutive(found[k][0]) for k in interior}
    derived = {f"V_{k}": f"Q_{found[k][0][0]}..Q_{found[k][0][-1]}" for k in interior}
    ends = {f"V_{k}": str(found[k][0]) for k in range(LAST + 1) if k not in interior}
    method = ("continuously-shaped curve with 9 symbolic vertices and 14 symbolic alphas (E10, E17, derived quintic "
              "Hermite); dQ_i/dV_k is identically zero exactly when V_k does not occur in Q_i, and is certified nonzero "
              "at an exact rational point otherwise")
    if all(c == printed for c in counts.values()) and all(runs.values()) == (consecutive == 1):
        return holds(method, f"each interior vertex V_k affects exactly {printed} segments, Q_(k-1)..Q_(k+2), consecutive",
                     printed={"segments": printed, "consecutive": consecutive},
                     derived=derived, evidence={"vertices near the ends (fewer segments exist)": str(ends)})
    bad = next(k for k in interior if counts[k] != printed or runs[k] != (consecutive == 1))
    return refuted(method, f"an interior vertex affects {counts[bad]} segments, not {printed}",
                   printed={"segments": printed, "consecutive": consecutive},
                   derived=derived,
                   witness={f"V_{bad}": f"affects {found[bad][0]}; dQ_i/dV_{bad} at the test point: "
                                        + ", ".join(f"Q_{i}: {sympy.latex(v)}" for i, v in found[bad][1].items())})


@claim("BB83:5.1-alpha-locality", section="5.1", label="§5.1 locality (alphas)", uses=["5.1-alpha-locality"],
       title="changing alpha1 or alpha2 at one joint changes exactly the two segments that meet there")
def alpha_locality(ctx):
    printed = ctx.entry("5.1-alpha-locality").count("segments")
    q = _curves()
    interior = range(3, LAST)  # joints with a segment on both sides
    found = {(w, j): affected(q, alpha(w, j)) for w in (1, 2) for j in JOINTS}
    meets = {key: hit == [key[1] - 1, key[1]] for key, (hit, _) in found.items() if key[1] in interior}
    derived = {f"alpha{w}_{j}": str(found[(w, j)][0]) for w in (1, 2) for j in interior}
    method = ("continuously-shaped curve, symbolic vertices and alphas; dQ_i/d alpha is identically zero exactly when "
              "alpha does not occur in Q_i, certified nonzero at an exact rational point otherwise")
    counts = {key: len(found[key][0]) for key in meets}
    if all(c == printed for c in counts.values()) and all(meets.values()):
        return holds(method, f"alpha1_j and alpha2_j at an interior joint j each affect exactly {printed} segments: Q_(j-1) and Q_j",
                     printed={"segments": printed}, derived=derived,
                     evidence={"end joints": str({f"alpha{w}_{j}": found[(w, j)][0] for w in (1, 2) for j in JOINTS if j not in interior})})
    bad = next(key for key in meets if counts[key] != printed or not meets[key])
    return refuted(method, f"alpha{bad[0]}_{bad[1]} affects {counts[bad]} segments, not {printed}",
                   printed={"segments": printed}, derived=derived,
                   witness={f"alpha{bad[0]}_{bad[1]}": "nonzero derivative on " + ", ".join(
                       f"Q_{i} ({sympy.latex(v)})" for i, v in found[bad][1].items())})
