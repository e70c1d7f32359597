"""Fit many independent curves of the same shape in one call: the solver loop of
:func:`~betaverify.fit.fit_shape` run on many problems side by side.

A batch is ``B`` problems with the same ``n`` (vertices), ``N`` (samples), ``d`` and
options (open or closed curves), parameters ``t`` known. Each problem goes through exactly
the loop of :mod:`betaverify.fit.core` (chunks of ``CHUNK_STEPS`` optimistix steps, the
convergence tests of :func:`~betaverify.fit.core.chunk_verdict` after each chunk, then the
active set of tensions at ``alpha2 = 0`` of :mod:`betaverify.fit.bounds`), and gets the same
termination, ``converged`` flag and fixed joints as a :func:`fit_shape` of it alone.

Slots. ``width`` problems are solved at a time, as one ``jax.vmap``-ed program over the
slots (one compile serves every chunk of every problem). After each chunk the host applies
each slot's tests; a problem that has ended leaves its slot, and the next problem of the
batch takes it. So the work is the sum of the problems' own steps, not the batch size times
the slowest problem's (a vmapped ``while_loop`` runs every lane until the last is done),
and a problem whose tension settles on its bound is fixed there by the active set instead
of running to ``max_steps``. Idle slots (fewer problems left than slots) repeat problem 0;
their results are discarded.

Devices. When several JAX devices are visible the slot axis is sharded across them: the
inputs are placed with ``NamedSharding(Mesh(devices, ("batch",)), PartitionSpec("batch"))``
(the width a multiple of the device count) and each jitted, vmapped program runs SPMD, each
device solving its slots with no communication. On CPU, test with
``XLA_FLAGS=--xla_force_host_platform_device_count=4``.

Multi-host. The same code runs on several hosts under ``jax.distributed``: start every
process with ``jax.distributed.initialize(coordinator_address=..., num_processes=...,
process_id=...)`` (or with no arguments on a managed cluster), after which ``jax.devices()``
lists the devices of all hosts and the mesh above spans them. Each process passes the
*whole* batch and gets back the global results. No process pool is involved.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import jax
import numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from . import programs
from .bounds import BOUND_ROUNDS, apply_bound_changes, bound_changes, bound_test, early_captures
from .core import CHUNK_STEPS, _check_determined, _start, _validate, chunk_verdict, limit_verdict
from .options import TERMINATIONS, FitError, FitOptions, SolverChoice
from .problem import Data, Problem

__all__ = ["WIDTH", "BatchFitResult", "fit_batch"]

#: Problems solved side by side (the slots of the module docstring), by default.
WIDTH = 32


@dataclass
class BatchFitResult:
    """Per-problem results, stacked on a leading batch axis (NumPy float64).

    Attributes:
        alpha1, alpha2: ``(B, n - 2)`` (closed: ``(B, n)``).
        rms, max_residual, cost: ``(B,)``.
        iterations: ``(B,)`` solver steps, the active set's re-solves included.
        converged: ``(B,)`` the problem's last solve met a convergence test and its active
            set settled (:data:`~betaverify.fit.TERMINATIONS`).
        termination: ``B`` keys of :data:`~betaverify.fit.TERMINATIONS`.
        at_bound: ``B`` lists of the joints whose tension was fixed at ``alpha2 = 0``.
        devices: how many devices the slots were sharded over.
    """

    alpha1: np.ndarray
    alpha2: np.ndarray
    rms: np.ndarray
    max_residual: np.ndarray
    cost: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    termination: list[str]
    at_bound: list[list[int]]
    devices: int


@lru_cache(maxsize=None)
def _vmapped(name: str, problem: Problem, choice: SolverChoice, chunk: int):
    """The program ``name`` of one problem, vmapped over the slots and jitted."""
    from . import kernels  # imports optimistix

    if name == "solve":
        return jax.jit(jax.vmap(lambda y, data: _solve_and_test(problem, choice, y, data, chunk)))
    return jax.jit(jax.vmap(lambda y, data: kernels.finish(problem, y, data, False)))


def _solve_and_test(problem: Problem, choice: SolverChoice, y, data: Data, chunk: int):
    """A chunk of solver steps, then the bound test at its end: every slot that ran a chunk
    takes the test next (the solve ended, or an early capture may come), so one program
    serves both (one program fewer to compile, store and load, one call fewer per round)."""
    from . import kernels  # imports optimistix

    out = kernels.solve_chunk(problem, choice, y, data, chunk)
    return (*out, *bound_test(problem, out[0], data))


class _Programs:
    """Calls of the vmapped programs on the slots: through the program store
    (:mod:`betaverify.fit.programs`) on one device, jitted on the sharded slots on several."""

    def __init__(self, problem: Problem, choice: SolverChoice, devices: list):
        self.problem, self.choice = problem, choice
        self.sharding = (NamedSharding(Mesh(np.asarray(devices), ("batch",)), PartitionSpec("batch"))
                         if len(devices) > 1 else None)

    def __call__(self, name: str, y, data: Data, chunk: int = 0):
        if self.sharding is None:
            # Built only when the store lacks the program: building imports optimistix (0.17 s
            # of a new process's fit whose programs all come from the store).
            def fn(y, data):
                return _vmapped(name, self.problem, self.choice, chunk)(y, data)

            return programs.call(f"batch-{name}", (self.problem, self.choice, chunk), fn, y, data)
        return _vmapped(name, self.problem, self.choice, chunk)(*jax.device_put((y, data), self.sharding))


def fit_batch(vertices, samples, params, *, weights=None, options: FitOptions | None = None, devices=None,
              width: int | None = None) -> BatchFitResult:
    """Fit ``B`` same-shaped problems with known parameters, as :func:`fit_shape` would one by one.

    Args:
        vertices: ``(B, n, d)``.
        samples: ``(B, N, d)``.
        params: ``(B, N)`` in ``[0, n - 3]`` (closed: ``[0, n]``).
        weights: ``(B, N)`` or ``None``.
        options: :class:`FitOptions` (``fit_vertices`` is supported; ``t`` must be given).
        devices: devices to shard the slots over (default ``jax.devices()``).
        width: problems solved side by side (default :data:`WIDTH`, at most ``B``), rounded
            up to a multiple of the device count.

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
    if width is not None and (isinstance(width, bool) or not isinstance(width, (int, np.integer)) or width < 1):
        raise FitError(f"width must be an integer >= 1; got {width!r}")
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
    slots = -(-min(width or WIDTH, b) // k) * k
    joints = problem.joints if opts.mode != "uniform" else 1
    rho = opts.vertex_anchor * w.sum(axis=1) / n if opts.fit_vertices else np.zeros(b)
    data = Data(v, p, np.stack(segments), np.stack(us), np.sqrt(w), np.full(b, np.sqrt(opts.smooth)),
                np.ones(t.shape), np.zeros((b, 0)), np.zeros((b, joints)), np.sqrt(rho),
                np.zeros(b))  # no end rows: t is known
    extent = np.linalg.norm(p.max(axis=1) - p.min(axis=1), axis=1)
    z2_index = problem.tension_index()
    steps_cap = int(opts.max_steps)

    with jax.enable_x64(True):
        call = _Programs(problem, (opts.solver, float(opts.rtol), float(opts.atol), float(opts.ftol)), devices)
        y = np.stack([_start(problem, opts, v[i]) for i in range(b)])
        remaining = np.full(b, steps_cap)
        change = np.full(b, np.inf)
        rounds_left = np.full(b, BOUND_ROUNDS)
        released = np.zeros((b, joints), dtype=int)
        iterations = np.zeros(b, dtype=np.int64)
        testing = np.zeros(b, dtype=bool)  # the solve has ended: the bound test is next
        settled = np.ones(b, dtype=bool)
        termination = ["solver-tolerance"] * b
        # Each problem's last solve's cost, and its best solve (fit_shape's keep-best rule).
        value = np.full(b, np.inf)
        best_value, best_y, best_at_bound = np.full(b, np.inf), y.copy(), data.at_bound.copy()
        best_termination = list(termination)
        slot = np.full(slots, -1)
        tested: dict[int, tuple] = {}  # problem -> (a2, newton, step) of its last chunk's bound test
        waiting = iter(range(b))

        def on_slots(index):
            """The slots' rows of ``y`` and of the data (idle slots: problem 0's)."""
            rows = np.where(index >= 0, index, 0)
            return y[rows], Data(*(np.asarray(x)[rows] for x in data))

        while True:
            for s in np.flatnonzero(slot < 0):
                slot[s] = next(waiting, -1)
            if not (slot >= 0).any():
                break
            solving = [i for i in slot if i >= 0 and not testing[i]]
            early = np.zeros(b, dtype=bool)  # the chunk did not end the solve: the early capture is next
            for chunk in sorted({min(CHUNK_STEPS, int(remaining[i])) for i in solving}):
                mine = np.array([i if i >= 0 and not testing[i] and min(CHUNK_STEPS, remaining[i]) == chunk else -1
                                 for i in slot])
                out = call("solve", *on_slots(mine), chunk=chunk)
                ys, codes, steps, accepted, before, now, gradient, rms, a2s, newtons, bound_steps = (np.asarray(x) for x in out)
                for s, i in enumerate(mine):
                    if i < 0:
                        continue
                    y[i] = ys[s]
                    tested[i] = a2s[s], newtons[s], bound_steps[s]
                    iterations[i] += int(steps[s])
                    remaining[i] -= chunk
                    change[i] = (before[s] - now[s]) / before[s] if before[s] > 0 else 0.0
                    ended = chunk_verdict(int(codes[s]), int(accepted[s]), float(rms[s]), float(gradient[s]), float(change[i]),
                                          float(extent[i]), opts)
                    if ended is None and remaining[i] <= 0:
                        ended = limit_verdict(float(change[i]), int(accepted[s]), steps_cap, opts)
                    if ended is not None:
                        termination[i] = ended[0]
                        testing[i] = True
                        value[i] = now[s]
                        if value[i] < best_value[i]:
                            best_value[i], best_y[i], best_at_bound[i] = value[i], y[i], data.at_bound[i]
                            best_termination[i] = termination[i]
                    else:
                        early[i] = remaining[i] > 0
            for s, i in enumerate(slot):
                if i < 0 or not (testing[i] or early[i]):
                    continue
                at_bound = data.at_bound[i]
                a2, newton, step = tested[i]  # the bound test at the end of this round's chunk
                if early[i]:
                    capture = early_captures(at_bound, released[i], a2, newton, step)
                    if capture.any():
                        y[i], data.at_bound[i] = apply_bound_changes(y[i], z2_index, at_bound, np.zeros_like(capture),
                                                                     capture, step)
                    continue
                free_up, capture = bound_changes(at_bound, released[i], a2, newton, step)
                if (free_up.any() or capture.any()) and rounds_left[i] > 0:
                    released[i] += free_up
                    y[i], data.at_bound[i] = apply_bound_changes(y[i], z2_index, at_bound, free_up, capture, step)
                    rounds_left[i] -= 1
                    remaining[i], change[i], testing[i] = steps_cap, np.inf, False
                    continue
                settled[i] = not (free_up.any() or capture.any())
                if best_value[i] < value[i] * (1.0 - opts.stall_tol):
                    y[i], data.at_bound[i], termination[i], settled[i] = (best_y[i], best_at_bound[i],
                                                                          best_termination[i], False)
                slot[s] = -1

        finished = [call("finish", *on_slots(np.arange(start, start + slots) % b)) for start in range(0, b, slots)]
        dist, cost, a1, a2 = (np.concatenate([np.asarray(f[j]) for f in finished])[:b] for j in range(4))

    if opts.mode == "uniform":
        a1, a2 = (np.repeat(np.reshape(a, (b, 1)), problem.joints, axis=1) for a in (a1, a2))
    termination = [term if settled[i] else "active-set" for i, term in enumerate(termination)]
    return BatchFitResult(
        alpha1=a1,
        alpha2=a2,
        rms=np.sqrt(np.mean(dist**2, axis=1)),
        max_residual=dist.max(axis=1),
        cost=cost,
        iterations=iterations,
        converged=np.array([TERMINATIONS[term][0] for term in termination]),
        termination=termination,
        at_bound=[[int(j) for j in np.flatnonzero(data.at_bound[i])] for i in range(b)],
        devices=k,
    )
