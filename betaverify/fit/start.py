"""Where a fit starts: chord-length parameters and a control polygon from the samples alone.

Given only samples ``P_0 .. P_{N-1}`` and a vertex count ``n``, the starting polygon
is the linear least-squares uniform cubic B-spline (the Beta-spline with ``beta1 = 1,
beta2 = 0``) at chord-length parameters:

    min_V  sum_k | sum_r b_r(u_k) V_{s_k + r} - P_k |^2,

``s_k, u_k`` the segment and local parameter of ``t_k``, ``b_r`` the uniform basis
(from :class:`betaverify.numeric.UniformBetaSpline`, not typed in). For a closed curve
the vertex indices wrap modulo ``n`` and the chord lengths include the closing chord
``P_{N-1} -> P_0``, so ``t`` runs over ``[0, n)``. This is the classic start (scipy's
``splprep`` with the same parametrisation solves the same problem on its own knots);
the fit then refines parameters, shape and, if asked, vertices.
"""

from __future__ import annotations

import numpy as np

from ..numeric import UniformBetaSpline
from ..numeric._util import check_integer
from .options import FitError, as_fit_error, finite_array

__all__ = ["chord_length_parameters", "initial_polygon", "min_vertices"]


def min_vertices(closed: bool) -> int:
    """The fewest control vertices of a curve: 4 open (one segment), 3 closed."""
    return 3 if closed else 4


def chord_length_parameters(samples: np.ndarray, num_segments: int, *, closed: bool = False) -> np.ndarray:
    """Cumulative chord length of the samples, scaled to ``[0, num_segments]``.

    Closed: the closing chord from the last sample back to the first counts too, so
    the first sample is at 0 and the last short of ``num_segments`` by the closing
    chord's share.

    Raises:
        FitError: samples not a finite ``(N, d)`` array of numbers, ``num_segments`` not an
            integer >= 1, or all samples at one point.
    """
    samples = finite_array("samples", samples, "(N, d)", 2)
    with as_fit_error():
        check_integer("num_segments", num_segments, 1)
    points = np.concatenate([samples, samples[:1]]) if closed else samples
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = steps.sum()
    if total == 0:
        raise FitError("all samples coincide: chord-length parameters are undefined; give --params")
    # The minimum: rounding in the cumulative sum must not put the last sample past the end.
    return np.minimum(np.concatenate([[0.0], np.cumsum(steps)])[: samples.shape[0]] / total * num_segments, num_segments)


def initial_polygon(samples: np.ndarray, count: int, *, closed: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares uniform cubic B-spline polygon of ``count`` vertices (module docstring).

    Args:
        samples: ``(N, d)`` points in curve order.
        count: the number of control vertices (``>= 4`` open, ``>= 3`` closed).
        closed: fit a closed curve (cyclic vertices).

    Returns:
        ``(vertices (count, d), params (N,))``: the polygon and the chord-length parameters
        it was fitted at.

    Raises:
        FitError: a bad count, too few samples for ``count`` vertices, or samples that leave
            some vertex undetermined (no sample on the segments it weights).
    """
    samples = finite_array("samples", samples, "(N, d)", 2)
    least = min_vertices(closed)
    with as_fit_error():
        check_integer("the vertex count", count, least)
    if samples.shape[0] < count:
        raise FitError(f"{samples.shape[0]} samples cannot determine {count} control vertices; "
                       "give fewer vertices or more samples")
    segments = count if closed else count - 3
    params = chord_length_parameters(samples, segments, closed=closed)
    segment = np.clip(np.floor(params), 0, segments - 1).astype(int)
    u = params - segment
    # C[r, g] of b_r(u) = sum_g C[r, g] u^g at beta1 = 1, beta2 = 0, then Horner in NumPy:
    # one small JAX call instead of a compiled program per new number of samples.
    c = np.asarray(UniformBetaSpline(np.zeros((4, 1)), 1.0, 0.0).coefficients())
    weights = ((c[:, 3] * u[:, None] + c[:, 2]) * u[:, None] + c[:, 1]) * u[:, None] + c[:, 0]  # (N, 4): V_s .. V_{s+3}
    # The normal equations A^T A V = A^T P, accumulated from the 4 nonzero weights per row:
    # A (N x count) is never formed, so 10^6 samples cost O(N) memory.
    columns = [(segment + r) % count if closed else segment + r for r in range(4)]
    normal = np.zeros((count, count))
    rhs = np.zeros((count, samples.shape[1]))
    for r in range(4):
        np.add.at(rhs, columns[r], weights[:, r, None] * samples)
        for c in range(4):
            np.add.at(normal, (columns[r], columns[c]), weights[:, r] * weights[:, c])
    eigenvalues = np.linalg.eigvalsh(normal)
    if not eigenvalues[0] > 1e-12 * eigenvalues[-1]:
        raise FitError(f"the samples do not determine {count} control vertices (some segments have too few "
                       "samples); give fewer vertices")
    return np.linalg.solve(normal, rhs), params
