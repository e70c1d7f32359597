"""Fitting shape parameters (and optionally vertices) of a Beta-spline to samples.

Problem. Given control vertices ``V`` (``n x d``), samples ``P_k`` (``N x d``)
with parameters ``t_k`` in ``[0, n - 3]``, weights ``w_k > 0`` and a
smoothness weight ``lambda >= 0``, find the joint values minimising

    sum_k w_k |Q(t_k) - P_k|^2 + lambda sum_j [(a1_{j+1} - a1_j)^2 + (a2_{j+1} - a2_j)^2]

over ``a1_j > 0``, ``a2_j >= 0`` (BB83 §5.2 warns that large jumps between
neighbouring alphas make kinks; the penalty discourages them). Modes:

* ``"continuous"``: per-joint ``a1_j, a2_j`` (BB83 E26 interpolation);
* ``"uniform"``: one ``beta1, beta2`` for the whole curve (BB83 E17);
* ``"beta2"``: ``beta1 = 1`` fixed, per-joint ``a2_j`` (the Beta2-spline).

Positivity is a reparametrisation, not a bound: ``a1 = exp(z1)`` and
``a2 = softplus(z2) = log(1 + exp(z2))``, so every iterate is feasible, the
problem stays unconstrained for optimistix, and ``a2`` can approach 0.

Unknowns are one flat float64 vector in *station order*: station ``j`` holds
joint ``j``'s ``z`` values followed by vertex ``V_j`` (when fitted), then the
``t_k`` (when they are unknown). A sample on segment ``s`` depends on stations
``s .. s + 3`` only, so ``J^T J`` is banded with a half-bandwidth independent
of the problem size (3 for continuous alphas, 1 for Beta2, 15 with planar
vertices). Each damped Gauss-Newton step is solved by
:class:`~betaverify.fit.banded.BandedCholesky` inside ``lineax.Normal``: the
band is read off ``2b + 1`` colour products ``(J^T J + lambda I) E_c`` (one
``jvp`` and one ``vjp`` each) and factorised by a block-tridiagonal Cholesky in
``lax.scan``, so an iteration costs time linear in samples and joints. Uniform
mode couples every residual to the two global betas, so it is not banded; it
uses dense QR (``lineax.QR``) up to ``DENSE_LIMIT`` unknowns and matrix-free
``lineax.NormalCG`` beyond.

Unknown parameters: *alternation, then one joint solve*. ``t`` starts from
chord length (cumulative distance between samples, scaled to ``[0, n - 3]``).
``FitOptions.max_rounds`` (default 6) rounds alternate a shape solve at fixed ``t`` with foot
points (Newton steps on ``|Q(t) - P_k|^2`` per sample). Alternation is cheap
and robust from a poor start (it never lets ``t_k`` trade places), but near the
solution it converges only linearly, because shape and parameters are coupled
(each half-step undoes part of the other). So it is followed by one joint
Levenberg-Marquardt solve over shape parameters and all ``t_k``, which
converges quadratically; its ``t_k`` block of ``J^T J`` is diagonal and is
eliminated by the Schur complement, which keeps the band. In the joint solve a
``t_k`` slightly outside ``[0, n - 3]`` evaluates the end segment's polynomial
beyond its interval instead of being clipped: clipping zeroes ``dQ/dt`` there,
so a sample whose true parameter is near an end would freeze at the end and
leave a residual (this, together with stopping alternation after a few rounds
without a final quadratic phase, is what left noise-free fits at RMS ~ 5e-4).
Samples are reported with ``t`` clipped to the domain only after the solve.

Tension at its bound: *active set*. When the best tension of a joint is
``a2 = 0`` (on the boundary), ``z2`` drifts to ``-inf`` with steps that do not
shrink in ``z``, so optimistix's Cauchy test on ``y`` cannot pass (seen on real
outlines). After a solve, the Gauss-Newton step ``Delta a2`` of the free
unknowns is computed. A free joint whose step would cross zero or land within
``BOUND_CAPTURE a2_j`` of it (``a2_j + Delta a2_j <= BOUND_CAPTURE a2_j``) is
fixed at ``a2_j = 0`` exactly (its ``z2`` is replaced
by ``-inf`` inside the residuals, so ``softplus`` gives 0 and no gradient, and a
pin row holds the unused ``z2``); a fixed joint is freed again when its
one-coordinate Newton step ``s_j = -g_j / h_j`` (natural gradient ``g_j =
dC/da2_j``, curvature ``h_j = (J_a^T J_a)_jj``) points into the domain
(``s_j > BOUND_TOL``). The solve is repeated until the
set is stable; the fit has converged when the last solve did and every fixed
joint satisfies the KKT condition ``g_j >= 0`` (to ``BOUND_TOL`` in the step).
The fixed joints are reported (``FitResult.at_bound``) and get no standard
error (a parameter on its bound is not a free estimate). Fitting vertices together with unknown ``t``
on real data is ill-conditioned (a vertex sliding along the curve trades off
against the ``t_k``) and converges slowly; prefer known or chord-length ``t``
there, or a smoothness weight.

Compilation: every jitted function takes the data as arguments and the
problem's static choices as static fields, so one compile serves all solves of
the same shape (all alternation rounds, repeated fits, the benchmark's repeats).
"""

from __future__ import annotations

import contextlib
import functools
from dataclasses import dataclass, field
from typing import Any, Literal

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optimistix as optx

from ..numeric import basis as _basis
from ..numeric._util import check_finite, check_integer, check_real_dtype
from ..numeric.curves import ContinuousBetaSpline, UniformBetaSpline
from .banded import BandedCholesky, recover_band

__all__ = ["FitError", "FitOptions", "FitResult", "chord_length_parameters", "fit_shape"]

Mode = Literal["continuous", "uniform", "beta2"]
SOLVERS = ("levenberg-marquardt", "gauss-newton", "dogleg")
#: Uniform mode (not banded): above this many unknowns the normal equations are solved matrix-free.
DENSE_LIMIT = 400
#: Solver steps per alternation round (the joint solve gets ``max_steps``).
ALTERNATION_STEPS = 50
#: Initial foot points are searched within this many segments of the chord-length guess.
NEAREST_WINDOW = 2.0
#: After a round, foot points are searched within this many segments of the previous t.
ROUND_WINDOW = 0.5
#: Standard errors are formed (dense covariance) up to this many unknowns.
COVARIANCE_LIMIT = 4000
#: A tension fixed at a2 = 0 is freed when its Newton step into the domain exceeds this.
BOUND_TOL = 1e-9
#: Re-solves of the active-set loop for tensions at their bound.
BOUND_ROUNDS = 8
#: A free tension is fixed at 0 when its Newton step would leave less than this fraction of it
#: (at a degenerate minimum on the bound, g -> 0 too and the step lands just above 0).
BOUND_CAPTURE = 1e-3


def _message(result) -> str:
    """optimistix's termination message for a non-successful result."""
    for name in ("nonlinear_max_steps_reached", "nonlinear_divergence", "singular"):
        if hasattr(optx.RESULTS, name) and bool(result == getattr(optx.RESULTS, name)):
            return name.replace("_", " ")
    return "solver did not report success"


class FitError(ValueError):
    """The fitting problem is malformed or underdetermined (said before solving)."""


@dataclass(frozen=True)
class FitOptions:
    """How to fit.

    Attributes:
        mode: ``"continuous"``, ``"uniform"`` or ``"beta2"``.
        fit_vertices: also fit the control vertices.
        smooth: the weight ``lambda`` of the penalty on neighbouring alpha differences.
        solver: ``"levenberg-marquardt"``, ``"gauss-newton"`` or ``"dogleg"``.
        rtol, atol: optimistix convergence tolerances.
        max_steps: solver steps per shape solve.
        max_rounds: alternation rounds before the joint solve when ``t`` is unknown
            (each capped at ``ALTERNATION_STEPS`` solver steps).
        alpha1_init, alpha2_init: the starting joint values.
    """

    mode: Mode = "continuous"
    fit_vertices: bool = False
    smooth: float = 0.0
    solver: str = "levenberg-marquardt"
    rtol: float = 1e-12
    atol: float = 1e-12
    max_steps: int = 200
    max_rounds: int = 6
    alpha1_init: float = 1.0
    alpha2_init: float = 1.0


@dataclass
class FitResult:
    """What the fit found (all arrays are NumPy float64).

    Attributes:
        alpha1, alpha2: per-joint values (constant arrays in ``uniform`` mode).
        vertices: the control vertices (fitted or as given).
        params: the sample parameters ``t_k`` (given or refined).
        rms, max_residual: of the distances ``|Q(t_k) - P_k|``.
        cost: the minimised objective.
        iterations: solver steps, summed over alternation rounds.
        rounds: alternation rounds (1 when ``t`` was given).
        converged: the solver reported success (and ``t`` settled).
        status: optimistix's termination message.
        standard_errors: of the fitted alphas, from ``s^2 (J^T J)^{-1}`` at the
            solution, when the problem is well-determined; else ``None``.
        standard_error_note: why they are missing, if they are.
        at_bound: joints whose tension is fixed at its bound ``alpha2 = 0``
            (KKT-checked, see the module docstring); one entry ``0`` in
            ``uniform`` mode when the single ``beta2`` is 0.
    """

    alpha1: np.ndarray
    alpha2: np.ndarray
    vertices: np.ndarray
    params: np.ndarray
    rms: float
    max_residual: float
    cost: float
    iterations: int
    rounds: int
    converged: bool
    status: str
    standard_errors: dict[str, np.ndarray] | None = None
    standard_error_note: str = ""
    options: FitOptions = field(default_factory=FitOptions)
    at_bound: list[int] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "mode": self.options.mode,
            "solver": self.options.solver,
            "alpha1": self.alpha1.tolist(),
            "alpha2": self.alpha2.tolist(),
            "vertices": self.vertices.tolist(),
            "params": self.params.tolist(),
            "rms": self.rms,
            "max_residual": self.max_residual,
            "cost": self.cost,
            "iterations": self.iterations,
            "rounds": self.rounds,
            "converged": self.converged,
            "status": self.status,
            "smooth": self.options.smooth,
            "fit_vertices": self.options.fit_vertices,
            "alpha2_at_bound": list(self.at_bound),
        }
        # A tension on its bound has no standard error: NaN here, null in JSON.
        out["standard_errors"] = (
            {k: np.where(np.isnan(v), None, v).tolist() for k, v in self.standard_errors.items()}
            if self.standard_errors is not None else None
        )
        if self.standard_error_note:
            out["standard_error_note"] = self.standard_error_note
        return out


@contextlib.contextmanager
def _as_fit_error():
    """The numeric package's input rules, raising :class:`FitError` (a ``ValueError``)."""
    try:
        yield
    except FitError:
        raise
    except ValueError as err:
        raise FitError(str(err)) from None


def _finite(name: str, value, shape_rule: str, ndim: int) -> np.ndarray:
    try:
        raw = np.asarray(value)
    except ValueError:  # a ragged nested list
        raise FitError(f"{name} must be numeric (a rectangular array)") from None
    with _as_fit_error():
        check_real_dtype(name, raw.dtype)
    arr = raw.astype(np.float64)
    if arr.ndim != ndim:
        raise FitError(f"{name} must have shape {shape_rule}; got shape {arr.shape}")
    if arr.size == 0:
        raise FitError(f"{name} is empty")
    with _as_fit_error():
        check_finite(name, arr)
    return arr


def chord_length_parameters(samples: np.ndarray, num_segments: int) -> np.ndarray:
    """Cumulative chord length of the samples, scaled to ``[0, num_segments]``.

    Raises:
        FitError: samples not a finite ``(N, d)`` array of numbers, ``num_segments`` not an
            integer >= 1, or all samples at one point.
    """
    samples = _finite("samples", samples, "(N, d)", 2)
    with _as_fit_error():
        check_integer("num_segments", num_segments, 1)
    steps = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    total = steps.sum()
    if total == 0:
        raise FitError("all samples coincide: chord-length parameters are undefined; give --params")
    return np.concatenate([[0.0], np.cumsum(steps)]) / total * num_segments


def _softplus_inverse(a: float) -> float:
    return float(np.log(np.expm1(a))) if a < 30 else float(a)


def _unknowns(opts: FitOptions, n: int, d: int) -> int:
    j = n - 2
    shape = {"continuous": 2 * j, "uniform": 2, "beta2": j}[opts.mode]
    return shape + (n * d if opts.fit_vertices else 0)


def _check_determined(opts: FitOptions, n: int, d: int, segments: np.ndarray, residuals: int, extra: int = 0) -> None:
    unknowns = _unknowns(opts, n, d) + extra
    if residuals < unknowns:
        raise FitError(
            f"underdetermined: {residuals} residuals (samples x dimension) for {unknowns} unknowns; "
            "give more samples, fewer unknowns (--uniform / --beta2-only) or --smooth"
        )
    counts = np.bincount(segments, minlength=n - 3)
    if opts.mode in ("continuous", "beta2") and opts.smooth == 0:
        for joint in range(n - 2):
            touching = [s for s in (joint - 1, joint) if 0 <= s < n - 3]
            if not any(counts[s] for s in touching):
                raise FitError(
                    f"underdetermined: joint {joint} touches segments {touching}, which have no samples; "
                    "add samples there or use --smooth"
                )
    if opts.fit_vertices:
        for vertex in range(n):
            touching = [s for s in range(vertex - 3, vertex + 1) if 0 <= s < n - 3]
            if not any(counts[s] for s in touching):
                raise FitError(f"underdetermined: vertex {vertex} weights segments {touching}, which have no samples")


class _Problem(eqx.Module):
    """The residual function of one fit, closed over its static choices (see the module docstring)."""

    mode: str = eqx.field(static=True)
    fit_vertices: bool = eqx.field(static=True)
    n: int = eqx.field(static=True)
    d: int = eqx.field(static=True)
    num_t: int = eqx.field(static=True, default=0)

    @property
    def joints(self) -> int:
        return self.n - 2

    @property
    def per_joint(self) -> int:
        return {"continuous": 2, "beta2": 1, "uniform": 0}[self.mode]

    @property
    def num_shape(self) -> int:
        if self.mode == "uniform":
            return 2 + (self.n * self.d if self.fit_vertices else 0)
        return self.joints * self.per_joint + (self.n * self.d if self.fit_vertices else 0)

    @property
    def banded(self) -> bool:
        return self.mode != "uniform"

    def layout(self) -> dict[str, np.ndarray]:
        """Indices of ``z1`` (joints), ``z2`` (joints) and ``V`` (``n x d``) in the flat vector."""
        n, d, j = self.n, self.d, self.joints
        vd = d if self.fit_vertices else 0
        if self.mode == "uniform":
            return {"z1": np.array(0), "z2": np.array(1), "v": 2 + np.arange(n * vd).reshape(n, vd)}
        p = self.per_joint
        stride = p + vd
        start = np.concatenate([np.arange(j) * stride, j * stride + np.arange(2) * vd])
        out = {"z2": np.arange(j) * stride + (p - 1), "v": start[:, None] + np.where(np.arange(n) < j, p, 0)[:, None] + np.arange(vd)}
        if self.mode == "continuous":
            out["z1"] = np.arange(j) * stride
        return out

    def tension_index(self) -> np.ndarray:
        """Indices of the tensions' ``z2`` in the flat vector, one per joint (one in ``uniform`` mode)."""
        return np.atleast_1d(self.layout()["z2"])

    def bandwidth(self) -> int:
        """Widest column window of a segment's residuals (and of the smoothness rows), minus one."""
        lay = self.layout()
        width = 0
        for s in range(self.n - 3):
            cols = [lay["z2"][s], lay["z2"][s + 1]]
            if "z1" in lay:
                cols += [lay["z1"][s], lay["z1"][s + 1]]
            cols += list(lay["v"][s : s + 4].ravel())
            width = max(width, max(cols) - min(cols))
        return int(max(width, 1))

    def pack(self, z1, z2, vertices) -> np.ndarray:
        y = np.zeros(self.num_shape)
        lay = self.layout()
        if "z1" in lay:
            y[lay["z1"]] = z1
        y[lay["z2"]] = z2
        if self.fit_vertices:
            y[lay["v"]] = vertices
        return y

    def alphas(self, y):
        lay = self.layout()
        a2 = jax.nn.softplus(y[lay["z2"]])
        if self.mode == "beta2":
            return jnp.ones_like(a2), a2
        return jnp.exp(y[lay["z1"]]), a2

    def natural_scale(self, y):
        """``d(natural)/d(z)`` per shape unknown: ``a1`` for ``exp``, ``sigmoid(z2)`` for softplus, 1 for vertices."""
        lay = self.layout()
        scale = jnp.ones(self.num_shape)
        if "z1" in lay:
            scale = scale.at[lay["z1"]].set(jnp.exp(y[lay["z1"]]))
        return scale.at[lay["z2"]].set(jax.nn.sigmoid(y[lay["z2"]]))

    def curve(self, y, vertices):
        """The fitted curve as a :mod:`betaverify.numeric` object (used for foot points and plots)."""
        v = y[self.layout()["v"]] if self.fit_vertices else vertices
        a1, a2 = self.alphas(y)
        if self.mode == "uniform":
            return UniformBetaSpline(v, a1, a2)
        return ContinuousBetaSpline(v, a1, a2)

    def local(self, y, vertices, segment, u, free, with_jacobian: bool):
        """Sample positions ``Q_{s_k}(u_k)`` and, optionally, their local Jacobians.

        Sample ``k`` on segment ``s`` depends on at most ``L`` unknowns: the ``z``
        values of joints ``s, s + 1`` (or the two global ``z`` in uniform mode),
        ``V_s .. V_{s+3}`` when fitted, and ``t_k`` when unknown. Returns ``q``
        ``(N, d)`` and, with ``with_jacobian``, ``G`` ``(N, d, L)`` and the
        unknowns' indices ``(N, L)`` in the flat vector, so ``dq_k = G_k dy[idx_k]``.
        ``free`` (0 or 1) multiplies the ``t_k`` columns: 0 freezes ``t`` for the
        alternation rounds without compiling a second solver.
        The weights of ``V_{s+r}`` are the E17 basis at ``beta(u)`` (E26 Hermite
        interpolation of the joint values), from :mod:`betaverify.numeric.basis`.
        """
        lay = self.layout()
        count = segment.shape[0]
        if self.num_t:
            # Joint solve: t is an unknown. The end segments' polynomials are evaluated
            # beyond [0, 1] rather than clipping t, which would zero dQ/dt there.
            t = y[self.num_shape :]
            segment = jnp.clip(jnp.floor(jax.lax.stop_gradient(t)), 0, self.n - 4).astype(jnp.int32)
            u = t - segment
        v = y[lay["v"]] if self.fit_vertices else vertices
        window = segment[:, None] + jnp.arange(4)
        vw = v[window]  # (N, 4, d)
        if self.mode == "uniform":
            shape_idx = jnp.broadcast_to(jnp.array([0, 1]), (count, 2))
        elif self.mode == "continuous":
            z1, z2 = jnp.asarray(lay["z1"]), jnp.asarray(lay["z2"])
            shape_idx = jnp.stack([z1[segment], z1[segment + 1], z2[segment], z2[segment + 1]], axis=-1)
        else:
            z2 = jnp.asarray(lay["z2"])
            shape_idx = jnp.stack([z2[segment], z2[segment + 1]], axis=-1)
        zloc = y[shape_idx]
        mode = self.mode

        def weights(zloc, u):
            if mode == "uniform":
                b1, b2 = jnp.exp(zloc[:, 0]), jax.nn.softplus(zloc[:, 1])
            elif mode == "continuous":
                b1 = _basis.E26(jnp.exp(zloc[:, 0]), jnp.exp(zloc[:, 1]), u)
                b2 = _basis.E26(jax.nn.softplus(zloc[:, 2]), jax.nn.softplus(zloc[:, 3]), u)
            else:
                b1 = jnp.ones_like(u)
                b2 = _basis.E26(jax.nn.softplus(zloc[:, 0]), jax.nn.softplus(zloc[:, 1]), u)
            return _basis.uniform_basis(b1, b2, u)

        w = weights(zloc, u)
        q = jnp.einsum("nr,nrd->nd", w, vw)
        if not with_jacobian:
            return q
        la = zloc.shape[1]
        tz = jnp.broadcast_to(jnp.eye(la)[:, None, :], (la, count, la))
        tu = jnp.zeros((la, count))
        if self.num_t:
            tz = jnp.concatenate([tz, jnp.zeros((1, count, la))])
            tu = jnp.concatenate([tu, jnp.ones((1, count))])
        dw = jax.vmap(lambda a, b: jax.jvp(weights, (zloc, u), (a, b))[1])(tz, tu)  # (L', N, 4)
        g = jnp.einsum("lnr,nrd->ndl", dw, vw)
        idx = [shape_idx]
        blocks = [g[..., :la]]
        if self.fit_vertices:
            d = self.d
            eye = jnp.eye(d)
            blocks.append((w[:, None, :, None] * eye[None, :, None, :]).reshape(count, d, 4 * d))
            idx.append(jnp.asarray(lay["v"])[window].reshape(count, 4 * d))
        if self.num_t:
            blocks.append(free * g[..., la:])
            idx.append(self.num_shape + jnp.arange(count)[:, None])
        return q, jnp.concatenate(blocks, axis=-1), jnp.concatenate(idx, axis=-1)

    def effective(self, y, args):
        """``y`` with the ``z2`` of tensions fixed at their bound replaced by ``-inf``
        (``softplus(-inf) = 0`` with derivative 0): ``args[8]`` is a 0/1 vector over
        the joints' ``z2``; without it (8 arguments) nothing is fixed."""
        if len(args) < 9:
            return y
        z2 = jnp.asarray(self.tension_index())
        return y.at[z2].set(jnp.where(args[8] > 0, -jnp.inf, y[z2]))

    def residuals(self, y, args):
        """``[sqrt(w_k) (Q(t_k) - P_k)]_k``, then ``sqrt(lambda)`` times the alpha differences,
        then (unknown ``t``) the pins ``(1 - free) (t_k - anchor_k)``, then (with
        ``at_bound``) the pins ``at_bound_j z2_j``.

        ``args = (vertices, samples, segment, u, sqrt_w, sqrt_smooth, free, anchor[, at_bound])``.
        With ``free = 0`` the pins hold ``t`` at ``anchor`` exactly (their Jacobian is
        the identity, the samples' ``t`` columns are zero, so the step in ``t`` is 0):
        the same compiled solver serves the alternation rounds and the joint solve.
        ``at_bound`` (0/1 per joint) fixes those tensions at 0 (:meth:`effective`);
        their unused ``z2`` are pinned at 0 so ``J^T J`` stays nonsingular, and the same
        compiled solver serves every active set.
        """
        vertices, samples, segment, u, sqrt_w, sqrt_smooth, free, anchor = args[:8]
        x = self.effective(y, args)
        q = _positions(self, x, vertices, segment, u, free)
        pieces = [(sqrt_w[:, None] * (q - samples)).reshape(-1)]
        if self.mode != "uniform":
            a1, a2 = self.alphas(x)
            pieces.append(sqrt_smooth * jnp.diff(a2))
            if self.mode == "continuous":
                pieces.append(sqrt_smooth * jnp.diff(a1))
        if self.num_t:
            pieces.append((1.0 - free) * (y[self.num_shape :] - anchor))
        if len(args) > 8:
            pieces.append(args[8] * y[jnp.asarray(self.tension_index())])
        return jnp.concatenate(pieces)

    def linear_solver(self):
        if self.banded:
            return lx.Normal(BandedCholesky(self.num_shape, self.bandwidth(), self.num_t))
        if self.num_shape + self.num_t <= DENSE_LIMIT:
            return lx.QR()
        return lx.NormalCG(rtol=1e-12, atol=1e-14, max_steps=4000)


@functools.partial(jax.custom_jvp, nondiff_argnums=(0,))
def _positions(problem: _Problem, y, vertices, segment, u, free):
    """``Q_{s_k}(u_k)`` with a hand-assembled sparse JVP.

    The JVP is ``dq_k = G_k dy[idx_k]`` from :meth:`_Problem.local`: the heavy
    basis code is traced once per residual evaluation (plus one vmapped ``jvp``
    over the ``L`` local directions), and every Jacobian-vector product that
    optimistix and lineax take afterwards (and its transpose) is a gather, a
    multiply and a scatter-add. Only ``y`` is differentiated; the data
    (vertices when not fitted, samples' ``segment``, ``u``) get no tangent.
    """
    return problem.local(y, vertices, segment, u, free, with_jacobian=False)


@_positions.defjvp
def _positions_jvp(problem, primals, tangents):
    y, vertices, segment, u, free = primals
    dy = tangents[0]
    q, g, idx = problem.local(y, vertices, segment, u, free, with_jacobian=True)
    return q, jnp.einsum("ndl,nl->nd", g, dy[idx])


def _solver(opts: FitOptions, problem: _Problem):
    linear = problem.linear_solver()
    if opts.solver == "levenberg-marquardt":
        return optx.LevenbergMarquardt(rtol=opts.rtol, atol=opts.atol, linear_solver=linear)
    if opts.solver == "gauss-newton":
        return optx.GaussNewton(rtol=opts.rtol, atol=opts.atol, linear_solver=linear)
    if opts.solver == "dogleg":
        return optx.Dogleg(rtol=opts.rtol, atol=opts.atol, linear_solver=linear)
    raise FitError(f"unknown solver {opts.solver!r}; choose one of {', '.join(SOLVERS)}")


def _cost(problem, y, args):
    r = problem.residuals(y, args)
    return 0.5 * jnp.sum(r * r)


@eqx.filter_jit
def _solve(problem: _Problem, solver, y0, args, max_steps: int):
    """One optimistix least-squares solve; returns ``(y, result, steps, cost)``."""
    sol = optx.least_squares(problem.residuals, solver, y0, args, max_steps=max_steps, throw=False)
    return sol.value, sol.result, sol.stats["num_steps"], _cost(problem, sol.value, args)


@eqx.filter_jit
def _bound_test(problem: _Problem, y, args):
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
    :meth:`_Problem.local`) and the smoothness rows' ``lambda`` per neighbour.
    """
    z2 = jnp.asarray(problem.tension_index())
    fixed = args[8]
    probe = y.at[z2].set(jnp.where(fixed > 0, -40.0, y[z2]))
    unfixed = (*args[:8], jnp.zeros_like(fixed))
    sig = jax.nn.sigmoid(probe[z2])
    g = jax.grad(lambda x: _cost(problem, x, unfixed))(probe)[z2] / sig
    vertices, _, segment, u, sqrt_w, sqrt_smooth, free = args[:7]
    _, jac, idx = problem.local(probe, vertices, segment, u, free, with_jacobian=True)
    column = jnp.zeros(y.shape[0]).at[idx].add(jnp.sum(jac * jac, axis=1) * (sqrt_w * sqrt_w)[:, None])
    h = column[z2] / (sig * sig)
    if problem.mode != "uniform":
        neighbours = jnp.full(z2.shape[0], 2.0).at[0].set(1.0).at[-1].set(1.0)
        h = h + sqrt_smooth * sqrt_smooth * neighbours
    step = jnp.where(h > 0, -g / jnp.where(h > 0, h, 1.0), -jnp.sign(g) * jnp.inf)
    operator = lx.JacobianLinearOperator(problem.residuals, y, args)
    dz = lx.linear_solve(operator, -problem.residuals(y, args), problem.linear_solver(), throw=False).value
    newton = jnp.where(fixed > 0, 0.0, jax.nn.sigmoid(y[z2]) * dz[z2])
    a2 = jnp.atleast_1d(problem.alphas(problem.effective(y, args))[1])
    return a2, newton, step


@eqx.filter_jit
def _foot_points(problem: _Problem, y, vertices, samples, guess, window, per_segment: int = 32, iterations: int = 8):
    """Parameters of the points of the current curve nearest to the samples.

    First the nearest of ``per_segment`` grid points per segment among those
    within ``window`` of ``guess`` (chord length the first time, the previous
    ``t`` after an alternation round), then Newton steps on ``|Q(t) - P_k|^2``,
    clipped to ``[0, n - 3]``. Chord length ignores how the vertices space the
    curve's parameter, the curve knows it; the window keeps a sample from jumping
    to another branch of a curve that passes close to itself.
    """
    curve = problem.curve(y, vertices)
    upper = float(problem.n - 3)
    grid = jnp.linspace(0.0, upper, per_segment * (problem.n - 3) + 1)
    points = curve(grid, check=False)

    def nearest(pg):
        p, g = pg
        dist = jnp.sum((points - p) ** 2, axis=-1)
        dist = jnp.where(jnp.abs(grid - g) <= window, dist, jnp.inf)
        return grid[jnp.argmin(dist)]

    t = jax.lax.map(nearest, (samples, guess), batch_size=256)

    def step(t, _):
        q, d1, d2 = curve.derivatives(t, 2, check=False)
        diff = q - samples
        g = jnp.sum(diff * d1, axis=-1)
        h = jnp.sum(d1 * d1, axis=-1) + jnp.sum(diff * d2, axis=-1)
        h = jnp.where(h > 1e-14, h, jnp.sum(d1 * d1, axis=-1) + 1e-14)
        return jnp.clip(t - g / h, 0.0, upper), None

    t, _ = jax.lax.scan(step, t, None, length=iterations)
    return t


@eqx.filter_jit
def _finish(problem: _Problem, y, args, with_normal: bool):
    """Distances ``|Q(t_k) - P_k|``, the cost, the natural alphas and (``with_normal``) the
    band of ``J^T J`` over the sample rows (Schur-complemented over ``t``) with the
    ``d(natural)/dz`` scale, in one compiled call."""
    vertices, samples, segment, u = args[:4]
    q = _positions(problem, problem.effective(y, args), vertices, segment, u, args[6])
    a1, a2 = problem.alphas(problem.effective(y, args))
    out = (jnp.linalg.norm(q - samples, axis=-1), _cost(problem, y, args), a1, a2)
    if not with_normal:
        return out
    rows = samples.size

    def fn(x):
        return problem.residuals(x, args)[:rows]

    if problem.banded:
        _, jvp = jax.linearize(fn, y)
        vjp = jax.linear_transpose(jvp, y)
        band, _ = recover_band(lambda v: vjp(jvp(v))[0], problem.num_shape, problem.bandwidth(), problem.num_t)
    else:
        jac = jax.jacfwd(fn)(y)
        band = jac.T @ jac
    return (*out, band, problem.natural_scale(y))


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
    lam0 = 0.1 * float(np.sum(w)) * h * h / (v.shape[0] - 2)
    return [max(opts.smooth, lam0 * 10.0 ** (-r)) for r in range(stages)]


def _locate(t: np.ndarray, num_segments: int) -> tuple[np.ndarray, np.ndarray]:
    segment = np.clip(np.floor(t), 0, num_segments - 1).astype(np.int32)
    return segment, t - segment


def _validate(vertices, samples, params, weights, opts: FitOptions):
    """Checked NumPy inputs ``(v, p, t or None, w)``; raises :class:`FitError`."""
    if opts.mode not in ("continuous", "uniform", "beta2"):
        raise FitError(f"unknown mode {opts.mode!r}; choose continuous, uniform or beta2")
    if opts.solver not in SOLVERS:
        raise FitError(f"unknown solver {opts.solver!r}; choose one of {', '.join(SOLVERS)}")
    if not (np.isfinite(opts.smooth) and opts.smooth >= 0):
        raise FitError(f"smooth must be finite and >= 0; got {opts.smooth}")
    if not (opts.alpha1_init > 0 and opts.alpha2_init > 0 and np.isfinite(opts.alpha1_init) and np.isfinite(opts.alpha2_init)):
        raise FitError("alpha1_init and alpha2_init must be finite and > 0")
    for option in ("max_steps", "max_rounds"):
        with _as_fit_error():
            check_integer(option, getattr(opts, option), 1)
    v = _finite("vertices", vertices, "(n, d)", 2)
    p = _finite("samples", samples, "(N, d)", 2)
    n, d = v.shape
    if n < 4:
        raise FitError(f"vertices: a curve needs at least 4 control vertices; got {n}")
    if d < 2:
        raise FitError(f"vertices must have dimension d >= 2; got d = {d}")
    if p.shape[1] != d:
        raise FitError(f"samples have dimension {p.shape[1]} but the vertices have dimension {d}")
    num_segments = n - 3
    t = None
    if params is not None:
        t = _finite("params", params, "(N,)", 1)
        if t.shape[0] != p.shape[0]:
            raise FitError(f"params has {t.shape[0]} values for {p.shape[0]} samples")
        if t.min() < 0 or t.max() > num_segments:
            raise FitError(f"params must lie in [0, {num_segments}] (n - 3 for {n} vertices); got {t.min()}..{t.max()}")
    w = np.ones(p.shape[0]) if weights is None else _finite("weights", weights, "(N,)", 1)
    if w.shape[0] != p.shape[0]:
        raise FitError(f"weights has {w.shape[0]} values for {p.shape[0]} samples")
    if not (w > 0).all():
        raise FitError("weights must be > 0")
    return v, p, t, w


def _start(problem: _Problem, opts: FitOptions, v: np.ndarray) -> np.ndarray:
    z1 = float(np.log(opts.alpha1_init))
    z2 = _softplus_inverse(opts.alpha2_init)
    if problem.mode == "uniform":
        return problem.pack(z1, z2, v)
    j = problem.joints
    return problem.pack(np.full(j, z1), np.full(j, z2), v)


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
        vertices: ``(n, d)`` control vertices, ``n >= 4``.
        samples: ``(N, d)`` sample points.
        params: ``(N,)`` parameters ``t_k`` in ``[0, n - 3]``, or ``None`` to
            estimate them (chord length, alternation, then a joint solve).
        weights: ``(N,)`` positive weights, default all 1.
        options: :class:`FitOptions`.
        progress: called as ``progress(stage, cost)`` after each solve.

    Returns:
        The :class:`FitResult`.

    Raises:
        FitError: malformed input, or an underdetermined problem (before solving).
    """
    opts = options or FitOptions()
    v, p, t, w = _validate(vertices, samples, params, weights, opts)
    n, d = v.shape
    num_segments = n - 3
    given_params = t is not None
    if not given_params:
        t = chord_length_parameters(p, num_segments)
    _check_determined(opts, n, d, _locate(t, num_segments)[0], p.size, 0 if given_params else p.shape[0])

    count = p.shape[0]
    problem = _Problem(opts.mode, opts.fit_vertices, n, d, num_t=0 if given_params else count)
    iterations, rounds, ok, status = 0, 0, True, "successful"
    with jax.enable_x64(True):
        y = _start(problem, opts, v)
        solver = _solver(opts, problem)
        fixed = (jnp.asarray(v), jnp.asarray(p))
        sqrt_w = jnp.asarray(np.sqrt(w))

        z2_index = problem.tension_index()
        at_bound = np.zeros(z2_index.size)

        def arguments(t, smooth=opts.smooth, free=1.0):
            segment, u = _locate(np.clip(t, 0.0, num_segments), num_segments)
            return (*fixed, jnp.asarray(segment), jnp.asarray(u), sqrt_w, jnp.asarray(np.sqrt(smooth)),
                    jnp.asarray(free), jnp.asarray(t), jnp.asarray(at_bound))

        def solve(y, args, steps_cap):
            nonlocal iterations, ok, status
            y, result, steps, cost = _solve(problem, solver, y, args, steps_cap)
            iterations += int(steps)
            ok = bool(result == optx.RESULTS.successful)
            status = "successful" if ok else _message(result)
            return y, float(cost)

        def solve_with_bounds(y, t, steps_cap):
            """``solve``, then the active-set loop for tensions at ``a2 = 0`` (module docstring)."""
            nonlocal at_bound, ok, status
            y, cost = solve(y, arguments(t), steps_cap)
            released = np.zeros(z2_index.size, dtype=int)
            for rounds_left in range(BOUND_ROUNDS, -1, -1):
                a2, newton, step = (np.asarray(x) for x in _bound_test(problem, y, arguments(t)))
                free_up = (at_bound > 0) & (step > BOUND_TOL)
                capture = (at_bound == 0) & (a2 + newton <= BOUND_CAPTURE * a2) & (released < 2)
                if not (free_up.any() or capture.any()):
                    return y, cost
                if rounds_left == 0:
                    ok, status = False, "the set of tensions at their bound alpha2 = 0 did not settle"
                    return y, cost
                released += free_up
                y = y.at[z2_index[capture]].set(0.0)
                y = y.at[z2_index[free_up]].set(np.array([_softplus_inverse(max(s_, 1e-6)) for s_ in step[free_up]]))
                at_bound = np.where(capture, 1.0, np.where(free_up, 0.0, at_bound))
                y, cost = solve(y, arguments(t), steps_cap)
            return y, cost

        if given_params:
            rounds = 1
            y, cost = solve_with_bounds(jnp.asarray(y), t, int(opts.max_steps))
            if progress:
                progress("solve", cost)
        else:
            # Alternation with t frozen (free = 0) and a decreasing smoothness weight,
            # then the joint solve (free = 1): one compiled solver for all of it.
            y = jnp.asarray(np.concatenate([y, t]))
            window = jnp.asarray(NEAREST_WINDOW)
            t = np.asarray(_foot_points(problem, y, *fixed, jnp.asarray(t), window))
            stages = int(opts.max_rounds)
            schedule = _continuation(v, w, opts, stages)
            for rounds in range(1, stages + 1):
                y = y.at[problem.num_shape :].set(jnp.asarray(t))
                y, cost = solve(y, arguments(t, schedule[rounds - 1], 0.0), min(int(opts.max_steps), ALTERNATION_STEPS))
                if progress:
                    progress(f"round {rounds}", cost)
                previous = t
                t = np.asarray(_foot_points(problem, y, *fixed, jnp.asarray(t), jnp.asarray(ROUND_WINDOW)))
                if np.max(np.abs(t - previous)) < 1e-12:
                    break
            y = y.at[problem.num_shape :].set(jnp.asarray(t))
            y, cost = solve_with_bounds(y, t, int(opts.max_steps))
            if progress:
                progress("joint", cost)
            t = np.asarray(y[problem.num_shape :])
        args = arguments(t)
        want_normal = p.size > problem.num_shape + problem.num_t and problem.num_shape <= COVARIANCE_LIMIT
        if want_normal and not problem.banded and p.size * (problem.num_shape + problem.num_t) > 5e7:
            want_normal = False
        finished = _finish(problem, y, args, want_normal)
        distances, cost, a1, a2 = (np.asarray(x) for x in finished[:4])
        cost = float(cost)
        errors, note = _standard_errors(problem, finished, w, opts, want_normal, z2_index[at_bound > 0])
        y_np = np.asarray(y)
        if not given_params:
            t = np.clip(t, 0.0, num_segments)
        fitted_vertices = y_np[problem.layout()["v"]] if opts.fit_vertices else v

    joints = n - 2
    if opts.mode == "uniform":
        a1, a2 = np.full(joints, float(a1)), np.full(joints, float(a2))
    if not np.isfinite(cost) or not np.all(np.isfinite(a1)) or not np.all(np.isfinite(a2)):
        ok, status = False, "the solve produced non-finite values (try another start or --smooth)"
    return FitResult(
        alpha1=a1,
        alpha2=a2,
        vertices=fitted_vertices,
        params=np.asarray(t, dtype=np.float64),
        rms=float(np.sqrt(np.mean(distances**2))),
        max_residual=float(distances.max()),
        cost=cost,
        iterations=iterations,
        rounds=rounds,
        converged=bool(ok),
        status=status,
        standard_errors=errors,
        standard_error_note=note,
        options=opts,
        at_bound=[int(j) for j in np.flatnonzero(at_bound)],
    )


def _inverse_diagonal(a: np.ndarray, bandwidth: int | None):
    """``diag(A^{-1})`` of a symmetric positive definite ``A``, or a note when it is
    singular or ill-conditioned (condition number > 1e14).

    Banded ``A`` uses LAPACK's banded routines: extreme eigenvalues by
    ``eig_banded`` (``O(n b^2)``) and the inverse by a banded Cholesky solve
    (``O(n^2 b)``), instead of dense ``O(n^3)`` SVD and inversion.
    """
    import scipy.linalg as sl

    n = a.shape[0]
    if bandwidth is None or n <= 64:
        condition = np.linalg.cond(a)
        if not np.isfinite(condition) or condition > 1e14:
            return f"J^T J is singular or ill-conditioned (condition number {condition:.3g})"
        return np.diag(np.linalg.inv(a))
    b = min(bandwidth, n - 1)
    ab = np.zeros((b + 1, n))  # LAPACK upper band storage: ab[b + i - j, j] = a[i, j]
    for k in range(b + 1):
        ab[b - k, k:] = np.diagonal(a, k)
    lo = sl.eig_banded(ab, eigvals_only=True, select="i", select_range=(0, 0))[0]
    hi = sl.eig_banded(ab, eigvals_only=True, select="i", select_range=(n - 1, n - 1))[0]
    if not (lo > 0) or hi / lo > 1e14:
        condition = hi / lo if lo > 0 else np.inf
        return f"J^T J is singular or ill-conditioned (condition number {condition:.3g})"
    factor = sl.cholesky_banded(ab)
    return np.diag(sl.cho_solve_banded((factor, False), np.eye(n)))


def _band_to_dense(p: np.ndarray, size: int, bandwidth: int) -> np.ndarray:
    k = 2 * bandwidth + 1
    i, j = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    inside = np.abs(i - j) <= bandwidth
    out = np.zeros((size, size))
    out[inside] = p[(j % k)[inside], i[inside]]
    return 0.5 * (out + out.T)


def _standard_errors(problem: _Problem, finished, weights: np.ndarray, opts: FitOptions, formed: bool,
                     fixed: np.ndarray = np.zeros(0, dtype=int)):
    """``se = sqrt(diag(s^2 (J^T J)^{-1}))`` in the natural parameters, ``s^2 = SSR / (m - p)``.

    Unknowns in ``fixed`` (tensions on their bound) are not estimated: their rows
    and columns are removed (which keeps the band) and their error is NaN.

    ``J`` is taken in ``z`` and mapped to the natural alphas by the chain rule
    (``J_a = J_z diag(dz/da)``). With unknown ``t`` the shape block of the
    inverse is the inverse of the Schur complement, i.e. the ``t_k`` are
    marginalised. Above ``COVARIANCE_LIMIT`` unknowns the dense covariance is
    not formed.
    """
    unknowns = problem.num_shape + problem.num_t - fixed.size
    residual_count = weights.size * problem.d
    if residual_count <= unknowns:
        return None, "no degrees of freedom left for a variance estimate"
    if not formed:
        return None, f"{unknowns} unknowns: the dense covariance is not formed"
    distances, _, _, _, band, scale = finished
    band = np.asarray(band)
    kept = np.setdiff1d(np.arange(problem.num_shape), fixed)
    if problem.banded:
        jtj = _band_to_dense(band, problem.num_shape, problem.bandwidth())[np.ix_(kept, kept)]
    else:
        band = band[np.ix_(*[np.setdiff1d(np.arange(band.shape[0]), fixed)] * 2)]
        try:
            jtj = np.linalg.inv(np.linalg.inv(band)[: kept.size, : kept.size]) if problem.num_t else band
        except np.linalg.LinAlgError:
            return None, "J^T J is singular"
    scale = np.asarray(scale)[kept]
    jtj = jtj / scale[:, None] / scale[None, :]
    # Residuals are sqrt(w) (Q - P); the weights enter through the distances.
    ssr = float(np.sum(np.asarray(distances) ** 2 * weights))
    s2 = ssr / (residual_count - unknowns)
    variances = _inverse_diagonal(jtj, problem.bandwidth() if problem.banded else None)
    if isinstance(variances, str):
        return None, variances
    se = np.full(problem.num_shape, np.nan)
    se[kept] = np.sqrt(np.clip(s2 * variances, 0, None))
    lay = problem.layout()
    out: dict[str, np.ndarray] = {}
    if "z1" in lay:
        out["alpha1"] = np.atleast_1d(se[lay["z1"]])
    out["alpha2"] = np.atleast_1d(se[lay["z2"]])
    if opts.fit_vertices:
        out["vertices"] = se[lay["v"]]
    return out, ""
