"""Standard errors of the fitted shape parameters: ``s^2 (J^T J)^{-1}`` at the solution."""

from __future__ import annotations

import numpy as np

from .options import FitOptions
from .problem import Problem

__all__ = ["COVARIANCE_LIMIT", "standard_errors"]

#: Standard errors are formed (dense covariance) up to this many unknowns.
COVARIANCE_LIMIT = 4000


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



def standard_errors(problem: Problem, finished, weights: np.ndarray, opts: FitOptions, formed: bool,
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
    # ``weights`` are the real samples' (a size bucket's padding has none, and its pinned
    # t_k are not estimated): the first ``weights.size`` distances and parameters.
    unknowns = problem.num_shape + (weights.size if problem.num_t else 0) - fixed.size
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
        # The real samples' t_k only: a size bucket's padding t_k have zero columns in the sample rows.
        rows = np.concatenate([kept, problem.num_shape + np.arange(weights.size if problem.num_t else 0)])
        band = band[np.ix_(rows, rows)]
        try:
            jtj = np.linalg.inv(np.linalg.inv(band)[: kept.size, : kept.size]) if problem.num_t else band
        except np.linalg.LinAlgError:
            return None, "J^T J is singular"
    scale = np.asarray(scale)[kept]
    with np.errstate(divide="ignore", invalid="ignore"):
        jtj = jtj / scale[:, None] / scale[None, :]
    if not np.all(np.isfinite(jtj)):  # an alpha1 = exp(z) under- or overflowed: d alpha / dz is 0 or inf
        return None, "J^T J is singular: a shape parameter went to 0 or infinity (the data do not determine it)"
    # Residuals are sqrt(w) (Q - P); the weights enter through the distances.
    ssr = float(np.sum(np.asarray(distances)[: weights.size] ** 2 * weights))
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

