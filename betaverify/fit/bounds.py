"""Tensions at their bound ``alpha2 = 0``: the test of the active-set loop of :func:`~betaverify.fit.fit_shape`.

When the best tension of a joint is ``a2 = 0`` (on the boundary), ``z2 = softplus^-1(a2)``
drifts to ``-inf`` with steps that do not shrink in ``z``, so optimistix's Cauchy test
on ``y`` cannot pass (seen on real outlines). After a solve, the Gauss-Newton step
``Delta a2`` of the free unknowns is computed. A free joint whose step would cross zero
or land within ``BOUND_CAPTURE a2_j`` of it (``a2_j + Delta a2_j <= BOUND_CAPTURE a2_j``)
is fixed at ``a2_j = 0`` exactly (its ``z2`` is replaced by ``-inf`` inside the
residuals, so ``softplus`` gives 0 and no gradient, and a pin row holds the unused
``z2``). With ``t`` given, this capture is also tried between the chunks of a solve that
has not ended (the *early capture*, :func:`early_captures`; not in the joint solve over
``t``, for the reason given where :func:`~betaverify.fit.fit_shape` calls it): a tension
on its way to 0 is fixed as soon as a Gauss-Newton step would cross zero, instead of
drifting for the rest of the solve (on the 133 glyph contours of
``experiments/bench_fit_glyphs.py``, 132 with a tension at 0, the median fit took 220
solver steps without it and 89 with it, both before the scaled steps of
:func:`~betaverify.fit.kernels.solve_chunk`). A fixed joint is freed again when its
one-coordinate Newton step ``s_j = -g_j / h_j`` (natural gradient ``g_j = dC/da2_j``,
curvature ``h_j = (J_a^T J_a)_jj``) points into the domain (``s_j > BOUND_TOL``). The solve is repeated until the set is stable;
the fit has converged when the last solve did and every fixed joint satisfies the KKT
condition ``g_j >= 0`` (to ``BOUND_TOL`` in the step). The fixed joints are reported
(``FitResult.at_bound``) and get no standard error (a parameter on its bound is not a
free estimate).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from .problem import Data, Problem, cost, softplus_inverse

__all__ = ["BOUND_CAPTURE", "BOUND_ROUNDS", "BOUND_TOL", "apply_bound_changes", "bound_changes", "bound_test",
           "early_captures"]

#: A tension fixed at a2 = 0 is freed when its Newton step into the domain exceeds this.
BOUND_TOL = 1e-9
#: Re-solves of the active-set loop for tensions at their bound.
BOUND_ROUNDS = 8
#: A free tension is fixed at 0 when its Newton step would leave less than this fraction of it
#: (at a degenerate minimum on the bound, g -> 0 too and the step lands just above 0).
BOUND_CAPTURE = 1e-3


@eqx.filter_jit
def bound_test(problem: Problem, y, data: Data):
    """Per joint: the tension ``a2_j`` (0 where fixed), the full Gauss-Newton step of
    the free tensions ``Delta a2_j`` (0 where fixed), and for the fixed ones the
    one-coordinate step ``s_j = -g_j / h_j``, ``g_j = dC/da2_j``, ``h_j = (J_a^T J_a)_jj``.

    The Gauss-Newton step solves ``min |r + J_z dz|`` with the problem's own linear
    solver; ``Delta a2 = sigmoid(z2) dz`` is the same step in the natural parameters
    (a diagonal reparametrisation does not change it to first order). Coupled
    neighbours make the one-coordinate step too short there (about half, measured),
    so it is used only for the KKT sign test of the fixed joints: ``dC/dz2 = g
    sigmoid(z2)`` is inverted at ``z2 = -40`` (``a2 = 4e-18``) with nothing fixed;
    ``h_j`` sums the squared sample Jacobian entries of the joint's column (from
    :meth:`Problem.local`) and the smoothness rows' ``lambda`` per neighbour.
    """
    import lineax as lx  # at trace time only: a warm fit reads this program from the store

    z2 = jnp.asarray(problem.tension_index())
    fixed = data.at_bound
    probe = y.at[z2].set(jnp.where(fixed > 0, -40.0, y[z2]))
    unfixed = data._replace(at_bound=jnp.zeros_like(fixed))
    sig = jax.nn.sigmoid(probe[z2])
    g = jax.grad(lambda x: cost(problem, x, unfixed))(probe)[z2] / sig
    _, jac, idx = problem.local(probe, data, with_jacobian=True)
    column = jnp.zeros(y.shape[0]).at[idx].add(jnp.sum(jac * jac, axis=1) * (data.sqrt_w * data.sqrt_w)[:, None])
    h = column[z2] / (sig * sig)
    if problem.mode != "uniform":
        inner = 2.0 if problem.closed else jnp.full(z2.shape[0], 2.0).at[0].set(1.0).at[-1].set(1.0)
        h = h + data.sqrt_smooth * data.sqrt_smooth * inner
    step = jnp.where(h > 0, -g / jnp.where(h > 0, h, 1.0), -jnp.sign(g) * jnp.inf)
    operator = lx.JacobianLinearOperator(problem.residuals, y, data)
    dz = lx.linear_solve(operator, -problem.residuals(y, data), problem.linear_solver(), throw=False).value
    newton = jnp.where(fixed > 0, 0.0, jax.nn.sigmoid(y[z2]) * dz[z2])
    a2 = jnp.atleast_1d(problem.alphas(problem.effective(y, data))[1])
    return a2, newton, step


def bound_changes(at_bound, released, a2, newton, step):
    """The active-set update after :func:`bound_test` (module docstring), per joint:
    ``(free_up, capture)``, the fixed tensions to free (their step points into the domain
    by more than ``BOUND_TOL``) and the free ones to fix at 0 (their Gauss-Newton step
    leaves less than ``BOUND_CAPTURE`` of them, or they are within ``BOUND_TOL`` of 0 already:
    a step that overshot the bound leaves ``z2`` deep in softplus's tail, where ``d a2 / d z2``
    and with it the Gauss-Newton step vanish, so such a tension could neither return nor be
    captured; fixed, the KKT test frees it again if the data pull it up. A joint freed twice
    is not fixed again)."""
    free_up = (at_bound > 0) & (step > BOUND_TOL)
    capture = (at_bound == 0) & ((a2 + newton <= BOUND_CAPTURE * a2) | (a2 <= BOUND_TOL)) & (released < 2)
    return free_up, capture


def early_captures(at_bound, released, a2, newton, step):
    """The tensions to fix at 0 between two chunks of a solve that has not ended: the captures
    of :func:`bound_changes`, and no freeing (that waits for the solve's end, where the KKT
    sign is read at a converged point)."""
    return bound_changes(at_bound, released, a2, newton, step)[1]


def apply_bound_changes(y, z2_index, at_bound, free_up, capture, step):
    """``(y, at_bound)`` after :func:`bound_changes`: a captured ``z2`` is set to 0 (it is
    pinned there, unused) and a freed one to ``softplus^-1`` of its step into the domain."""
    y = np.array(y)
    y[z2_index[capture]] = 0.0
    y[z2_index[free_up]] = [softplus_inverse(max(s, 1e-6)) for s in step[free_up]]
    return y, np.where(capture, 1.0, np.where(free_up, 0.0, at_bound))
