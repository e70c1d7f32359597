"""Numeric Beta-spline curves against their exact twins and their defining properties.

Exact twins come from betaverify.symbolic (beta_spline_basis, quintic_hermite,
continuous_segments, basis_system/solve_basis) evaluated with SymPy rationals.
"""

from functools import lru_cache

import jax
import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline

import betaverify.numeric as bn
from betaverify.symbolic import SEGMENTS, JointRule, basis_system, beta_spline_basis, solve_basis
from betaverify.symbolic.continuous import continuous_segments, quintic_hermite

u, b1s, b2s = sympy.symbols("u beta1 beta2")
R = sympy.Rational
N_VERT = 8  # one shape for all property tests, so jit caches are reused
SETTINGS = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def rel_close(a, b, tol=1e-12):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.abs(b).max()))
    assert np.abs(a - b).max() <= tol * scale, (a, b)


# ----------------------------------------------------------------------------- exact twins

VERTS = [[R(0), R(0)], [R(1), R(2)], [R(3), R(3)], [R(4), R(1)], [R(6), R(2)], [R(7), R(-1)], [R(9), R(0)]]
A1 = [R(1), R(2), R(1, 2), R(3), R(3, 2)]
A2 = [R(0), R(3), R(1), R(5, 2), R(0)]
POINTS = [(0, R(0)), (1, R(1, 3)), (2, R(3, 4)), (3, R(1)), (1, R(0))]


def taylor3(f, x0):
    """Exact ``(f, f', f'')(x0)`` of a rational function of ``u`` via ``P/D`` Polys."""
    num, den = sympy.fraction(sympy.together(f))
    p, d = sympy.Poly(num, u), sympy.Poly(den, u)
    p0, p1, p2 = (p.diff((u, k)).eval(x0) if k else p.eval(x0) for k in range(3))
    d0, d1, d2 = (d.diff((u, k)).eval(x0) if k else d.eval(x0) for k in range(3))
    f0 = p0 / d0
    f1 = (p1 - f0 * d1) / d0
    f2 = (p2 - 2 * f1 * d1 - f0 * d2) / d0
    return f0, f1, f2


@lru_cache(maxsize=None)
def exact_segment(kind: str, s: int):
    """Exact ``Q_s`` as sympy expressions in ``u`` (per coordinate)."""
    if kind == "uniform":
        basis = {r: b.subs({b1s: R(3, 2), b2s: R(2)}) for r, b in beta_spline_basis().items()}
    else:
        basis = continuous_segments(quintic_hermite(A1[s], A1[s + 1]), quintic_hermite(A2[s], A2[s + 1]))
    return [sum(VERTS[s + i][k] * basis[r] for i, r in enumerate(SEGMENTS)) for k in range(2)]


def exact_jet(kind, s, x0):
    """``[[Q, Q', Q''] per coordinate]`` exactly at rational ``x0``."""
    return [taylor3(q, x0) for q in exact_segment(kind, s)]


def numeric_curve(kind):
    v = np.array(VERTS, dtype=float)
    if kind == "uniform":
        return bn.UniformBetaSpline(v, 1.5, 2.0)
    return bn.ContinuousBetaSpline(v, np.array(A1, dtype=float), np.array(A2, dtype=float))


@pytest.mark.parametrize("kind", ["uniform", "continuous"])
def test_values_and_autodiff_derivatives_match_exact_sympy_at_rational_points(kind):
    curve = numeric_curve(kind)
    segs = np.array([s for s, _ in POINTS])
    us = np.array([float(x) for _, x in POINTS])
    got = curve.derivatives_at(segs, us, 2)
    jets = [exact_jet(kind, s, x) for s, x in POINTS]
    for order in range(3):
        want = [[float(jet[k][order]) for k in range(2)] for jet in jets]
        rel_close(got[order], want)


def test_global_parameter_selects_floor_segment_and_last_segment_owns_the_end():
    curve = numeric_curve("continuous")
    t = np.array([0.0, 1.0 + 1 / 3, 3.75, 4.0])
    want = [[float(j[k][0]) for k in range(2)] for j in (exact_jet("continuous", s, x) for s, x in [(0, 0), (1, R(1, 3)), (3, R(3, 4)), (3, 1)])]
    rel_close(curve(t), want)


def test_naive_basis_coefficients_match_exact_p6_solution():
    a1 = [R(1), R(2), R(1, 2), R(3), R(3, 2)]
    a2 = [R(0), R(3), R(1), R(5, 2), R(1, 2)]
    exact = solve_basis(basis_system([JointRule(x, y) for x, y in zip(a1, a2)]))
    want = [[float(sympy.Poly(exact[r], u).coeff_monomial(u**g)) for g in range(4)] for r in SEGMENTS]
    with jax.enable_x64(True):
        got = bn.naive_basis_coefficients(np.array(a1, dtype=float), np.array(a2, dtype=float))
    rel_close(got, want)


def test_uniform_coefficients_match_exact_basis():
    c = np.asarray(bn.UniformBetaSpline(np.array(VERTS, dtype=float), 1.5, 2.0).coefficients())
    basis = {r: b.subs({b1s: R(3, 2), b2s: R(2)}) for r, b in beta_spline_basis().items()}
    want = [[float(sympy.Poly(basis[r], u).coeff_monomial(u**g)) for g in range(4)] for r in SEGMENTS]
    rel_close(c, want)


def test_beta_1_0_equals_scipy_uniform_cubic_bspline():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(12, 3))
    t = np.concatenate([rng.uniform(0, 9, 200), np.arange(10.0)])
    ours = np.asarray(bn.UniformBetaSpline(v, 1.0, 0.0)(t))
    ref = BSpline(np.arange(16.0) - 3.0, v, 3)
    rel_close(ours, ref(t), 1e-13)
    rel_close(bn.UniformBetaSpline(v, 1.0, 0.0).derivative(t, 2), ref.derivative(2)(t), 1e-12)
    # and the continuous curve with all alphas (1, 0) is the same curve
    rel_close(bn.ContinuousBetaSpline(v, np.ones(10), np.zeros(10))(t), ref(t), 1e-13)


# ----------------------------------------------------------------------------- properties

shape_params = st.tuples(st.floats(0.2, 4.0), st.floats(0.0, 8.0))
alphas = st.lists(shape_params, min_size=N_VERT - 2, max_size=N_VERT - 2)
points = st.lists(st.floats(0.0, N_VERT - 3.0), min_size=5, max_size=5)


def make(kind, a, seed=0, vertices=None):
    v = np.random.default_rng(seed).normal(size=(N_VERT, 2)) if vertices is None else vertices
    a1, a2 = np.array(a).T
    if kind == "uniform":
        return bn.UniformBetaSpline(v, a1[0], a2[0])
    if kind == "continuous":
        return bn.ContinuousBetaSpline(v, a1, a2)
    return bn.NaiveBetaSpline(v, a1, a2)


@SETTINGS
@given(a=alphas, t=points)
def test_partition_of_unity_uniform_and_continuous(a, t):
    for kind in ("uniform", "continuous"):
        curve = make(kind, a)
        seg, uu = curve.locate(np.array(t))
        with jax.enable_x64(True):
            w = np.asarray(curve.basis(seg, uu))
        np.testing.assert_allclose(w.sum(axis=-1), 1.0, atol=1e-13)


def test_naive_basis_does_not_sum_to_one_for_distinct_alphas():
    a = [(1.0, 0.0), (1.0, 0.0), (1.0, 6.0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0)]
    curve = make("naive", a)
    with jax.enable_x64(True):
        w = np.asarray(curve.basis(np.array([1, 2]), np.array([1.0, 0.0])))
    assert np.abs(w.sum(axis=-1) - 1).max() > 1e-3


@SETTINGS
@given(a=alphas, t=points, seed=st.integers(0, 2**16))
def test_affine_invariance_uniform_and_continuous(a, t, seed):
    rng = np.random.default_rng(seed)
    m, b = rng.normal(size=(2, 2)) + 2 * np.eye(2), rng.normal(size=2) * 10
    v = rng.normal(size=(N_VERT, 2))
    t = np.array(t)
    for kind in ("uniform", "continuous"):
        before = np.asarray(make(kind, a, vertices=v)(t))
        after = np.asarray(make(kind, a, vertices=v @ m.T + b)(t))
        np.testing.assert_allclose(after, before @ m.T + b, atol=1e-11 * (1 + np.abs(after).max()))


def test_naive_scheme_is_not_translation_invariant():
    a = [(1.0, 0.0), (1.0, 0.0), (1.0, 6.0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0)]
    v = np.random.default_rng(0).normal(size=(N_VERT, 2))
    shift = np.array([10.0, -5.0])
    t = np.linspace(0.0, 5.0, 21)
    before = np.asarray(make("naive", a, vertices=v)(t))
    after = np.asarray(make("naive", a, vertices=v + shift)(t))
    assert np.abs(after - (before + shift)).max() > 1e-2
    # with equal alphas it collapses to the uniform curve and is invariant again
    same = [(1.5, 2.0)] * (N_VERT - 2)
    rel_close(make("naive", same, vertices=v)(t), make("uniform", same, vertices=v)(t), 1e-12)


def _changed_segments(c0, c1):
    t = np.concatenate([s + np.linspace(0.02, 0.98, 7) for s in range(c0.num_segments)])
    diff = np.abs(np.asarray(c0(t)) - np.asarray(c1(t))).max(axis=-1).reshape(c0.num_segments, -1)
    return set(np.nonzero(diff.max(axis=-1) > 1e-14)[0].tolist())


@pytest.mark.parametrize("kind", ["uniform", "continuous"])
def test_locality_vertex_moves_four_segments(kind):
    a = [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)]
    v = np.random.default_rng(1).normal(size=(N_VERT, 2))
    for k in range(N_VERT):
        w = v.copy()
        w[k] += 1.0
        want = {s for s in range(N_VERT - 3) if s <= k <= s + 3}
        assert _changed_segments(make(kind, a, vertices=v), make(kind, a, vertices=w)) == want


def test_locality_alpha_changes_two_segments():
    a = [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)]
    v = np.random.default_rng(1).normal(size=(N_VERT, 2))
    base = make("continuous", a, vertices=v)
    for j in range(N_VERT - 2):
        for which in (0, 1):
            b = [list(x) for x in a]
            b[j][which] += 0.7
            want = {s for s in (j - 1, j) if 0 <= s < N_VERT - 3}
            assert _changed_segments(base, make("continuous", b, vertices=v)) == want


# ----------------------------------------------------------------------------- G2


@SETTINGS
@given(a=alphas, seed=st.integers(0, 2**16))
def test_g2_residuals_vanish_with_e26(a, seed):
    v = np.random.default_rng(seed).normal(size=(N_VERT, 2))
    res = bn.joint_continuity(make("continuous", a, vertices=v))
    scale = float(res.scale) + 1.0
    for name, value in res.max_abs().items():
        assert value <= 1e-12 * scale * (1e3 if name == "curvature_jump" else 1.0), (name, value)


def test_g2_fails_for_quintic_hermite_with_nonzero_end_derivatives():
    # program P5's choice d1u = 5, d2u = 3, with distinct alphas
    a = [(1.0 + 0.4 * k, 0.6 * k) for k in range(N_VERT - 2)]
    v = np.random.default_rng(2).normal(size=(N_VERT, 2))
    bad = bn.ContinuousBetaSpline(v, *np.array(a).T, interpolant=bn.Interpolant.hermite(2, 5, 3))
    res = bn.joint_continuity(bad).max_abs()
    assert res["e13"] < 1e-12
    assert res["e14"] > 1e-2 and res["tangent_jump"] > 1e-3
    good = bn.joint_continuity(make("continuous", a, vertices=v)).max_abs()
    assert good["tangent_jump"] < 1e-12


def test_interpolant_hermite_zero_derivatives_is_e26():
    e26, h = bn.Interpolant.quintic_hermite(), bn.Interpolant.hermite(2, 0, 0)
    assert e26.wa == h.wa and e26.wb == h.wb and e26.w1 == h.w1
    exact = quintic_hermite(sympy.Integer(2), sympy.Integer(5))
    x = np.linspace(0, 1, 7)
    rel_close(e26(2.0, 5.0, x), [float(exact.subs(u, R(k, 6))) for k in range(7)])


# ----------------------------------------------------------------------------- geometry


def test_tangent_curvature_torsion_arc_length():
    rng = np.random.default_rng(5)
    v = rng.normal(size=(N_VERT, 3))
    a1, a2 = rng.uniform(0.5, 2.0, N_VERT - 2), rng.uniform(0.0, 3.0, N_VERT - 2)
    c = bn.ContinuousBetaSpline(v, a1, a2)
    t = np.linspace(0.1, 4.9, 9)
    _, d1, d2, d3 = (np.asarray(x) for x in c.derivatives(t, 3))
    e12 = np.cross(np.cross(d1, d2), d1) / np.linalg.norm(d1, axis=-1, keepdims=True) ** 4
    rel_close(c.curvature_vector(t), e12, 1e-12)
    rel_close(c.unit_tangent(t), d1 / np.linalg.norm(d1, axis=-1, keepdims=True), 1e-14)
    rel_close(c.curvature(t), np.linalg.norm(np.cross(d1, d2), axis=-1) / np.linalg.norm(d1, axis=-1) ** 3, 1e-12)
    c12 = np.cross(d1, d2)
    rel_close(c.torsion(t), np.sum(c12 * d3, -1) / np.sum(c12 * c12, -1), 1e-12)
    planar = bn.ContinuousBetaSpline(np.c_[v[:, :2], np.zeros(N_VERT)], a1, a2)
    assert np.abs(np.asarray(planar.torsion(t))).max() < 1e-12
    # arc length: Gauss-Legendre agrees with a much finer rule, and with a line
    rel_close(c.arc_length(order=32), c.arc_length(order=96), 1e-7)
    rel_close(c.arc_length(0.0, 2.5, order=64) + c.arc_length(2.5, 5.0, order=64), c.arc_length(order=64), 1e-7)
    line = bn.UniformBetaSpline(np.c_[np.arange(N_VERT), 2 * np.arange(N_VERT)].astype(float), 1.0, 0.0)
    rel_close(line.arc_length(), 5 * np.sqrt(5.0), 1e-13)


def test_torsion_needs_three_dimensions():
    with pytest.raises(ValueError, match="d = 3"):
        make("uniform", [(1.0, 0.0)] * 6).torsion(np.array([1.0]))


# ----------------------------------------------------------------------------- end conditions


@pytest.mark.parametrize("kind", ["uniform", "continuous"])
@pytest.mark.parametrize("end", ["start", "end"])
@pytest.mark.parametrize(
    "requirement,order,value",
    [("point", 0, [0.3, -0.2]), ("vertex", 0, None), ("first_derivative", 1, [1.0, 2.0]),
     ("second_derivative", 2, [-1.0, 0.5]), ("zero_second_derivative", 2, None)],
)
def test_phantom_vertex_meets_its_requirement(kind, end, requirement, order, value):
    a = [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)]
    c = make(kind, a)
    e = bn.phantom_end(c, requirement, None if value is None else np.array(value), end=end)
    assert e.vertices.shape[0] == N_VERT + 1
    t = np.array(0.0 if end == "start" else float(e.num_segments))
    if requirement == "vertex":
        target = np.asarray(c.vertices[0] if end == "start" else c.vertices[-1])
    elif value is None:
        target = np.zeros(2)
    else:
        target = np.array(value)
    rel_close(e.derivative(t, order), target, 1e-12)
    # the original vertices and the rest of the curve are untouched
    if end == "start":
        rel_close(e.vertices[1:], c.vertices, 0)


def test_double_and_triple_end_vertices():
    a = [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)]
    c = make("continuous", a)
    v = np.asarray(c.vertices)
    d = bn.double_end(c, "start")
    p0, p1, p2 = (np.asarray(x)[0] for x in d.derivatives(np.array([0.0]), 2))
    def cross2(a, b):
        return a[0] * b[1] - a[1] * b[0]

    assert abs(cross2(v[1] - v[0], p0 - v[0])) < 1e-12 and abs(cross2(v[1] - v[0], p1)) < 1e-12
    assert np.dot(p0 - v[0], v[1] - v[0]) > 0 and float(d.curvature(np.array([0.0]))[0]) < 1e-12
    t3 = bn.triple_end(c)
    rel_close(t3(np.array([0.0, float(t3.num_segments)])), v[[0, -1]], 1e-13)
    # first segment of a triple end is straight: zero curvature inside it
    assert np.abs(np.asarray(t3.curvature(np.linspace(0.05, 0.95, 5)))).max() < 1e-8
    with pytest.raises(ValueError, match="end must be"):
        bn.double_end(c, "middle")


def test_closed_curve_is_g2_at_the_wrap():
    rng = np.random.default_rng(7)
    p = rng.normal(size=(5, 2))
    c = bn.closed_curve(p, alpha1=rng.uniform(0.5, 2, 5), alpha2=rng.uniform(0, 3, 5))
    rel_close(c(np.array([0.0])), c(np.array([5.0])), 1e-13)
    res = bn.joint_continuity(c)
    assert 0 in np.asarray(res.joints).tolist()
    assert max(res.max_abs().values()) < 1e-10
    u_closed = bn.closed_curve(p, beta1=1.7, beta2=3.0)
    assert max(bn.joint_continuity(u_closed).max_abs().values()) < 1e-10
    with pytest.raises(ValueError, match="either beta1/beta2"):
        bn.closed_curve(p)


def test_blocked_evaluation_matches_unblocked():
    from betaverify.numeric.curves import _eval_t

    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.random.default_rng(9).uniform(0, N_VERT - 3, 2501)
    with jax.enable_x64(True):
        blocked = _eval_t(c, jax.numpy.asarray(t), 1, 1000)
    direct = c.derivatives(t, 1)
    # Same arithmetic, but LLVM contracts a*b+c into FMAs differently in the two fusion
    # contexts, so only agreement to rounding (not bitwise) is guaranteed.
    for a, b in zip(blocked, direct):
        rel_close(a, b, 1e-14)


def test_many_points_take_each_output_from_its_own_gathers_with_the_same_results():
    """From OWN_GATHERS_FROM points pointwise evaluation, at t or at (segment, u) pairs, builds
    each output on its own (_own_gathers); values and derivatives agree with evaluation in
    halves, which stays below that size and stacks the outputs in one loop (_one_fusion)."""
    from betaverify.numeric.curves import OWN_GATHERS_FROM, _own_gathers, _pointwise_taylor

    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.random.default_rng(12).uniform(0, c.num_segments, OWN_GATHERS_FROM)
    whole = c.derivatives(t, 2, check=False)
    halves = [c.derivatives(h, 2, check=False) for h in np.split(t, 2)]
    segment = np.clip(np.floor(t), 0, c.num_segments - 1).astype(int)
    pairs = c.derivatives_at(segment, t - segment, 2)  # (segment, u) pairs take the same route
    for k in range(3):
        rel_close(whole[k], np.concatenate([h[k] for h in halves]), 1e-14)
        rel_close(pairs[k], whole[k], 1e-14)
    # The two forms side by side on the same points, each output its own derivative.
    with jax.enable_x64(True):
        table = c._segment_table()
        seg, u = c.locate(jax.numpy.asarray(t[:1000]))
        # Jitted: op by op, each of the nested jvps' many small primitives is compiled on its own.
        own = jax.jit(lambda s, x: _own_gathers(c, table, s, x, 2))(seg, u)
        stacked = jax.jit(lambda s, x: _pointwise_taylor(c, table, s, x, 2))(seg, u)  # 1000 points: one loop
    for a, b in zip(own, stacked, strict=True):
        rel_close(a, b, 1e-14)
    assert np.abs(np.asarray(own[1]) - np.asarray(own[0])).max() > 1e-3


def _pointwise(c, order):
    from betaverify.numeric.curves import _one_fusion, taylor

    def fn(tt):
        seg, u = c.locate(tt)
        return _one_fusion(taylor(lambda x: c._kernel(seg, x), u, order))

    return fn


def _orderings(ns, count=203, seed=11):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, ns, count))
    t[[5, 40, 41]] = [1.0, 2.0, 2.0]  # points exactly on joints, and a tie
    t.sort()
    shifted = t.copy()
    shifted[1::4] = np.minimum(shifted[1::4] + 1.0, ns)  # block firsts stay sorted, every block of 4 mixes
    # all but a few points on segment 0, one per joint after it: the last block spans three
    # or more segments
    sparse = np.sort(np.r_[rng.uniform(0, 1, count - ns), np.linspace(1.0, ns, ns)])
    # two blocks of 4 that both start on segment 1 and end on segment 2; first segments
    # still monotone, every block on at most two segments
    twice = np.r_[np.linspace(0.0, 0.9, count - 8 - 20 * ns), [1.1, 1.2, 1.3, 2.5, 1.4, 1.5, 1.6, 2.6],
                  np.linspace(2.7, ns, 20 * ns)]
    return {"ascending": t, "descending": t[::-1].copy(), "ends": np.r_[0.0, t[1:-1], float(ns)],
            "shifted": shifted, "sparse": sparse, "twice": twice, "random": rng.uniform(0, ns, count)}


# 200: whole blocks of 4; 203 = 7 * 29: whole blocks of 7 instead; 211 (prime): blocks of 4
# and 3 points after them. The block layout does not depend on the kind of curve: each kind
# takes the layout with every part (211), the continuous curve all three.
@pytest.mark.parametrize("kind,count", [("uniform", 211), ("naive", 211), ("continuous", 211),
                                        ("continuous", 200), ("continuous", 203)])
def test_run_path_matches_pointwise_evaluation(kind, count):
    from betaverify.numeric.curves import _eval_t

    c = make(kind, [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    for name, t in _orderings(c.num_segments, count).items():
        with jax.enable_x64(True):
            tj = jax.numpy.asarray(t)
            # block 4, two blocks per segment: 200 points and more take the run path
            runs = _eval_t(c, tj, 2, None, 4, 2)
            points = _eval_t(c, tj, 2, None, 4, 10**9)
        for a, b in zip(runs, points):
            rel_close(a, b, 1e-13)


def test_run_path_sends_to_pointwise_only_what_it_cannot_take_by_rows():
    """With a pointwise stand-in returning zeros: sorted t goes pointwise only for the points
    after the last whole block; when a block spans three segments, or two mixed blocks start
    on the same segment, exactly the mixed blocks do too; unsorted t goes pointwise entirely.
    Everything not zero agrees with pointwise evaluation."""
    from betaverify.numeric.curves import _eval_runs

    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    block, ns = 4, c.num_segments
    real = _pointwise(c, 1)

    def zeros(tt):
        return tuple(jax.numpy.zeros_like(o) for o in real(tt))

    expected = {"ascending": "rows", "descending": "rows", "ends": "rows", "sparse": "points", "twice": "points",
                "shifted": "all", "random": "all"}
    with jax.enable_x64(True):
        table = c._segment_table()
        # One compilation for all the orderings (same shape); op by op, every call traced
        # its branches anew and compiled them again.
        runs = jax.jit(lambda tt: _eval_runs(c, table, tt, 1, block, zeros))
        pointwise = jax.jit(real)
    for name, t in _orderings(ns).items():
        with jax.enable_x64(True):
            tj = jax.numpy.asarray(t)
            got = [np.asarray(o) for o in runs(tj)]
            want = [np.asarray(o) for o in pointwise(tj)]
        nb = t.size // block
        seg = np.clip(np.floor(t[: nb * block].reshape(nb, block)), 0, ns - 1)
        mixed = (seg != seg.min(axis=1, keepdims=True)).any(axis=1)
        firsts = seg.min(axis=1)
        if not ((np.diff(firsts) >= 0).all() or (np.diff(firsts) <= 0).all()) or mixed.sum() > ns:
            mode = "all"
        elif (seg.max(axis=1) - firsts).max() >= 2 or len(set(firsts[mixed])) < mixed.sum():
            mode = "points"
        else:
            mode = "rows"
        assert mode == expected[name] and (mode == "rows" or mixed.any()), name
        redo = {"rows": np.zeros(nb, bool), "points": mixed, "all": np.ones(nb, bool)}[mode]
        zero = np.r_[np.repeat(redo, block), np.ones(t.size - nb * block, bool)]  # the last points go pointwise
        for g, w in zip(got, want):
            assert (g[zero] == 0).all(), name
            if not zero.all():
                assert (g[~zero] != 0).any(axis=-1).all(), name
                rel_close(g[~zero], w[~zero], 1e-13)


# pointwise; run path in whole blocks; in blocks of 64 and points after the last (4001, a prime)
@pytest.mark.parametrize("count,order", [(203, 2), (2560, 1), (4001, 1)])
def test_out_reuses_the_donated_buffers_and_gives_the_same_values(count, order):
    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.sort(np.random.default_rng(3).uniform(0, c.num_segments, count))
    want = [np.asarray(x) for x in c.derivatives(t, order)]
    first = c.derivatives(t, order)
    pointers = [x.unsafe_buffer_pointer() for x in first]
    got = c.derivatives(t, order, out=first)
    assert all(x.is_deleted() for x in first)
    assert [x.unsafe_buffer_pointer() for x in got] == pointers
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(np.asarray(a), b)


def test_out_of_a_call_reuses_the_donated_buffer():
    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.sort(np.random.default_rng(3).uniform(0, c.num_segments, 203))
    want = np.asarray(c.derivatives(t, 0)[0])
    q = c(t)
    q_pointer = q.unsafe_buffer_pointer()
    again = c(t, out=q)
    assert q.is_deleted() and again.unsafe_buffer_pointer() == q_pointer
    assert np.array_equal(np.asarray(again), want)


def test_out_is_ignored_under_jit():
    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.linspace(0, c.num_segments, 50)
    want = np.asarray(c(t))
    with jax.enable_x64(True):
        got = jax.jit(lambda tt, o: c(tt, out=o))(jax.numpy.asarray(t), jax.numpy.zeros((50, 2)))
    assert np.array_equal(np.asarray(got), want)


def test_out_rejects_what_cannot_be_donated():
    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.linspace(0, c.num_segments, 50)
    with pytest.raises(ValueError, match="NumPy arrays are not written in place"):
        c(t, out=np.zeros((50, 2)))
    with pytest.raises(ValueError, match=r"float64 of shape \(50, 2\); got float64 of shape \(49, 2\)"):
        c(t, out=c(t[:-1]))
    with pytest.raises(ValueError, match="tuple of 2 arrays"):
        c.derivatives(t, 1, out=c(t))
    q = c(t)
    with pytest.raises(ValueError, match="distinct arrays"):
        c.derivatives(t, 1, out=(q, q))
    c(t, out=q)
    with pytest.raises(ValueError, match="has been deleted"):
        c(t, out=q)


def test_segment_table_is_built_once_per_curve_and_dropped_with_it():
    import gc

    from betaverify.numeric import curves

    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    t = np.linspace(0, c.num_segments, 77)
    first = curves._prepared(c).table
    assert first is not None and curves._prepared(c).table is first
    # the cached table gives what a traced evaluation (which builds its own) gives
    with jax.enable_x64(True):
        traced = jax.jit(lambda curve, tt: curve(tt))(c, jax.numpy.asarray(t))
    assert np.array_equal(np.asarray(c(t)), np.asarray(traced))
    key = id(c)
    del c
    gc.collect()
    from betaverify.numeric import _util

    assert not any(k[0] == key for k in _util._ONCE)


def test_reverse_and_forward_mode_through_derivatives_agree_with_finite_differences():
    """d/d alpha1 of E_k = sum |Q^(k)(t)|^2 for k = 0, 1, 2 by jax.jacrev and jax.jacfwd, against
    central differences, order by order: the custom quotient rule of the continuous curve must
    transpose. (The three energies are one function, so the three orders compile once.)"""
    v = np.random.default_rng(5).normal(size=(N_VERT, 2))
    a1 = np.linspace(0.8, 1.9, N_VERT - 2)
    a2 = np.linspace(0.0, 2.0, N_VERT - 2)
    t = np.sort(np.random.default_rng(6).uniform(0, N_VERT - 3, 40))

    @jax.jit  # one compilation for the 2 (N_VERT - 2) differences, not a dispatch of every step
    def energies(alpha1):
        return jax.numpy.stack([jax.numpy.sum(q**2) for q in bn.ContinuousBetaSpline(v, alpha1, a2).derivatives(t, 2)])

    with jax.enable_x64(True):
        reverse = np.asarray(jax.jacrev(energies)(jax.numpy.asarray(a1)))
        forward = np.asarray(jax.jacfwd(energies)(jax.numpy.asarray(a1)))
        h = 1e-6
        central = np.stack([(np.asarray(energies(a1 + h * e)) - np.asarray(energies(a1 - h * e))) / (2 * h)
                            for e in np.eye(a1.size)], axis=1)
    assert reverse.shape == (3, a1.size)
    for order in range(3):
        rel_close(reverse[order], forward[order], 1e-12)
        np.testing.assert_allclose(reverse[order], central[order], rtol=1e-6, atol=1e-6 * np.abs(central[order]).max(),
                                   err_msg=f"order {order}")


def test_sorted_path_takes_another_divisor_as_block_when_points_are_no_whole_number_of_blocks():
    from betaverify.numeric.curves import _run_block

    assert _run_block(10**6, 64, 1000, 8) == 64
    assert _run_block(10**6 + 1, 64, 1000, 8) == 101  # 101 * 9901, odd: the only divisor in 48..128
    assert _run_block(1000040, 64, 1000, 8) == 92  # 92 and 115 divide it in 48..128: 92 a multiple of 4
    assert _run_block(4000, 64, 5, 8) == 80  # 50, 80, 100 (125 leaves 32 < 40 blocks): 80 and 100 multiples of 4, 80 nearer
    assert _run_block(999999, 64, 1000, 8) == 63  # 63, 77, 99, 117: all odd, 63 nearest to 64
    assert _run_block(10**6 + 3, 64, 1000, 8) == 64  # a prime: blocks of 64 and 3 points after them
    assert _run_block(707101, 64, 1000, 8) == 64  # 101 * 7001: 7001 blocks of 101, < 8 per segment
    assert _run_block(707101, 64, 1000, 7) == 101
    assert _run_block(203, 4, 5, 2) == 7


def test_sorted_path_widens_its_blocks_only_for_whole_blocks_and_many_per_segment():
    from betaverify.numeric.curves import _eval_t, _widened_block

    assert _widened_block(10**6, 64, 1000) == 64  # 10^6 is no whole number of 128-point blocks
    assert _widened_block(10**7, 64, 1000) == 128  # and no whole number of 256-point ones
    assert _widened_block(10**7 + 64, 64, 1000) == 64
    c = make("continuous", [(1.0 + 0.3 * k, 0.5 * k) for k in range(N_VERT - 2)])
    n = 2**16
    assert _widened_block(n, 64, c.num_segments) == 128  # 256 would leave 51 blocks per segment, < 64
    t = np.sort(np.random.default_rng(8).uniform(0, c.num_segments, n))
    t[:: n // 8] = np.floor(t[:: n // 8])  # some points exactly on joints
    t.sort()
    with jax.enable_x64(True):
        points = _eval_t(c, jax.numpy.asarray(t), 1, None, 64, 10**9)
    for a, b in zip(c.derivatives(t, 1), points):
        rel_close(a, b, 1e-13)
