"""What a fit is asked (:class:`FitOptions`) and what it found (:class:`FitResult`)."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..numeric._util import check_finite, check_real_dtype

__all__ = ["FitError", "FitOptions", "FitResult", "SOLVERS", "SOLVER_RESULTS", "TERMINATIONS", "as_fit_error",
           "finite_array"]

Mode = Literal["continuous", "uniform", "beta2"]
#: ``FitOptions.solver``: the optimistix least-squares solvers a fit can use.
SOLVERS = ("levenberg-marquardt", "gauss-newton", "dogleg")
#: A solver as plain data, ``(FitOptions.solver, rtol, atol, ftol)``: part of a program's store key.
SolverChoice = tuple[str, float, float, float]
#: optimistix's results a chunk of solver steps reports, as the integer codes of a program's output.
SOLVER_RESULTS = ("successful", "nonlinear_max_steps_reached", "nonlinear_divergence", "singular")

#: ``FitResult.termination`` -> what ended the last solve, and whether that is convergence.
TERMINATIONS = {
    "solver-tolerance": (True, "a solver step changed the cost by at most ftol (relative), or optimistix's Cauchy test "
                               "passed (the step and the residual change below rtol, atol), at a small scaled gradient"),
    "gradient": (True, "the scaled gradient is below gtol"),
    "cost-decrease": (True, "the relative decrease of the cost over the last chunk of steps is below ftol"),
    "noise-floor": (True, "the residual is at the rounding floor of the samples"),
    "stalled": (True, "the step limit was reached, but the cost had stopped decreasing (relative decrease below stall_tol)"),
    "step-limit": (False, "the step limit was reached while the cost was still decreasing"),
    "diverged": (False, "the solver diverged or met a singular system"),
    "active-set": (False, "the set of tensions at their bound alpha2 = 0 did not settle"),
    "non-finite": (False, "the solve produced non-finite values"),
}


class FitError(ValueError):
    """The fitting problem is malformed or underdetermined (said before solving), or its
    result is not finite (said before anything is written)."""


@contextlib.contextmanager
def as_fit_error():
    """The numeric package's input rules, raising :class:`FitError` (a ``ValueError``)."""
    try:
        yield
    except FitError:
        raise
    except ValueError as err:
        raise FitError(str(err)) from None


#: Largest coordinate magnitude accepted: sums of squared distances of larger ones can overflow float64.
MAX_MAGNITUDE = 1e100


def finite_array(name: str, value, shape_rule: str, ndim: int) -> np.ndarray:
    """``value`` as a float64 array of rank ``ndim``, non-empty, finite, with entries of
    magnitude at most :data:`MAX_MAGNITUDE`.

    Raises:
        FitError: naming ``name`` and the rule (``shape_rule`` for the rank).
    """
    try:
        raw = np.asarray(value)
    except ValueError:  # a ragged nested list
        raise FitError(f"{name} must be numeric (a rectangular array)") from None
    with as_fit_error():
        check_real_dtype(name, raw.dtype)
    arr = raw.astype(np.float64)
    if arr.ndim != ndim:
        raise FitError(f"{name} must have shape {shape_rule}; got shape {arr.shape}")
    if arr.size == 0:
        raise FitError(f"{name} is empty")
    with as_fit_error():
        check_finite(name, arr)
    if np.abs(arr).max() > MAX_MAGNITUDE:
        raise FitError(f"{name} has entries of magnitude {np.abs(arr).max():.3g}; at most {MAX_MAGNITUDE:g} "
                       "is accepted (their squared distances would overflow float64)")
    return arr


@dataclass(frozen=True)
class FitOptions:
    """How to fit.

    Attributes:
        mode: ``"continuous"``, ``"uniform"`` or ``"beta2"``.
        closed: a closed curve (BB83 §5.5): the ``n`` vertices are cyclic, ``n`` segments
            and ``n`` joints, the seam a G2 joint like the others.
        fit_vertices: also fit the control vertices.
        smooth: the weight ``lambda`` of the penalty on neighbouring alpha differences.
        vertex_anchor: with ``fit_vertices``, the relative weight of the pull of each
            vertex towards its start (rows ``sqrt(rho) (V_j - V_j^0)``, ``rho =
            vertex_anchor sum(w) / n``, commensurate with one vertex's share of the data):
            it keeps a vertex the samples barely determine from running away, at a bias of
            about ``vertex_anchor`` relative on the others (:mod:`betaverify.fit.core`,
            "Vertices"). 0 turns it off.
        solver: ``"levenberg-marquardt"``, ``"gauss-newton"`` or ``"dogleg"``.
        rtol, atol: optimistix's own (Cauchy) tolerances on the step and the residual change.
        ftol: converged when one solver step changes the cost by at most ``ftol`` (relative),
            or the cost falls by less than ``ftol`` over a chunk of ``CHUNK_STEPS`` steps.
        gtol: converged when the scaled gradient ``max_j |J_j . r| / (|J_j| |r|)`` (the
            cosine between the residual and each Jacobian column, MINPACK's test) is
            below ``gtol``.
        stall_tol: at the step limit, a fit whose cost fell by less than this (relative)
            over its last chunk is reported converged, with a remark.
        max_steps: solver steps per shape solve.
        max_rounds: alternation rounds before the joint solve when ``t`` is unknown.
        alpha1_init, alpha2_init: the starting joint values.
        bucket: pad the samples to their size bucket (:func:`betaverify.fit.core.sample_bucket`),
            so fits of nearby sizes reuse one compiled program; the padding has weight 0 and
            does not change the result beyond rounding (tested to 1e-12).
    """

    mode: Mode = "continuous"
    closed: bool = False
    fit_vertices: bool = False
    smooth: float = 0.0
    vertex_anchor: float = 1e-6
    solver: str = "levenberg-marquardt"
    rtol: float = 1e-12
    atol: float = 1e-12
    ftol: float = 1e-10
    gtol: float = 1e-8
    stall_tol: float = 1e-5
    max_steps: int = 200
    max_rounds: int = 6
    alpha1_init: float = 1.0
    alpha2_init: float = 1.0
    bucket: bool = True


@dataclass
class FitResult:
    """What the fit found (all arrays are NumPy float64).

    Attributes:
        alpha1, alpha2: per-joint values (constant arrays in ``uniform`` mode); ``n - 2``
            of them for an open curve, ``n`` for a closed one.
        vertices: the control vertices (fitted or as given); the ``n`` distinct cyclic
            vertices of a closed curve.
        params: the sample parameters ``t_k`` (given or refined), in ``[0, segments]``.
        rms, max_residual: of the distances ``|Q(t_k) - P_k|``.
        cost: the minimised objective.
        iterations: solver steps, summed over alternation rounds.
        rounds: alternation rounds (1 when ``t`` was given).
        converged: the last solve met one of the convergence tests (:data:`TERMINATIONS`)
            and ``t`` and the active set settled.
        termination: the key of :data:`TERMINATIONS` that ended the last solve.
        status: a one-line description of the termination.
        remark: what the user may want to know about a converged fit (e.g. "stalled").
        standard_errors: of the fitted alphas, from ``s^2 (J^T J)^{-1}`` at the
            solution, when the problem is well-determined; else ``None``.
        standard_error_note: why they are missing, if they are.
        at_bound: joints whose tension is fixed at its bound ``alpha2 = 0``
            (KKT-checked); one entry ``0`` in ``uniform`` mode when the single ``beta2`` is 0.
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
    termination: str = "solver-tolerance"
    remark: str = ""
    standard_errors: dict[str, np.ndarray] | None = None
    standard_error_note: str = ""
    options: FitOptions = field(default_factory=FitOptions)
    at_bound: list[int] = field(default_factory=list)

    @property
    def closed(self) -> bool:
        return self.options.closed

    def curve(self):
        """The fitted curve as a :mod:`betaverify.numeric` object: a
        :class:`~betaverify.numeric.UniformBetaSpline` in ``uniform`` mode, else a
        :class:`~betaverify.numeric.ContinuousBetaSpline`; closed curves through
        :func:`~betaverify.numeric.closed_curve`."""
        from ..numeric import shaped_curve

        if self.options.mode == "uniform":
            return shaped_curve(self.vertices, float(self.alpha1[0]), float(self.alpha2[0]), closed=self.closed, uniform=True)
        return shaped_curve(self.vertices, self.alpha1, self.alpha2, closed=self.closed)

    def to_json(self) -> dict[str, Any]:
        """Every field as JSON values (finite numbers only; a missing standard error is ``null``)."""
        out: dict[str, Any] = {
            "format": "betaverify-fit",
            "mode": self.options.mode,
            "closed": self.closed,
            "solver": self.options.solver,
            "vertices": self.vertices.tolist(),
            "alpha1": self.alpha1.tolist(),
            "alpha2": self.alpha2.tolist(),
        }
        if self.options.mode == "uniform":
            out["beta1"], out["beta2"] = float(self.alpha1[0]), float(self.alpha2[0])
        out.update({
            "params": self.params.tolist(),
            "rms": self.rms,
            "max_residual": self.max_residual,
            "cost": self.cost,
            "iterations": self.iterations,
            "rounds": self.rounds,
            "converged": self.converged,
            "termination": self.termination,
            "status": self.status,
            "remark": self.remark,
            "smooth": self.options.smooth,
            "fit_vertices": self.options.fit_vertices,
            "alpha2_at_bound": list(self.at_bound),
        })
        # A tension on its bound has no standard error: NaN here, null in JSON.
        out["standard_errors"] = (
            {k: np.where(np.isnan(v), None, v).tolist() for k, v in self.standard_errors.items()}
            if self.standard_errors is not None else None
        )
        if self.standard_error_note:
            out["standard_error_note"] = self.standard_error_note
        return out
