"""Fitting shape parameters (and optionally vertices) of a Beta-spline to samples: the solver loop.

Problem. Given control vertices ``V`` (``n x d``) (or only their number: the start is
then the least-squares cubic B-spline of :mod:`betaverify.fit.start`), samples ``P_k``
(``N x d``, ``d >= 1``) with parameters ``t_k``, weights ``w_k > 0`` and a smoothness
weight ``lambda >= 0``, find the joint values minimising

    sum_k w_k |Q(t_k) - P_k|^2 + lambda sum_j [(a1_{j+1} - a1_j)^2 + (a2_{j+1} - a2_j)^2]
                               (+ rho sum_j |V_j - V_j^0|^2 when the vertices are fitted)

over ``a1_j > 0``, ``a2_j >= 0`` (BB83 §5.2 warns that large jumps between
neighbouring alphas make kinks; the penalty discourages them). Modes:

* ``"continuous"``: per-joint ``a1_j, a2_j`` (BB83 E26 interpolation);
* ``"uniform"``: one ``beta1, beta2`` for the whole curve (BB83 E17);
* ``"beta2"``: ``beta1 = 1`` fixed, per-joint ``a2_j`` (the Beta2-spline).

Open curves have ``t_k`` in ``[0, n - 3]``; closed curves (``FitOptions.closed``, BB83
§5.5) have ``n`` cyclic vertices, ``n`` joints and ``t_k`` in ``[0, n)``. The unknowns,
their banded layout and the residuals are :mod:`betaverify.fit.problem`; standard errors
:mod:`betaverify.fit.uncertainty`; the active set of tensions at their bound
:mod:`betaverify.fit.bounds`.

Linear algebra. A sample on segment ``s`` depends on stations ``s .. s + 3`` only, so
``J^T J`` is banded with a half-bandwidth independent of the problem size. Each damped
Gauss-Newton step is solved by :class:`~betaverify.fit.banded.BandedCholesky` inside
``lineax.Normal``, in time linear in samples and joints. Uniform mode couples every
residual to the two global betas, so it is not banded; it uses dense QR
(``lineax.QR``) up to ``DENSE_LIMIT`` unknowns and matrix-free ``lineax.NormalCG`` beyond.

Unknown parameters: *alternation, then one joint solve*. ``t`` starts from chord
length. ``FitOptions.max_rounds`` rounds alternate a shape solve at fixed ``t`` with foot
points (Newton steps on ``|Q(t) - P_k|^2`` per sample). Alternation is cheap and robust
from a poor start, but near the solution it converges only linearly, so it is followed
by one joint Levenberg-Marquardt solve over shape parameters and all ``t_k``, which
converges quadratically; its ``t_k`` block of ``J^T J`` is diagonal and is eliminated by
the Schur complement, which keeps the band. In the joint solve an open curve's ``t_k``
slightly outside ``[0, n - 3]`` evaluates the end segment's polynomial beyond its
interval instead of being clipped (clipping zeroes ``dQ/dt`` there and freezes the
sample at the end), and rows ``c sqrt(w_k) (t_k - clip(t_k))`` (:meth:`Problem.residuals`)
hold them near the domain; a closed curve reads ``t`` modulo ``n``. The curve returned
stops at its ends, so samples still left on an extension get foot points on the curve
itself and the shape is solved once more with ``t`` held (stage "ends"): the reported
residuals are those of the returned curve and the ``t_k`` lie in the domain.

Vertices. When they are fitted, a vertex that the samples barely determine (an end
vertex whose basis weight a small bias can shrink towards 0, which then trades off
against its position) can run away along a flat valley of the cost (a circle fitted
as an open curve: an end vertex at 2.6 times the radius and still moving at the step
limit). The objective therefore has the Tikhonov rows ``sqrt(rho) (V_j - V_j^0)``
towards the starting polygon, ``rho = vertex_anchor sum(w) / n``: a vertex the data do
hold moves as if they were alone (its data curvature is ``~ sum(w) / n`` times the
square of a basis weight, ``>> rho`` at the default ``vertex_anchor = 1e-6``), one they
do not hold stays near its start. The pull biases the fit by about ``rho`` over that
curvature (``~1e-5`` relative); ``vertex_anchor = 0`` removes it.

Convergence. Every solve runs in chunks of ``CHUNK_STEPS`` optimistix steps (one
compiled program for all of them; a chunk stops early at a step that changes the cost by
at most ``ftol``, :class:`~betaverify.fit.kernels.StepCostTest`), and after each chunk the
tests of :data:`~betaverify.fit.options.TERMINATIONS` are applied in this order: that stop
or optimistix's own Cauchy test (step and residual change below ``rtol``, ``atol``), believed only where the
residual is at its rounding floor or the scaled gradient below is at most ``sqrt(gtol)``
(the test also passes when the trust region has collapsed at a point that is not
stationary, seen with a scaled gradient of 0.09; the next chunk starts a fresh trust
region); the residual at the
rounding floor (``rms <= NOISE_FLOOR * diameter of the samples``); the scaled gradient
``max_j |J_j . r| / (|J_j| |r|) <= gtol`` (MINPACK's cosine test: 0 at any stationary
point, noise or not, and invariant to the scale of each unknown); the relative cost
decrease over the chunk ``<= ftol``, if the chunk kept a step (when it kept none, the
trust region was still shrinking). At the step limit a fit whose cost fell by less
than ``stall_tol`` over its last chunk is converged with a remark ("stalled"); one whose
cost was still falling, or whose last chunk kept no step, is not converged ("step-limit":
raise ``max_steps``). Between
chunks of a solve with ``t`` given, tensions heading for their bound ``a2 = 0`` are fixed
there (the early capture of :mod:`betaverify.fit.bounds`); after every solve, the
active-set loop settles them. When a later active set ends with a cost more than
``stall_tol`` (relative) above an earlier one's, the fit returned is the best solve's, and
not converged ("active-set": its set had not settled).

Compilation: every jitted function takes the data as arguments and the problem's static
choices as static fields, so one compile serves all solves of the same shape; with a
program store (:mod:`betaverify.fit.programs`, enabled by ``betaverify fit``) each is also
traced once per machine rather than once per process. The samples are padded to a size
bucket (:func:`sample_bucket`) so that fits of nearby sizes share their programs: padding
rows repeat the first sample with weight 0 (their residual rows and Jacobian rows are
exactly 0, so the cost, its gradient and every normal-equation product are unchanged up
to the order of summation), and an unknown ``t_k`` of the padding is pinned at its start
(``free_k = 0``), so the normal matrix stays nonsingular without damping. Distances, rms
and parameters are reported for the real samples only.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import numpy as np

from ..numeric._util import check_integer
from . import programs
from .bounds import BOUND_ROUNDS, apply_bound_changes, bound_changes, bound_test, early_captures
from .options import (SOLVER_RESULTS, SOLVERS, TERMINATIONS, FitError, FitOptions, FitResult, as_fit_error,
                      finite_array)
from .problem import Data, Problem, softplus_inverse
from .start import chord_length_parameters, initial_polygon, min_vertices
from .uncertainty import COVARIANCE_LIMIT, standard_errors

__all__ = ["FitError", "FitOptions", "FitResult", "chord_length_parameters", "chunk_verdict", "fit_shape", "initial_polygon",
           "limit_verdict", "sample_bucket"]

#: optimistix steps per compiled call; the convergence tests run between chunks.
CHUNK_STEPS = 20
#: Solver steps per alternation round (the joint solve gets ``max_steps``).
ALTERNATION_STEPS = 40
#: Initial foot points are searched within this many segments of the chord-length guess.
NEAREST_WINDOW = 2.0
#: After a round, foot points are searched within this many segments of the previous t.
ROUND_WINDOW = 0.5
#: The residual is at the rounding floor when rms <= NOISE_FLOOR * the samples' diameter.
NOISE_FLOOR = 1e-12
#: The smallest size bucket of the samples.
MIN_BUCKET = 32


def sample_bucket(count: int) -> int:
    """The size bucket of ``count`` samples: the least ``2^k`` or ``3 * 2^(k-1)`` (at least
    :data:`MIN_BUCKET`) that holds them. Padding adds at most half as many rows again (just
    above a power of two), and one compiled program serves every count from about 2/3 (or
    3/4) of its bucket up to the bucket."""
    size = MIN_BUCKET
    while size < count:
        size = size * 3 // 2 if size & (size - 1) == 0 else size * 4 // 3
    return size


def _message(code: int) -> str:
    """optimistix's termination message for a result code of a chunk of solver steps."""
    return SOLVER_RESULTS[code].replace("_", " ") if code < len(SOLVER_RESULTS) else "solver did not report success"


def _kernels():
    """:mod:`betaverify.fit.kernels`, imported when a program is traced (it imports optimistix)."""
    from . import kernels

    return kernels


def _unknowns(opts: FitOptions, n: int, d: int) -> int:
    j = n if opts.closed else n - 2
    shape = {"continuous": 2 * j, "uniform": 2, "beta2": j}[opts.mode]
    return shape + (n * d if opts.fit_vertices else 0)


def _check_determined(opts: FitOptions, n: int, d: int, segments: np.ndarray, residuals: int, extra: int = 0) -> None:
    unknowns = _unknowns(opts, n, d) + extra
    if residuals < unknowns:
        raise FitError(
            f"underdetermined: {residuals} residuals (samples x dimension) for {unknowns} unknowns; "
            "give more samples, fewer unknowns (--uniform / --beta2-only) or --smooth"
        )
    num_segments = n if opts.closed else n - 3
    counts = np.bincount(segments, minlength=num_segments)

    def segments_of(first, last):
        if opts.closed:
            return sorted({s % n for s in range(first, last + 1)})
        return [s for s in range(first, last + 1) if 0 <= s < num_segments]

    if opts.mode in ("continuous", "beta2") and opts.smooth == 0:
        for joint in range(n if opts.closed else n - 2):
            touching = segments_of(joint - 1, joint)
            if not any(counts[s] for s in touching):
                raise FitError(
                    f"underdetermined: joint {joint} touches segments {touching}, which have no samples; "
                    "add samples there or use --smooth"
                )
    if opts.fit_vertices:
        for vertex in range(n):
            touching = segments_of(vertex - 3, vertex)
            if not any(counts[s] for s in touching):
                raise FitError(f"underdetermined: vertex {vertex} weights segments {touching}, which have no samples")


def _continuation(v: np.ndarray, w: np.ndarray, opts: FitOptions, stages: int) -> list[float]:
    """Smoothness weights for the alternation rounds (unknown ``t``): from strong to ``opts.smooth``.

    While the ``t_k`` are still wrong, an unpenalised shape solve bends the alphas
    to absorb the parameter error (alphas in the hundreds were seen) and lands the
    alternation in a poor basin. Starting with a penalty that keeps neighbouring
    alphas close (``lambda_0 = 0.1 sum(w) h^2 / joints``, ``h`` the mean control
    polygon edge, so the penalty is commensurate with the data term) and dividing
    it by 10 per round lets ``t`` settle first; the joint solve then uses
    ``opts.smooth`` itself.
    """
    if opts.mode == "uniform":
        return [opts.smooth] * stages
    h = float(np.mean(np.linalg.norm(np.diff(v, axis=0), axis=1)))
    joints = v.shape[0] if opts.closed else v.shape[0] - 2
    lam0 = 0.1 * float(np.sum(w)) * h * h / joints
    return [max(opts.smooth, lam0 * 10.0 ** (-r)) for r in range(stages)]


def _locate(t: np.ndarray, num_segments: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment and local parameter of ``t`` in ``[0, num_segments]`` on an open curve."""
    segment = np.clip(np.floor(t), 0, num_segments - 1).astype(np.int32)
    return segment, t - segment


def _validate_options(opts: FitOptions) -> None:
    if opts.mode not in ("continuous", "uniform", "beta2"):
        raise FitError(f"unknown mode {opts.mode!r}; choose continuous, uniform or beta2")
    if opts.solver not in SOLVERS:
        raise FitError(f"unknown solver {opts.solver!r}; choose one of {', '.join(SOLVERS)}")
    for name in ("smooth", "vertex_anchor", "ftol", "gtol", "stall_tol"):
        value = getattr(opts, name)
        if not (np.isfinite(value) and value >= 0):
            raise FitError(f"{name} must be finite and >= 0; got {value}")
    if not (opts.alpha1_init > 0 and opts.alpha2_init > 0 and np.isfinite(opts.alpha1_init) and np.isfinite(opts.alpha2_init)):
        raise FitError("alpha1_init and alpha2_init must be finite and > 0")
    for option in ("max_steps", "max_rounds"):
        with as_fit_error():
            check_integer(option, getattr(opts, option), 1)


def _validate(vertices, samples, params, weights, opts: FitOptions):
    """Checked NumPy inputs ``(v, p, t or None, w)``; raises :class:`FitError`.

    ``vertices`` may be a count: the start is then :func:`initial_polygon` of the samples.
    """
    _validate_options(opts)
    p = finite_array("samples", samples, "(N, d)", 2)
    least = min_vertices(opts.closed)
    if isinstance(vertices, (int, np.integer)) and not isinstance(vertices, bool):
        if vertices < least:
            raise FitError(f"vertices: a{' closed' if opts.closed else 'n open'} curve needs at least {least} "
                           f"control vertices; got {vertices}")
        v, _ = initial_polygon(p, int(vertices), closed=opts.closed)
    else:
        v = finite_array("vertices", vertices, "(n, d)", 2)
    n, d = v.shape
    if n < least:
        raise FitError(f"vertices: a curve needs at least {least} control vertices; got {n}")
    if d < 1:
        raise FitError(f"vertices must have dimension d >= 1; got d = {d}")
    if p.shape[1] != d:
        raise FitError(f"samples have dimension {p.shape[1]} but the vertices have dimension {d}")
    num_segments = n if opts.closed else n - 3
    t = None
    if params is not None:
        t = finite_array("params", params, "(N,)", 1)
        if t.shape[0] != p.shape[0]:
            raise FitError(f"params has {t.shape[0]} values for {p.shape[0]} samples")
        if t.min() < 0 or t.max() > num_segments:
            rule = f"n = {n} for a closed curve" if opts.closed else f"n - 3 for {n} vertices"
            raise FitError(f"params must lie in [0, {num_segments}] ({rule}); got {t.min()}..{t.max()}")
    w = np.ones(p.shape[0]) if weights is None else finite_array("weights", weights, "(N,)", 1)
    if w.shape[0] != p.shape[0]:
        raise FitError(f"weights has {w.shape[0]} values for {p.shape[0]} samples")
    if not (w > 0).all():
        raise FitError("weights must be > 0")
    return v, p, t, w


def _start(problem: Problem, opts: FitOptions, v: np.ndarray) -> np.ndarray:
    z1 = float(np.log(opts.alpha1_init))
    z2 = softplus_inverse(opts.alpha2_init)
    if problem.mode == "uniform":
        return problem.pack(z1, z2, v)
    j = problem.joints
    return problem.pack(np.full(j, z1), np.full(j, z2), v)


def chunk_verdict(code: int, accepted: int, rms: float, gradient: float, change: float, extent: float,
                  opts: FitOptions) -> tuple[str, str] | None:
    """``(termination, detail)`` when a test of the module docstring ("Convergence") ends a
    solve after a chunk of steps, in its order; ``None`` to go on.

    Args:
        code: the chunk's result code (an index of :data:`SOLVER_RESULTS`); ``accepted`` its
            accepted steps (none: the trust region was still shrinking, the cost unchanged
            says nothing about convergence).
        rms: the rms of the sample distances; ``extent`` the samples' diameter.
        gradient: the scaled gradient; ``change`` the relative cost decrease over the chunk.
    """
    if code == SOLVER_RESULTS.index("successful"):
        if rms <= NOISE_FLOOR * extent or gradient <= opts.gtol**0.5:
            return "solver-tolerance", ""
        return None
    if code != SOLVER_RESULTS.index("nonlinear_max_steps_reached"):
        return "diverged", _message(code)
    if rms <= NOISE_FLOOR * extent:
        return "noise-floor", f"rms {rms:.3g}"
    if gradient <= opts.gtol:
        return "gradient", f"scaled gradient {gradient:.3g} <= gtol {opts.gtol:g}"
    if accepted and abs(change) <= opts.ftol:  # a rise this small is rounding (Gauss-Newton may rise by more: not converged)
        return "cost-decrease", f"relative decrease {change:.3g} <= ftol {opts.ftol:g}"
    return None


def limit_verdict(change: float, accepted: int, steps_cap: int, opts: FitOptions) -> tuple[str, str]:
    """``(termination, detail)`` of a solve that spent its ``steps_cap`` steps: "stalled"
    (converged) when the last chunk accepted a step and the cost changed by at most
    ``stall_tol`` (relative) over it, else "step-limit"."""
    if not accepted:
        return "step-limit", (f"max steps reached ({steps_cap}) with the last steps all rejected (the trust region "
                              "still shrinking): raise --max-steps or try another start")
    if abs(change) <= opts.stall_tol:
        return "stalled", (f"max steps reached ({steps_cap}) with the cost stalled "
                           f"(relative decrease {change:.3g} over the last steps)")
    if change < 0:
        return "step-limit", (f"max steps reached ({steps_cap}) with the cost rising (relative decrease {change:.3g} "
                              "over the last steps): try --solver lm or another start")
    return "step-limit", (f"max steps reached ({steps_cap}) with the cost still decreasing "
                          f"(relative decrease {change:.3g} over the last steps): raise --max-steps or add --smooth")


class _Kept(NamedTuple):
    """A solve's end state (:meth:`_Solves.keep`)."""

    value: float
    y: np.ndarray
    at_bound: np.ndarray
    termination: str
    detail: str


class _Solves:
    """The chunked solve loop of one fit and its bookkeeping (module docstring, "Convergence")."""

    def __init__(self, problem: Problem, opts: FitOptions, extent: float, progress):
        self.problem, self.opts, self.extent, self.progress = problem, opts, extent, progress
        self.choice = (opts.solver, float(opts.rtol), float(opts.atol), float(opts.ftol))
        self.iterations = 0
        self.termination, self.detail = "solver-tolerance", ""

    def run(self, y, data: Data, steps_cap: int, stage: str, between=None):
        """Chunks of at most ``CHUNK_STEPS`` steps until a test of the module docstring ends
        the solve or ``steps_cap`` steps are spent; returns ``(y, cost)``.

        ``between(y, data) -> (y, data)``, when given, runs after every chunk that did not end
        the solve (the early capture of tensions at their bound, :mod:`.bounds`)."""
        remaining, change, now = int(steps_cap), np.inf, np.inf
        while remaining > 0:
            chunk = min(CHUNK_STEPS, remaining)
            problem, choice = self.problem, self.choice
            y, code, steps, accepted, before, now, gradient, rms = programs.call(
                "solve", (problem, choice, chunk), lambda y, data: _kernels().solve_chunk(problem, choice, y, data, chunk),
                y, data)
            self.iterations += int(steps)
            remaining -= chunk
            before, now = float(before), float(now)
            change = (before - now) / before if before > 0 else 0.0
            if self.progress:
                self.progress(stage, now)
            ended = chunk_verdict(int(code), int(accepted), float(rms), float(gradient), change, self.extent, self.opts)
            if ended:
                return self._end(y, now, *ended)
            if between is not None and remaining > 0:
                y, data = between(y, data)
        return self._end(y, now, *limit_verdict(change, int(accepted), steps_cap, self.opts))

    def keep(self, y, value, at_bound) -> _Kept:
        """The state after a solve, to return to if a later active set does worse."""
        return _Kept(float(value), np.array(y), np.array(at_bound), self.termination, self.detail)

    def restore(self, kept: _Kept):
        """``(y, value, at_bound)`` of a kept state, with its termination."""
        self.termination, self.detail = kept.termination, kept.detail
        return kept.y, kept.value, kept.at_bound

    def _end(self, y, value, termination, detail):
        self.termination, self.detail = termination, detail
        return y, value

    @property
    def converged(self) -> bool:
        return TERMINATIONS[self.termination][0]


def fit_shape(
    vertices,
    samples,
    params=None,
    *,
    weights=None,
    options: FitOptions | None = None,
    progress=None,
) -> FitResult:
    """Fit the shape parameters (and optionally the vertices) to ``samples``.

    Args:
        vertices: ``(n, d)`` control vertices (``n >= 4`` open, ``>= 3`` closed), or their
            number ``n``: the start is then the least-squares cubic B-spline of the samples
            at chord-length parameters (:func:`betaverify.fit.start.initial_polygon`).
        samples: ``(N, d)`` sample points, ``d >= 1``, in curve order.
        params: ``(N,)`` parameters ``t_k`` in ``[0, n - 3]`` (closed: ``[0, n]``), or
            ``None`` to estimate them (chord length, alternation, then a joint solve).
        weights: ``(N,)`` positive weights, default all 1.
        options: :class:`FitOptions`.
        progress: called as ``progress(stage, cost)`` after each chunk of solver steps.

    Returns:
        The :class:`FitResult`.

    Raises:
        FitError: malformed input or an underdetermined problem (before solving), or a
            result that is not finite (nothing to report or write).
    """
    opts = options or FitOptions()
    v, p, t, w = _validate(vertices, samples, params, weights, opts)
    n, d = v.shape
    given_params = t is not None
    count = p.shape[0]
    size = sample_bucket(count) if opts.bucket else count
    problem = Problem(opts.mode, opts.fit_vertices, n, d, num_t=0 if given_params else size, closed=opts.closed)
    num_segments = problem.num_segments
    if not given_params:
        t = chord_length_parameters(p, num_segments, closed=opts.closed)
    _check_determined(opts, n, d, problem.locate(t)[0], p.size, 0 if given_params else count)
    # The size bucket's padding (module docstring, "Compilation"): the first sample again,
    # weight 0, t = 0 and pinned there; ``real`` marks the samples that are not padding.
    real = np.arange(size) < count
    p_all = np.concatenate([p, np.repeat(p[:1], size - count, axis=0)])
    t = np.concatenate([t, np.zeros(size - count)])
    extent = float(np.linalg.norm(p.max(axis=0) - p.min(axis=0)))
    rho = opts.vertex_anchor * float(np.sum(w)) / n if opts.fit_vertices else 0.0

    # The end rows' weight: ten times the polygon's mean edge, the scale of |dQ/dt|, so an end
    # sample's step off the curve costs a hundred times more than its distance to it.
    edge = float(np.mean(np.linalg.norm(np.diff(v, axis=0), axis=1))) if n > 1 else 1.0
    end_weight = np.float64(10.0 * edge)
    rounds, settled = 0, True
    with jax.enable_x64(True):
        y = _start(problem, opts, v)
        solves = _Solves(problem, opts, extent, progress)
        z2_index = problem.tension_index()
        at_bound = np.zeros(z2_index.size)
        # Host data stays NumPy between the programs: each jnp.asarray or .at[].set here would be
        # a small program of its own, compiled (or read from the cache) once per shape and process.
        fixed = (np.asarray(v, dtype=np.float64), p_all)
        sqrt_w, sqrt_anchor = np.sqrt(np.where(real, np.concatenate([w, np.zeros(size - count)]), 0.0)), np.float64(np.sqrt(rho))

        def data(t, smooth=opts.smooth, free=1.0):
            segment, u = problem.locate(np.clip(t, 0.0, num_segments))
            return Data(*fixed, np.asarray(segment), np.asarray(u, dtype=np.float64), sqrt_w, np.float64(np.sqrt(smooth)),
                        np.where(real, np.float64(free), 0.0), np.asarray(t if not given_params else np.zeros(0), dtype=np.float64),
                        np.asarray(at_bound, dtype=np.float64), sqrt_anchor, end_weight)

        def solve_with_bounds(y, t, steps_cap, stage, free=1.0, early=True):
            """``solves.run`` (with the early capture when ``early``), then the active-set loop
            for tensions at ``a2 = 0`` (:mod:`.bounds`)."""
            nonlocal at_bound, settled

            def test_bounds(y):
                """``(a2, newton, step)`` of :func:`bound_test` at ``y``."""
                tested = programs.call("bound_test", problem, lambda y, data: bound_test(problem, y, data), y, data(t, free=free))
                return tuple(np.asarray(x) for x in tested)

            def capture_early(y, _):
                nonlocal at_bound
                a2, newton, step = test_bounds(y)
                capture = early_captures(at_bound, released, a2, newton, step)
                if capture.any():
                    y, at_bound = apply_bound_changes(y, z2_index, at_bound, np.zeros_like(capture), capture, step)
                return y, data(t, free=free)

            released = np.zeros(z2_index.size, dtype=int)
            between = capture_early if early else None
            y, value = solves.run(y, data(t, free=free), steps_cap, stage, between)
            best = solves.keep(y, value, at_bound)
            for rounds_left in range(BOUND_ROUNDS, -1, -1):
                a2, newton, step = test_bounds(y)
                free_up, capture = bound_changes(at_bound, released, a2, newton, step)
                if not (free_up.any() or capture.any()):
                    break
                if rounds_left == 0:
                    settled = False
                    break
                released += free_up
                y, at_bound = apply_bound_changes(y, z2_index, at_bound, free_up, capture, step)
                y, value = solves.run(y, data(t, free=free), steps_cap, stage, between)
                if value < best.value:
                    best = solves.keep(y, value, at_bound)
            if best.value < value * (1.0 - opts.stall_tol):
                # A capture that the re-solves did not recover from (a tension fixed at 0 by a
                # Gauss-Newton step of a joint solve still far from its minimum): the fit
                # returned is the best solve, whose active set had not settled.
                y, value, at_bound = solves.restore(best)
                settled = False
            return y, value

        def foot_points(*args):
            return programs.call("foot_points", problem, lambda *a: _kernels().foot_points(problem, *a), *args)

        if given_params:
            rounds = 1
            y, value = solve_with_bounds(np.asarray(y, dtype=np.float64), t, int(opts.max_steps), "solve")
        else:
            # Alternation with t frozen (free = 0) and a decreasing smoothness weight,
            # then the joint solve (free = 1): one compiled solver for all of it.
            y = np.concatenate([y, t])
            t = np.asarray(foot_points(y, data(t), t, np.float64(NEAREST_WINDOW)))
            stages = int(opts.max_rounds)
            schedule = _continuation(v, w, opts, stages)
            for rounds in range(1, stages + 1):
                y = np.concatenate([np.asarray(y)[: problem.num_shape], t])
                y, value = solves.run(y, data(t, schedule[rounds - 1], 0.0), min(int(opts.max_steps), ALTERNATION_STEPS),
                                      f"round {rounds}")
                previous = t
                t = np.asarray(foot_points(y, data(t), t, np.float64(ROUND_WINDOW)))
                if np.max(np.abs(t - previous)) < 1e-12:
                    break
            y = np.concatenate([np.asarray(y)[: problem.num_shape], t])
            # No early capture in the joint solve: on a closed circle from samples alone it left
            # the solve at its step limit, where the re-solves of the end-only capture had given
            # a slow valley (a free tension near 0) the steps to stall (tests/test_fit_distributed.py).
            y, value = solve_with_bounds(y, t, int(opts.max_steps), "joint", early=False)
            t = np.asarray(y)[problem.num_shape :]
            if opts.closed:
                t = np.mod(t, num_segments)
            else:
                # The end rows keep t near the domain; the curve returned stops at its ends, so
                # the reported residuals are taken at t clipped to it.
                t = np.clip(t, 0.0, num_segments)
        y = np.asarray(y) if given_params else np.concatenate([np.asarray(y)[: problem.num_shape], t])
        final = data(t)
        want_normal = p.size > problem.num_shape + problem.num_t and problem.num_shape <= COVARIANCE_LIMIT
        if want_normal and not problem.banded and p.size * (problem.num_shape + problem.num_t) > 5e7:
            want_normal = False
        finished = programs.call("finish", (problem, want_normal), lambda y, data: _kernels().finish(problem, y, data, want_normal),
                                 y, final)
        distances, value, a1, a2 = (np.asarray(x) for x in finished[:4])
        distances, t = distances[:count], t[:count]
        value = float(value)
        errors, note = standard_errors(problem, finished, w, opts, want_normal, z2_index[at_bound > 0])
        y_np = np.asarray(y)
        fitted_vertices = y_np[problem.layout()["v"]] if opts.fit_vertices else v

    joints = problem.joints
    if opts.mode == "uniform":
        a1, a2 = np.full(joints, float(a1)), np.full(joints, float(a2))
    outputs = {"cost": np.asarray(value), "alpha1": a1, "alpha2": a2, "vertices": fitted_vertices,
               "distances": distances, "params": t}
    bad = [name for name, x in outputs.items() if not np.all(np.isfinite(x))]
    if bad:
        raise FitError(f"the fit produced non-finite {', '.join(bad)} (overflow or a diverging start); "
                       "rescale the data, start from other vertices or use --smooth")
    termination, detail = solves.termination, solves.detail
    if not settled:
        termination, detail = "active-set", ""
    converged = TERMINATIONS[termination][0]
    status = "successful" if termination == "solver-tolerance" else detail or TERMINATIONS[termination][1]
    remark = detail if termination == "stalled" else ""
    return FitResult(
        alpha1=a1,
        alpha2=a2,
        vertices=fitted_vertices,
        params=np.asarray(t, dtype=np.float64),
        rms=float(np.sqrt(np.mean(distances**2))),
        max_residual=float(distances.max()),
        cost=value,
        iterations=solves.iterations,
        rounds=rounds,
        converged=bool(converged),
        termination=termination,
        status=status,
        remark=remark,
        standard_errors=errors,
        standard_error_note=note,
        options=opts,
        at_bound=[int(j) for j in np.flatnonzero(at_bound)],
    )
