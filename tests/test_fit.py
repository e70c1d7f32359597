"""betaverify.fit: recovery from noise-free data, noise level, far starts, the banded
solver and the hand-assembled Jacobian against their dense/autodiff twins, and
underdetermined / bad input detection.

Problems share shapes (n = 8 vertices, 120 samples) so each solver compiles once.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import pytest

from betaverify.fit import BandedCholesky, FitError, FitOptions, fit_shape
from betaverify.fit import core as fit_core
from betaverify.fit import problem as fit_problem
from betaverify.fit.bounds import BOUND_TOL, bound_test
from betaverify.fit.problem import Problem, softplus_inverse
from betaverify.fit.problem import Data
from betaverify.numeric import ContinuousBetaSpline, UniformBetaSpline

N_VERTICES, N_SAMPLES = 8, 120


def synthetic(seed: int, *, uniform: bool = False, beta2: bool = False):
    rng = np.random.default_rng(seed)
    n = N_VERTICES
    v = np.cumsum(rng.normal(size=(n, 2)), axis=0) + np.stack([2.0 * np.arange(n), np.zeros(n)], axis=1)
    a1 = np.exp(rng.uniform(-0.5, 0.5, n - 2))
    a2 = rng.uniform(0.0, 3.0, n - 2)
    if beta2:
        a1 = np.ones(n - 2)
    t = np.sort(rng.uniform(0.0, n - 3, N_SAMPLES))
    if uniform:
        a1, a2 = np.full(n - 2, a1[0]), np.full(n - 2, a2[0])
        curve = UniformBetaSpline(v, a1[0], a2[0])
    else:
        curve = ContinuousBetaSpline(v, a1, a2)
    return v, np.asarray(curve(t)), t, a1, a2


def test_noise_free_continuous_known_t_recovers_alphas_to_1e8():
    v, p, t, a1, a2 = synthetic(0)
    r = fit_shape(v, p, t)
    assert r.converged, r.status
    np.testing.assert_allclose(r.alpha1, a1, atol=1e-8)
    np.testing.assert_allclose(r.alpha2, a2, atol=1e-8)
    assert r.rms < 1e-10 and r.max_residual < 1e-9
    assert r.standard_errors is not None and r.standard_errors["alpha1"].shape == (N_VERTICES - 2,)


def test_noise_free_continuous_unknown_t_recovers_alphas_and_params_to_1e8():
    # True t uniform at random in [0, n - 3]; chord length alone is off by ~ a segment.
    for seed in (1, 2):
        v, p, t, a1, a2 = synthetic(seed)
        r = fit_shape(v, p)
        assert r.converged, r.status
        np.testing.assert_allclose(r.alpha1, a1, atol=1e-8)
        np.testing.assert_allclose(r.alpha2, a2, atol=1e-8)
        np.testing.assert_allclose(r.params, t, atol=1e-8)
        assert r.rms < 1e-10


def test_noise_free_beta2_and_uniform_known_t():
    v, p, t, a1, a2 = synthetic(3, beta2=True)
    r = fit_shape(v, p, t, options=FitOptions(mode="beta2"))
    assert r.converged and np.allclose(r.alpha2, a2, atol=1e-8) and np.all(r.alpha1 == 1.0)
    v, p, t, a1, a2 = synthetic(4, uniform=True)
    r = fit_shape(v, p, t, options=FitOptions(mode="uniform"))
    assert r.converged and np.allclose(r.alpha1, a1, atol=1e-8) and np.allclose(r.alpha2, a2, atol=1e-8)


def test_gaussian_noise_gives_rms_near_sigma_and_honest_standard_errors():
    v, p, t, a1, a2 = synthetic(5)
    sigma = 1e-3
    noisy = p + np.random.default_rng(50).normal(scale=sigma, size=p.shape)
    r = fit_shape(v, noisy, t)
    assert r.converged
    # |noise| in 2-D has mean square 2 sigma^2, less the p / m fraction absorbed by the fit.
    expected = sigma * np.sqrt(2 * (1 - 2 * (N_VERTICES - 2) / p.size))
    assert 0.8 < r.rms / expected < 1.2
    z = np.abs(r.alpha1 - a1) / r.standard_errors["alpha1"]
    assert np.median(z) < 2.0 and z.max() < 5.0


def test_start_far_from_truth_converges_or_says_it_did_not():
    v, p, t, a1, a2 = synthetic(0)
    r = fit_shape(v, p, t, options=FitOptions(alpha1_init=6.0, alpha2_init=25.0))
    if r.converged:
        np.testing.assert_allclose(r.alpha1, a1, atol=1e-6)
    else:
        assert r.status != "successful"
    starved = fit_shape(v, p, t, options=FitOptions(alpha1_init=6.0, alpha2_init=25.0, max_steps=2))
    assert not starved.converged and "max steps" in starved.status


def test_fit_vertices_recovers_perturbed_vertices():
    v, p, t, a1, a2 = synthetic(6)
    start = v + np.random.default_rng(60).normal(scale=0.05, size=v.shape)
    r = fit_shape(start, p, t, options=FitOptions(fit_vertices=True, smooth=0.0, vertex_anchor=0.0))
    assert r.converged
    assert r.rms < 1e-8
    # The default anchor towards the start biases the fit, by little: rms ~ 1e-5 of the 0.05 perturbation.
    anchored = fit_shape(start, p, t, options=FitOptions(fit_vertices=True, smooth=0.0))
    assert anchored.converged and 1e-10 < anchored.rms < 1e-5
    np.testing.assert_allclose(r.vertices, v, atol=1e-6)


@pytest.mark.parametrize("dense_up_to", [fit_problem.DENSE_JACOBIAN_COLUMNS, 0], ids=["dense rows", "sparse rows"])
def test_sparse_jacobian_matches_autodiff_through_the_numeric_curve(dense_up_to, monkeypatch):
    # Every case has at most 64 unknowns: with the limit at 0 the gather form of the JVP is checked.
    monkeypatch.setattr(fit_problem, "DENSE_JACOBIAN_COLUMNS", dense_up_to)
    rng = np.random.default_rng(7)
    n, count = 7, 30
    v = rng.normal(size=(n, 2))
    for mode, fit_v, num_t in [("continuous", False, 0), ("continuous", True, count), ("beta2", True, 0), ("uniform", True, count)]:
        problem = Problem(mode, fit_v, n, 2, num_t=num_t)
        with jax.enable_x64(True):
            t = np.sort(rng.uniform(0, n - 3, count))
            y = jnp.asarray(np.concatenate([rng.normal(size=problem.num_shape) * 0.3, t if num_t else []]))
            seg, u = fit_core._locate(t, n - 3)
            args = Data(jnp.asarray(v), jnp.zeros((count, 2)), jnp.asarray(seg), jnp.asarray(u), jnp.ones(count),
                        jnp.asarray(0.0), jnp.ones(count), jnp.asarray(t), jnp.zeros(problem.tension_index().size),
                        jnp.asarray(0.0), jnp.asarray(0.0))
            # Jitted: op by op, each of the many small primitives would be compiled on its own.
            ours = jax.jit(jax.jacfwd(lambda z: problem.residuals(z, args)[: 2 * count]))(y)

            def reference(z):
                curve = problem.curve(z, jnp.asarray(v))
                return curve(z[problem.num_shape :] if num_t else jnp.asarray(t), check=False).reshape(-1)

            np.testing.assert_allclose(np.asarray(ours), np.asarray(jax.jit(jax.jacfwd(reference))(y)), atol=1e-12)
            np.testing.assert_allclose(np.asarray(problem.residuals(y, args)[: 2 * count]), np.asarray(reference(y)), atol=1e-13)


@pytest.mark.parametrize("mode,fit_v,unknown_t,closed", [
    ("continuous", False, False, False), ("continuous", True, True, False), ("beta2", True, False, True),
    ("continuous", False, True, True), ("uniform", True, True, False)])
def test_column_norms_match_the_dense_jacobian(mode, fit_v, unknown_t, closed):
    """kernels.column_norms2, the scaling of every chunk's steps and the gradient test's
    denominators, sums without forming J what the dense autodiff Jacobian of the whole
    residual vector has: samples, smoothness, vertex anchor, t pins, end rows, tension pins."""
    from betaverify.fit import kernels

    rng = np.random.default_rng(11)
    n, count = 7, 30
    problem = Problem(mode, fit_v, n, 2, num_t=count if unknown_t else 0, closed=closed)
    with jax.enable_x64(True):
        t = np.sort(rng.uniform(0, problem.num_segments, count))
        if unknown_t and not closed:
            t[0], t[-1] = -0.2, problem.num_segments + 0.1  # outside: the end rows count
        seg, u = problem.locate(t)
        joints = problem.tension_index().size
        at_bound = np.zeros(joints)
        at_bound[min(1, joints - 1)] = 1.0
        free = np.ones(count)
        free[3] = 0.0
        y = jnp.asarray(np.concatenate([rng.normal(size=problem.num_shape) * 0.3, t if unknown_t else []]))
        data = Data(jnp.asarray(rng.normal(size=(n, 2))), jnp.asarray(rng.normal(size=(count, 2))), jnp.asarray(seg),
                    jnp.asarray(u), jnp.asarray(rng.uniform(0.5, 1.5, count)), jnp.asarray(0.7), jnp.asarray(free),
                    jnp.asarray(t if unknown_t else np.zeros(0)), jnp.asarray(at_bound), jnp.asarray(0.3),
                    jnp.asarray(2.0))
        dense = jax.jit(jax.jacfwd(lambda z: problem.residuals(z, data)))(y)
        ours = jax.jit(lambda z: kernels.column_norms2(problem, z, data))(y)
        np.testing.assert_allclose(np.asarray(ours), np.sum(np.asarray(dense) ** 2, axis=0), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("size,bandwidth,tail", [(10, 3, 0), (11, 1, 0), (23, 5, 7)])
def test_banded_cholesky_matches_dense_solve(size, bandwidth, tail):
    rng = np.random.default_rng(size)
    n = size + tail
    jac = np.zeros((3 * n, n))
    for i in range(3 * size):  # rows touching a window of <= bandwidth + 1 banded columns
        lo = min(i // 3, size - 1 - bandwidth) if size > bandwidth else 0
        jac[i, lo : lo + bandwidth + 1] = rng.normal(size=min(bandwidth + 1, size - lo))
    for k in range(tail):  # a tail column meets one window and itself only
        lo = rng.integers(0, size - bandwidth)
        rows = slice(3 * (size + k), 3 * (size + k) + 3)
        jac[rows, lo : lo + bandwidth + 1] = rng.normal(size=(3, bandwidth + 1))
        jac[rows, size + k] = rng.normal(size=3)
    normal = jac.T @ jac + 0.1 * np.eye(n)
    rhs = rng.normal(size=n)
    with jax.enable_x64(True):
        op = lx.TaggedLinearOperator(lx.MatrixLinearOperator(jnp.asarray(normal)), lx.positive_semidefinite_tag)
        x = lx.linear_solve(op, jnp.asarray(rhs), BandedCholesky(size, bandwidth, tail)).value
    np.testing.assert_allclose(np.asarray(x), np.linalg.solve(normal, rhs), atol=1e-10)


def test_underdetermined_problems_are_reported_before_solving():
    v, p, t, *_ = synthetic(0)
    with pytest.raises(FitError, match="underdetermined: 4 residuals"):
        fit_shape(v, p[:2], t[:2])
    # No samples on segments 2 and 3: joint 3 touches only those.
    keep = (t < 2) | (t >= 4)
    with pytest.raises(FitError, match="joint 3 touches segments \\[2, 3\\]"):
        fit_shape(v, p[keep], t[keep])
    with pytest.raises(FitError, match="vertex"):
        keep = t >= 1.0
        fit_shape(v, p[keep], t[keep], options=FitOptions(fit_vertices=True, smooth=1.0))


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"samples": np.full((5, 2), np.nan)}, "finite"),
        ({"samples": np.zeros((5, 3))}, "dimension 3"),
        ({"vertices": np.zeros((3, 2))}, "at least 4 control vertices"),
        ({"params": np.full(120, 9.0)}, "must lie in \\[0, 5\\]"),
        ({"params": np.zeros(7)}, "7 values for 120 samples"),
        ({"options": FitOptions(smooth=-1.0)}, "smooth"),
        ({"options": FitOptions(solver="newton")}, "unknown solver"),
        ({"weights": np.zeros(120)}, "weights must be > 0"),
    ],
)
def test_bad_input_is_rejected_with_a_precise_message(kwargs, message):
    v, p, t, *_ = synthetic(0)
    call = {"vertices": v, "samples": p, "params": t} | kwargs
    with pytest.raises(FitError, match=message):
        fit_shape(call.pop("vertices"), call.pop("samples"), call.pop("params"), **call)


# -- tensions on their bound alpha2 = 0 (the active-set loop) -------------------

AT_ZERO = [1, 3, 4]


def synthetic_with_zero_tensions(seed: int):
    v, _, t, a1, a2 = synthetic(seed)
    a2[AT_ZERO] = 0.0
    return v, np.asarray(ContinuousBetaSpline(v, a1, a2)(t)), t, a1, a2


def test_tensions_on_the_bound_are_fixed_at_zero_and_the_fit_converges():
    v, p, t, a1, a2 = synthetic_with_zero_tensions(8)
    r = fit_shape(v, p, t)
    assert r.converged, r.status
    assert r.at_bound == AT_ZERO
    assert np.all(r.alpha2[AT_ZERO] == 0.0)
    np.testing.assert_allclose(r.alpha1, a1, atol=1e-8)
    np.testing.assert_allclose(r.alpha2, a2, atol=1e-8)
    se = r.standard_errors["alpha2"]
    assert np.all(np.isnan(se[AT_ZERO])) and np.all(np.isfinite(np.delete(se, AT_ZERO)))
    out = r.to_json()
    assert out["alpha2_at_bound"] == AT_ZERO and out["standard_errors"]["alpha2"][AT_ZERO[0]] is None


def no_early_captures(at_bound, *_):
    return np.zeros(np.shape(at_bound), dtype=bool)


def test_without_the_active_set_a_zero_tension_does_not_converge(monkeypatch):
    # With no capture during the solve and no re-solve allowed, a tension whose step leaves the
    # domain cannot be fixed at 0: not converged.
    v, p, t, _, _ = synthetic_with_zero_tensions(8)
    monkeypatch.setattr(fit_core, "BOUND_ROUNDS", 0)
    monkeypatch.setattr(fit_core, "early_captures", no_early_captures)
    r = fit_shape(v, p, t)
    assert not r.converged and r.at_bound == []


def test_the_early_capture_fixes_zero_tensions_during_the_solve_and_saves_steps(monkeypatch):
    # Captured between chunks, the tensions heading for 0 stop drifting towards z2 = -inf: the same
    # joints end on the bound, the same alphas, in fewer solver steps than capturing only at the end.
    v, p, t, a1, a2 = synthetic_with_zero_tensions(8)
    early = fit_shape(v, p, t)
    monkeypatch.setattr(fit_core, "early_captures", no_early_captures)
    late = fit_shape(v, p, t)
    assert early.converged and late.converged
    assert early.at_bound == late.at_bound == AT_ZERO
    np.testing.assert_allclose(early.alpha2, late.alpha2, atol=1e-8)
    assert early.iterations < late.iterations, (early.iterations, late.iterations)


def test_noisy_data_from_negative_tensions_and_unknown_params_converges_on_the_bound():
    # Data from alpha2 = -0.5 (allowed by delta > 0, outside the fit's domain) at AT_ZERO:
    # the constrained optimum is on the bound there with a clearly positive gradient, noise or not.
    v, _, t, a1, a2 = synthetic(9)
    a2[AT_ZERO] = -0.5
    p = np.asarray(ContinuousBetaSpline(v, a1, a2)(t))
    noisy = p + np.random.default_rng(90).normal(scale=1e-3, size=p.shape)
    r = fit_shape(v, noisy)
    assert r.converged, r.status
    assert r.at_bound == AT_ZERO and np.all(r.alpha2[AT_ZERO] == 0.0)
    assert np.all(np.delete(r.alpha2, AT_ZERO) > 0)


def test_bound_test_kkt_sign_frees_a_tension_wrongly_fixed():
    # Joint 2 has true alpha2 > 0: fixed at 0, its Newton step points into the domain (KKT fails),
    # while a joint whose true alpha2 is 0 shows no such step.
    v, p, t, a1, a2 = synthetic_with_zero_tensions(8)
    problem = Problem("continuous", False, N_VERTICES, 2)
    seg, u = fit_core._locate(t, N_VERTICES - 3)
    with jax.enable_x64(True):
        z1 = np.log(a1)
        z2 = np.array([softplus_inverse(a) if a > 0 else 0.0 for a in a2])
        y = jnp.asarray(problem.pack(z1, z2, v))
        for joint, should_free in ((2, True), (AT_ZERO[0], False)):
            fixed = np.zeros(N_VERTICES - 2)
            fixed[AT_ZERO] = 1.0
            fixed[joint] = 1.0
            args = Data(jnp.asarray(v), jnp.asarray(p), jnp.asarray(seg), jnp.asarray(u), jnp.ones(len(t)),
                        jnp.asarray(0.0), jnp.ones(len(t)), jnp.zeros(0), jnp.asarray(fixed), jnp.asarray(0.0), jnp.asarray(0.0))
            a2_now, newton, step = (np.asarray(x) for x in bound_test(problem, y, args))
            assert a2_now[joint] == 0.0 and newton[joint] == 0.0
            assert (step[joint] > BOUND_TOL) == should_free, step


def test_the_verdicts_between_chunks_believe_the_solvers_own_test_only_near_a_stationary_point():
    """core.chunk_verdict / limit_verdict (module docstring, "Convergence"): optimistix's Cauchy
    test ends a solve only where the scaled gradient is at most sqrt(gtol) or the residual is
    at its floor (a collapsed trust region passes it too); a cost that rose by rounding over a
    chunk has not decreased, so it is the cost-decrease test, or at the step limit "stalled";
    a larger rise is neither."""
    from betaverify.fit.options import SOLVER_RESULTS

    opts = FitOptions()
    successful, max_steps = SOLVER_RESULTS.index("successful"), SOLVER_RESULTS.index("nonlinear_max_steps_reached")
    assert fit_core.chunk_verdict(successful, 5, 1e-4, 1e-6, 1e-13, 1.0, opts) == ("solver-tolerance", "")
    assert fit_core.chunk_verdict(successful, 5, 1e-4, 0.09, 1e-13, 1.0, opts) is None
    assert fit_core.chunk_verdict(successful, 5, 1e-13, 0.09, 1e-13, 1.0, opts) == ("solver-tolerance", "")
    assert fit_core.chunk_verdict(max_steps, 5, 1e-4, 0.09, -1.6e-14, 1.0, opts)[0] == "cost-decrease"
    assert fit_core.chunk_verdict(max_steps, 5, 1e-4, 0.09, 1e-3, 1.0, opts) is None
    assert fit_core.limit_verdict(-1.6e-14, 5, 200, opts)[0] == "stalled"
    assert fit_core.limit_verdict(1e-3, 5, 200, opts)[0] == "step-limit"
    # A rise beyond rounding (Gauss-Newton does not guarantee a decrease) is neither.
    assert fit_core.chunk_verdict(max_steps, 5, 1e-4, 0.09, -1e-3, 1.0, opts) is None
    assert fit_core.limit_verdict(-1e-3, 5, 200, opts)[0] == "step-limit"
    # A chunk whose steps were all rejected left the cost unchanged while the trust region shrank:
    # no convergence either way.
    assert fit_core.chunk_verdict(max_steps, 0, 1e-4, 0.09, 0.0, 1.0, opts) is None
    assert fit_core.limit_verdict(0.0, 0, 200, opts)[0] == "step-limit"


def test_standard_errors_of_an_underflowed_alpha_are_a_note_not_a_crash():
    """An alpha1 = exp(z1) that underflowed to 0 has d alpha / dz = 0: J^T J in the natural
    parameters is not finite, so the errors are a note (it was an SVD that did not converge)."""
    from betaverify.fit.uncertainty import standard_errors

    problem = Problem("continuous", False, N_VERTICES, 2)
    size, k = problem.num_shape, 2 * problem.bandwidth() + 1
    band = np.zeros((k, size))
    band[np.arange(size) % k, np.arange(size)] = 2.0  # the colour products of 2 I
    scale = np.ones(size)
    weights = np.ones(N_SAMPLES)
    finished = (np.full(N_SAMPLES, 1e-3), None, None, None, band, scale)
    errors, note = standard_errors(problem, finished, weights, FitOptions(), True)
    assert errors is not None and note == "" and np.all(np.isfinite(errors["alpha1"]))
    scale[problem.layout()["z1"][2]] = 0.0
    errors, note = standard_errors(problem, finished, weights, FitOptions(), True)
    assert errors is None and "went to 0 or infinity" in note


def test_an_active_set_change_that_leaves_the_cost_higher_is_undone(monkeypatch):
    """fit_shape and fit_batch return their best solve when a later active set ends worse (a
    tension fixed at 0 by a Gauss-Newton step of a solve far from its minimum, seen in a joint
    solve over t): here the active-set loop is made to fix a tension of 1.4 at 0 once, and
    nothing after; without the rule the fit comes back with it on the bound, cost above 0."""
    from betaverify.fit import batch as fit_batch_module
    from betaverify.fit import fit_batch

    v, p, t, a1, a2 = synthetic(0)
    assert a2[2] > 1.0

    def forced(calls):
        def bound_changes(at_bound, released, a2_now, newton, step):
            free_up, capture = np.zeros(at_bound.shape, bool), np.zeros(at_bound.shape, bool)
            capture[2] = not calls
            calls.append(1)
            return free_up, capture
        return bound_changes

    monkeypatch.setattr(fit_core, "bound_changes", forced([]))
    r = fit_shape(v, p, t)
    assert r.at_bound == [] and r.termination == "active-set" and not r.converged
    np.testing.assert_allclose(r.alpha2, a2, atol=1e-8)
    calls = []
    monkeypatch.setattr(fit_batch_module, "bound_changes", forced(calls))
    batch = fit_batch(v[None], p[None], t[None])
    assert len(calls) >= 2 and batch.at_bound == [[]] and batch.termination == ["active-set"]
    np.testing.assert_allclose(batch.alpha2[0], a2, atol=1e-8)


def test_the_gradient_test_leaves_out_negligible_columns():
    """kernels.scaled_gradient is MINPACK's cosine max_j |J_j . r| / (|J_j| |r|) of the dense
    Jacobian over the columns above NEGLIGIBLE_COLUMN of the largest. An alpha1 run towards 0
    in log space (z1 = -30) keeps a cosine of its own, the ratio of two vanishing numbers,
    which held a converged glyph fit off its gradient test: here the other unknowns are
    solved (their cosines ~0) and that one alone would fail the test."""
    from betaverify.fit import kernels

    rng = np.random.default_rng(5)
    n, count = 7, 40
    problem = Problem("continuous", False, n, 2)
    with jax.enable_x64(True):
        t = np.sort(rng.uniform(0, problem.num_segments, count))
        seg, u = problem.locate(t)
        vertices = jnp.asarray(rng.normal(size=(n, 2)))
        data = Data(vertices, jnp.zeros((count, 2)), jnp.asarray(seg), jnp.asarray(u), jnp.ones(count),
                    jnp.asarray(0.0), jnp.ones(count), jnp.zeros(0), jnp.zeros(problem.tension_index().size),
                    jnp.asarray(0.0), jnp.asarray(0.0))
        y = rng.normal(size=problem.num_shape) * 0.3
        vanishing = problem.layout()["z1"][2]
        y[vanishing] = -30.0  # alpha1 = 9e-14, in the curve the samples come from too
        samples = np.asarray(problem.residuals(jnp.asarray(y), data)[: 2 * count]).reshape(count, 2)
        data = data._replace(samples=jnp.asarray(samples + rng.normal(scale=0.01, size=samples.shape)))
        jacobian = jax.jit(jax.jacfwd(lambda z: problem.residuals(z, data)))
        residuals = jax.jit(lambda z: problem.residuals(z, data))
        others = np.arange(y.size) != vanishing
        for _ in range(30):  # Gauss-Newton on the other unknowns
            jac, r = np.asarray(jacobian(jnp.asarray(y))), np.asarray(residuals(jnp.asarray(y)))
            y[others] -= np.linalg.lstsq(jac[:, others], r, rcond=None)[0]
        jac, r = np.asarray(jacobian(jnp.asarray(y))), np.asarray(residuals(jnp.asarray(y)))
        norms2 = np.sum(jac**2, axis=0)
        cos = np.abs(jac.T @ r) / np.sqrt(norms2) / np.linalg.norm(r)
        counted = norms2 > kernels.NEGLIGIBLE_COLUMN * norms2.max()
        assert list(np.flatnonzero(~counted)) == [vanishing]
        assert cos[counted].max() < 1e-8 < 1e-3 < cos[vanishing]
        ours = float(jax.jit(lambda z: kernels.scaled_gradient(problem, z, data))(jnp.asarray(y)))
        assert ours == pytest.approx(cos[counted].max(), rel=1e-6, abs=1e-12)
