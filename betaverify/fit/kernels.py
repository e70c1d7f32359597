"""The traced programs of the fit's solver loop (:mod:`betaverify.fit.core`): a chunk of
optimistix steps with its convergence statistics, foot points, and the final statistics.

They are the only part of a fit that needs optimistix and lineax, and only when a program is
traced: a process whose programs all come from the store (:mod:`betaverify.fit.programs`)
never imports this module, which saves those imports (about 0.3 s) in every warm fit.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from .banded import recover_band
from .options import SOLVER_RESULTS, SolverChoice
from .problem import Data, Problem, cost, positions

__all__ = ["column_norms2", "finish", "foot_points", "scaled_gradient", "solve_chunk", "solver"]


def solver(choice: SolverChoice, problem: Problem):
    """The optimistix least-squares solver ``choice`` names, on the problem's linear solver."""
    name, rtol, atol = choice
    kinds = {"levenberg-marquardt": optx.LevenbergMarquardt, "gauss-newton": optx.GaussNewton, "dogleg": optx.Dogleg}
    return kinds[name](rtol=rtol, atol=atol, linear_solver=problem.linear_solver())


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


def scaled_gradient(problem: Problem, y, data: Data):
    """MINPACK's gradient test ``max_j |J_j . r| / (|J_j| |r|)`` over the unknowns with a
    nonzero column (0 for a zero residual); ``J^T r`` is the cost's gradient."""
    r = problem.residuals(y, data)
    g = jax.grad(lambda x: cost(problem, x, data))(y)
    column = column_norms2(problem, y, data)
    norm_r = jnp.sqrt(jnp.sum(r * r))
    cosine = jnp.abs(g) / jnp.sqrt(jnp.where(column > 0, column, 1.0))
    cosine = jnp.where(column > 0, cosine, 0.0)
    return jnp.where(norm_r > 0, jnp.max(cosine) / jnp.where(norm_r > 0, norm_r, 1.0), 0.0)


@eqx.filter_jit
def solve_chunk(problem: Problem, choice: SolverChoice, y0, data: Data, max_steps: int):
    """One chunk of optimistix least-squares steps: ``(y, result code, steps, cost before,
    cost after, scaled gradient, rms of the sample distances)``; the code indexes
    :data:`~betaverify.fit.options.SOLVER_RESULTS` (its length for any other result)."""
    # Marquardt's scaling: steps in u = y / s with s_j = 1 / |J_j| at the chunk's start, so
    # Levenberg-Marquardt damps lambda |D dy|^2 with D = diag |J_j| (MINPACK's) and dogleg's
    # trust region is |D dy| <= radius, rather than |dy|, which crawls along unknowns of small
    # columns (a tension near 0 in softplus space, a foot point on a flat stretch); on the
    # glyph contours of experiments/bench_fit_glyphs.py it halves the median steps (90 to 40).
    # The solver's relative step test is the same in u as in y; Gauss-Newton is unchanged.
    column = column_norms2(problem, y0, data)
    floor = 1e-16 * jnp.max(column)  # s at most 1e8 times the smallest: a vanishing column's step stays finite
    s = jnp.where(column > 0, 1.0 / jnp.sqrt(jnp.maximum(column, floor)), 1.0)
    sol = optx.least_squares(lambda u, data: problem.residuals(s * u, data), solver(choice, problem), y0 / s, data,
                             max_steps=max_steps, throw=False)
    code = jnp.asarray(len(SOLVER_RESULTS), dtype=jnp.int32)
    for index in reversed(range(len(SOLVER_RESULTS))):
        code = jnp.where(sol.result == getattr(optx.RESULTS, SOLVER_RESULTS[index]), index, code)
    y = s * sol.value
    q = positions(problem, problem.effective(y, data), data)
    real = data.sqrt_w > 0  # a size bucket's padding has weight 0 (:func:`sample_bucket`)
    rms = jnp.sqrt(jnp.sum(jnp.where(real, jnp.sum((q - data.samples) ** 2, axis=-1), 0.0)) / jnp.sum(real))
    return (y, code, sol.stats["num_steps"], cost(problem, y0, data), cost(problem, y, data),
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
