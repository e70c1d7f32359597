"""The traced programs of the fit's solver loop (:mod:`betaverify.fit.core`): a chunk of
optimistix steps with its convergence statistics, foot points, and the final statistics.

They are the only part of a fit that needs optimistix and lineax, and only when a program is
traced: a process whose programs all come from the store (:mod:`betaverify.fit.programs`)
never imports this module, which saves those imports (about 0.3 s) in every warm fit.
"""

from __future__ import annotations

from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from .banded import recover_band
from .options import SOLVER_RESULTS, SolverChoice
from .problem import Data, Problem, cost, positions

__all__ = ["column_norms2", "finish", "foot_points", "scaled_gradient", "solve_chunk", "solver"]


class StepCostTest(optx.AbstractLeastSquaresSolver):
    """``solver`` that also stops after a kept step that lowered the cost ``C`` by at most
    ``ftol`` relative, ``C(y) - C(y + dy) <= ftol C(y)`` (the ``ftol`` test of MINPACK and
    scipy, per step; the cost at a rejected trial point is not kept by optimistix, and
    evaluating it again changed no fit of the benchmark while it grew every solver program).

    optimistix's own Cauchy test compares every residual and every unknown with its own
    size (``|dr_i| < atol + rtol |r_i|``), so a sample lying close to the curve, or an
    unknown near 0, holds it off until the ``atol`` floor: the solver ran whole chunks to
    confirm a fit that had stopped moving (on the glyph contours of
    ``experiments/bench_fit_glyphs.py``, 7522 steps in all, 5179 with this test). The caller
    believes a stop only at a small scaled gradient (:func:`betaverify.fit.core.chunk_verdict`),
    which catches a step shortened by damping far from the minimum.
    """

    solver: optx.AbstractLeastSquaresSolver
    ftol: float = eqx.field(static=True)

    @property
    def rtol(self):
        return self.solver.rtol

    @property
    def atol(self):
        return self.solver.atol

    @property
    def norm(self):
        return self.solver.norm

    def init(self, fn, y, args, options, f_struct, aux_struct, tags):
        return self.solver.init(fn, y, args, options, f_struct, aux_struct, tags), jnp.array(False)

    def step(self, fn, y, args, options, state, tags):
        inner, _ = state
        y_new, after, aux = self.solver.step(fn, y, args, options, inner, tags)
        kept = (after.num_accepted_steps > inner.num_accepted_steps) & ~inner.first_step
        before, now = jnp.sum(inner.f_info.residual**2), jnp.sum(after.f_info.residual**2)
        return y_new, (after, kept & (before - now <= self.ftol * before)), aux

    def terminate(self, fn, y, args, options, state, tags):
        inner, small = state
        stop, result = self.solver.terminate(fn, y, args, options, inner, tags)
        return stop | small, result

    def postprocess(self, fn, y, aux, args, options, state, tags, result):
        return self.solver.postprocess(fn, y, aux, args, options, state[0], tags, result)


class Marquardt(optx.AbstractGaussNewton):
    """Levenberg-Marquardt (optimistix's damped Newton descent and classical trust region)
    with constants nearer MINPACK's: a step is kept when the cost falls by at least ``1e-3``
    of the predicted reduction (optimistix: ``1e-2``), ``lambda`` is divided by 4 when it falls
    by at least half of it (optimistix: 99 %), and multiplied by 4 on a rejected step.

    With optimistix's constants ``lambda`` fell only where the quadratic model was almost
    exact, so on a curved problem (a tension running to its bound in softplus space) it
    stayed near its start and the steps short. On the glyph contours of
    ``experiments/bench_fit_glyphs.py`` with :class:`StepCostTest`, the median fit took 30
    steps (5179 in all), and 18 (2660) with these constants and :data:`LM_COLUMN`.
    """

    rtol: float
    atol: float
    norm: Callable
    descent: optx.DampedNewtonDescent
    search: optx.ClassicalTrustRegion
    verbose: Callable

    def __init__(self, rtol: float, atol: float, linear_solver):
        self.rtol, self.atol, self.norm = rtol, atol, optx.max_norm
        self.descent = optx.DampedNewtonDescent(linear_solver=linear_solver)
        self.search = optx.ClassicalTrustRegion(high_cutoff=0.5, low_cutoff=1e-3, high_constant=4.0, low_constant=0.25)
        self.verbose = _quiet


def _quiet(**_) -> None:
    """optimistix's ``verbose`` hook, silent."""


#: With ``t`` given, Levenberg-Marquardt's unknowns are scaled to Jacobian columns of this
#: norm, so that optimistix's first damping ``lambda = 1`` is ``1 / LM_COLUMN**2`` of the
#: diagonal of ``J^T J`` and the first step is close to Gauss-Newton's (MINPACK too starts with
#: a wide trust region). Where the ``t_k`` are unknowns the columns stay at norm 1: there the
#: first steps of the joint solve start from the alternation's result, and near-Gauss-Newton
#: steps in ``t`` moved samples to other segments and into another minimum (a glyph contour
#: of experiments/bench_fit_glyphs.py ended 8 % worse).
LM_COLUMN = 10.0


def solver(choice: SolverChoice, problem: Problem):
    """The least-squares solver ``choice`` names, on the problem's linear solver, with the
    per-step cost test of :class:`StepCostTest`."""
    name, rtol, atol, ftol = choice
    kinds = {"levenberg-marquardt": Marquardt, "gauss-newton": optx.GaussNewton, "dogleg": optx.Dogleg}
    return StepCostTest(kinds[name](rtol=rtol, atol=atol, linear_solver=problem.linear_solver()), ftol)


def column_norms2(problem: Problem, y, data: Data):
    """The squared column norms ``|J_j|^2`` of the residuals' Jacobian at ``y``.

    They sum the sample rows' local Jacobians (:meth:`Problem.local`) and the rows of the
    penalties and pins (smoothness ``lambda`` per neighbour in the natural scale, vertex
    anchor ``rho``, pinned ``t`` and tensions 1), without forming ``J``.
    """
    x = problem.effective(y, data)
    _, jac, idx = problem.local(x, data, with_jacobian=True)
    size = y.shape[0]
    column = jnp.zeros(size).at[idx].add(jnp.sum(jac * jac, axis=1) * (data.sqrt_w * data.sqrt_w)[:, None])
    if problem.mode != "uniform":
        scale = problem.natural_scale(x)
        lay = problem.layout()
        for key in ("z1", "z2"):
            if key in lay:
                joints = np.size(lay[key])
                neighbours = np.full(joints, 2.0)  # the differences a joint's alpha enters
                if not problem.closed:
                    neighbours[[0, -1]] -= 1.0
                column = column.at[lay[key]].add(neighbours * data.sqrt_smooth**2 * scale[lay[key]] ** 2)
    if problem.fit_vertices:
        column = column.at[problem.layout()["v"].ravel()].add(data.sqrt_anchor**2)
    if problem.num_t:
        t = y[problem.num_shape :]
        outside = (t < 0) | (t > problem.num_segments) if not problem.closed else jnp.zeros_like(t, dtype=bool)
        column = column.at[problem.num_shape :].add(1.0 - data.free + jnp.where(outside, (data.end_weight * data.sqrt_w) ** 2, 0.0))
    return column.at[problem.tension_index()].add(data.at_bound)


#: A Jacobian column whose squared norm is below this fraction of the largest is negligible:
#: its unknown moves the residuals by less than 1e-8 of what the others do.
NEGLIGIBLE_COLUMN = 1e-16


def scaled_gradient(problem: Problem, y, data: Data):
    """MINPACK's gradient test ``max_j |J_j . r| / (|J_j| |r|)`` over the unknowns whose
    column is not negligible (:data:`NEGLIGIBLE_COLUMN`; 0 for a zero residual); ``J^T r``
    is the cost's gradient.

    A negligible column is left out because its cosine is a ratio of two vanishing numbers:
    an ``alpha1`` running to 0 in log space (a glyph's crossing, ``alpha1 = 8.5e-10``) had
    cosine 0.017 although moving it to 0 would lower the cost by 1e-11 of itself."""
    r = problem.residuals(y, data)
    g = jax.grad(lambda x: cost(problem, x, data))(y)
    column = column_norms2(problem, y, data)
    norm_r = jnp.sqrt(jnp.sum(r * r))
    counted = column > NEGLIGIBLE_COLUMN * jnp.max(column)
    cosine = jnp.abs(g) / jnp.sqrt(jnp.where(counted, column, 1.0))
    cosine = jnp.where(counted, cosine, 0.0)
    return jnp.where(norm_r > 0, jnp.max(cosine) / jnp.where(norm_r > 0, norm_r, 1.0), 0.0)


@eqx.filter_jit
def solve_chunk(problem: Problem, choice: SolverChoice, y0, data: Data, max_steps: int):
    """One chunk of optimistix least-squares steps: ``(y, result code, steps, accepted steps,
    cost before, cost after, scaled gradient, rms of the sample distances)``; the code indexes
    :data:`~betaverify.fit.options.SOLVER_RESULTS` (its length for any other result). The
    accepted steps leave out the first, which only evaluates the start."""
    # Marquardt's scaling: steps in u = y / s with s_j = c / |J_j| at the chunk's start (c = 1, or
    # LM_COLUMN for Levenberg-Marquardt with t given), so
    # Levenberg-Marquardt damps lambda |D dy|^2 with D = diag |J_j| / c (MINPACK's) and dogleg's
    # trust region is |D dy| <= radius, rather than |dy|, which crawls along unknowns of small
    # columns (a tension near 0 in softplus space, a foot point on a flat stretch); on the
    # glyph contours of experiments/bench_fit_glyphs.py it halves the median steps (90 to 40).
    # The solver's relative step test is the same in u as in y; Gauss-Newton is unchanged.
    column = column_norms2(problem, y0, data)
    floor = NEGLIGIBLE_COLUMN * jnp.max(column)  # s at most 1e8 times the smallest: a vanishing column's step stays finite
    norm = LM_COLUMN if choice[0] == "levenberg-marquardt" and problem.num_t == 0 else 1.0
    s = jnp.where(column > 0, norm / jnp.sqrt(jnp.maximum(column, floor)), 1.0)
    sol = optx.least_squares(lambda u, data: problem.residuals(s * u, data), solver(choice, problem), y0 / s, data,
                             max_steps=max_steps, throw=False)
    code = jnp.asarray(len(SOLVER_RESULTS), dtype=jnp.int32)
    for index in reversed(range(len(SOLVER_RESULTS))):
        code = jnp.where(sol.result == getattr(optx.RESULTS, SOLVER_RESULTS[index]), index, code)
    y = s * sol.value
    q = positions(problem, problem.effective(y, data), data)
    real = data.sqrt_w > 0  # a size bucket's padding has weight 0 (:func:`sample_bucket`)
    rms = jnp.sqrt(jnp.sum(jnp.where(real, jnp.sum((q - data.samples) ** 2, axis=-1), 0.0)) / jnp.sum(real))
    accepted = jnp.maximum(sol.state[0].num_accepted_steps - 1, 0)
    return (y, code, sol.stats["num_steps"], accepted, cost(problem, y0, data), cost(problem, y, data),
            scaled_gradient(problem, y, data), rms)


@eqx.filter_jit
def foot_points(problem: Problem, y, data: Data, guess, window, per_segment: int = 32, iterations: int = 8):
    """Parameters of the points of the current curve nearest to the samples.

    First the nearest of ``per_segment`` grid points per segment among those
    within ``window`` of ``guess`` (chord length the first time, the previous
    ``t`` after an alternation round; cyclic distance on a closed curve), then Newton
    steps on ``|Q(t) - P_k|^2``, clipped to ``[0, n - 3]`` (open) or wrapped to
    ``[0, n)`` (closed). Chord length ignores how the vertices space the curve's
    parameter, the curve knows it; the window keeps a sample from jumping to another
    branch of a curve that passes close to itself.
    """
    curve = problem.curve(y, data.vertices)
    upper = float(problem.num_segments)
    grid = jnp.linspace(0.0, upper, per_segment * problem.num_segments + 1)
    points = curve(grid, check=False)

    def nearest(pg):
        p, g = pg
        dist = jnp.sum((points - p) ** 2, axis=-1)
        gap = jnp.abs(grid - g)
        if problem.closed:
            gap = jnp.minimum(gap, upper - gap)
        dist = jnp.where(gap <= window, dist, jnp.inf)
        return grid[jnp.argmin(dist)]

    t = jax.lax.map(nearest, (data.samples, guess), batch_size=256)

    def step(t, _):
        q, d1, d2 = curve.derivatives(t, 2, check=False)
        diff = q - data.samples
        g = jnp.sum(diff * d1, axis=-1)
        h = jnp.sum(d1 * d1, axis=-1) + jnp.sum(diff * d2, axis=-1)
        h = jnp.where(h > 1e-14, h, jnp.sum(d1 * d1, axis=-1) + 1e-14)
        t = t - g / h
        return (jnp.mod(t, upper) if problem.closed else jnp.clip(t, 0.0, upper)), None

    t, _ = jax.lax.scan(step, t, None, length=iterations)
    return t


@eqx.filter_jit
def finish(problem: Problem, y, data: Data, with_normal: bool):
    """Distances ``|Q(t_k) - P_k|``, the cost, the natural alphas and (``with_normal``) the
    band of ``J^T J`` over the sample rows (Schur-complemented over ``t``) with the
    ``d(natural)/dz`` scale, in one compiled call."""
    x = problem.effective(y, data)
    q = positions(problem, x, data)
    a1, a2 = problem.alphas(x)
    out = (jnp.linalg.norm(q - data.samples, axis=-1), cost(problem, y, data), a1, a2)
    if not with_normal:
        return out
    rows = data.samples.size

    def fn(x):
        return problem.residuals(x, data)[:rows]

    if problem.banded:
        _, jvp = jax.linearize(fn, y)
        vjp = jax.linear_transpose(jvp, y)
        band, _ = recover_band(lambda v: vjp(jvp(v))[0], problem.num_shape, problem.bandwidth(), problem.num_t)
    else:
        jac = jax.jacfwd(fn)(y)
        band = jac.T @ jac
    return (*out, band, problem.natural_scale(y))
