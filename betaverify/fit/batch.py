"""Fit many independent curves of the same shape in one call.

A batch is ``B`` problems with the same ``n`` (vertices), ``N`` (samples), ``d`` and
options (open or closed curves), parameters ``t`` known. The single-problem solve of
:mod:`betaverify.fit.core` (Levenberg-Marquardt with the banded normal-equation
solver) is ``jax.vmap``-ed over the batch, so one compile serves every curve and
XLA runs them as one vectorised program (a batched ``while_loop`` runs until the
slowest problem has converged; finished ones are masked).

Devices. When several JAX devices are visible the batch axis is sharded across
them: the inputs are placed with ``NamedSharding(Mesh(devices, ("batch",)),
PartitionSpec("batch"))`` (the batch padded to a multiple of the device count by
repeating the last problem) and the jitted, vmapped solve runs SPMD, each device
solving its slice with no communication. On CPU, test with
``XLA_FLAGS=--xla_force_host_platform_device_count=4``.

Multi-host. The same code runs on several hosts under ``jax.distributed``: start
every process with ``jax.distributed.initialize(coordinator_address=...,
num_processes=..., process_id=...)`` (or with no arguments on a managed cluster),
after which ``jax.devices()`` lists the devices of all hosts and the mesh above
spans them. Each process passes the *whole* batch (or builds its global array with
``jax.make_array_from_process_local_data`` from its local rows) and gets back the
global results. No process pool is involved.

Tensions on their bound. The batched solve has no active-set loop (it would need
host-side decisions per problem between solves): a problem whose best ``alpha2``
is 0 reports ``converged = False`` ("max steps") with settled values. Refit those
problems with :func:`betaverify.fit.fit_shape`, which fixes such tensions at 0 and
checks the KKT condition (see :mod:`betaverify.fit.core`).
"""

from __future__ import annotations

from dataclasses import dataclass

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from .core import _check_determined, _start, _validate
from .kernels import solver
from .options import FitError, FitOptions
from .problem import Data, Problem, positions

__all__ = ["BatchFitResult", "fit_batch"]


@dataclass
class BatchFitResult:
    """Per-problem results, stacked on a leading batch axis (NumPy float64).

    Attributes:
        alpha1, alpha2: ``(B, n - 2)``.
        rms, max_residual, cost: ``(B,)``.
        iterations: ``(B,)`` solver steps.
        converged: ``(B,)`` the solver reported success.
        devices: how many devices the batch was sharded over.
    """

    alpha1: np.ndarray
    alpha2: np.ndarray
    rms: np.ndarray
    max_residual: np.ndarray
    cost: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    devices: int


@eqx.filter_jit
def _batched(problem: Problem, solver, y0, data: Data, max_steps: int):
    def one(y0, data):
        sol = optx.least_squares(problem.residuals, solver, y0, data, max_steps=max_steps, throw=False)
        y = sol.value
        r = problem.residuals(y, data)
        q = positions(problem, y, data)
        dist = jnp.linalg.norm(q - data.samples, axis=-1)
        a1, a2 = problem.alphas(y)
        a1 = jnp.broadcast_to(a1, (problem.joints,))
        a2 = jnp.broadcast_to(a2, (problem.joints,))
        ok = sol.result == optx.RESULTS.successful
        return a1, a2, dist, 0.5 * jnp.sum(r * r), sol.stats["num_steps"], ok

    return jax.vmap(one)(y0, data)


def fit_batch(vertices, samples, params, *, weights=None, options: FitOptions | None = None, devices=None) -> BatchFitResult:
    """Fit ``B`` same-shaped problems with known parameters.

    Args:
        vertices: ``(B, n, d)``.
        samples: ``(B, N, d)``.
        params: ``(B, N)`` in ``[0, n - 3]`` (closed: ``[0, n]``).
        weights: ``(B, N)`` or ``None``.
        options: :class:`FitOptions` (``fit_vertices`` is supported; ``t`` must be given).
        devices: devices to shard over (default ``jax.devices()``).

    Raises:
        FitError: malformed input or an underdetermined problem, naming the batch index.
    """
    opts = options or FitOptions()
    v = np.asarray(vertices, dtype=np.float64)
    p = np.asarray(samples, dtype=np.float64)
    t = np.asarray(params, dtype=np.float64)
    if v.ndim != 3 or p.ndim != 3 or t.ndim != 2:
        raise FitError(f"fit_batch needs vertices (B, n, d), samples (B, N, d), params (B, N); got {v.shape}, {p.shape}, {t.shape}")
    if not (v.shape[0] == p.shape[0] == t.shape[0]) or v.shape[0] == 0:
        raise FitError(f"batch sizes differ or are empty: {v.shape[0]}, {p.shape[0]}, {t.shape[0]}")
    w = np.ones(t.shape) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != t.shape:
        raise FitError(f"weights must have shape {t.shape}; got {w.shape}")
    b, n, d = v.shape
    problem = Problem(opts.mode, opts.fit_vertices, n, d, closed=opts.closed)
    segments, us = [], []
    for i in range(b):
        try:
            _validate(v[i], p[i], t[i], w[i], opts)
            seg, u = problem.locate(t[i])
            _check_determined(opts, n, d, seg, p[i].size)
        except FitError as exc:
            raise FitError(f"batch problem {i}: {exc}") from None
        segments.append(seg)
        us.append(u)
    devices = list(devices if devices is not None else jax.devices())
    k = len(devices)
    pad = (-b) % k

    def padded(x):
        return np.concatenate([x, np.repeat(x[-1:], pad, axis=0)]) if pad else x

    with jax.enable_x64(True):
        y0 = np.stack([_start(problem, opts, v[i]) for i in range(b)])
        host = (
            padded(v), padded(p), padded(np.stack(segments)), padded(np.stack(us)), padded(np.sqrt(w)),
            np.full(b + pad, np.sqrt(opts.smooth)), np.ones((b + pad, p.shape[1])), np.zeros((b + pad, 0)),
            np.zeros((b + pad, problem.joints if opts.mode != "uniform" else 1)),
            np.sqrt(opts.vertex_anchor * padded(w).sum(axis=1) / n) if opts.fit_vertices else np.zeros(b + pad),
            np.zeros(b + pad),  # no end rows: t is known
        )
        host_y = padded(y0)
        if k > 1:
            sharding = NamedSharding(Mesh(np.asarray(devices), ("batch",)), PartitionSpec("batch"))
            data = Data(*(jax.device_put(jnp.asarray(a), sharding) for a in host))
            y = jax.device_put(jnp.asarray(host_y), sharding)
        else:
            data = Data(*(jnp.asarray(a) for a in host))
            y = jnp.asarray(host_y)
        a1, a2, dist, cost, steps, ok = _batched(problem, solver((opts.solver, opts.rtol, opts.atol), problem), y, data, int(opts.max_steps))
        a1, a2, dist, cost, steps, ok = (np.asarray(x)[:b] for x in (a1, a2, dist, cost, steps, ok))
    return BatchFitResult(
        alpha1=a1,
        alpha2=a2,
        rms=np.sqrt(np.mean(dist**2, axis=1)),
        max_residual=dist.max(axis=1),
        cost=cost,
        iterations=steps.astype(np.int64),
        converged=ok.astype(bool),
        devices=k,
    )
