"""Adaptive subdivision rendering of Beta2-spline curves and surfaces (BD85, "Subdivision").

Each segment (patch) is mapped to Bezier form (:mod:`betaverify.render.bezier`),
then split at parameter 1/2 by de Casteljau until a *flatness bound* is at most
``eps``; a flat piece is replaced by its chord (curves) or by triangles (surfaces).
Every bound below is a proof, not a heuristic: it rests only on the Bezier
convex-hull property (Bernstein polynomials are nonnegative and sum to one), so
the output is within ``eps`` of the true curve/surface up to float64 rounding.

Curves. For a Bezier polygon ``w_0..w_3`` of the sub-curve ``P`` on ``[t_0, t_1]``:

* ``"chord"`` (BD85 Figure 7): ``delta = max_{i=1,2} dist(w_i, [w_0, w_3])``,
  distance to the chord *segment*. ``P`` lies in the hull of the ``w_i`` and the
  distance to a convex set is convex, so every point of ``P`` is within ``delta``
  of the chord. Conversely, the projection of ``P(s)`` onto the chord's line runs
  continuously from ``w_0`` to ``w_3``, so every chord point is the foot of some
  ``P(s)``, at distance ``<= delta``: the Hausdorff distance is at most ``delta``.
  Measuring to the infinite *line* instead (:func:`line_flatness`) is unsound:
  a collinear polygon ``0, 4, -3, 1`` has line distance 0 but the curve overshoots
  the chord.
* ``"parametric"``: ``delta = max_{i=1,2} |w_i - ((3-i) w_0 + i w_3)/3|``. The
  chord ``L(s) = (1-s) w_0 + s w_3`` has Bezier points ``((3-i) w_0 + i w_3)/3``,
  so ``|P(s) - L(s)| <= delta`` at *corresponding* parameters (stronger; about
  as many pieces).

Surfaces. For a Bezier graph ``W`` (4x4, first index ``u``) of ``S`` on a
parameter rectangle, with corners ``W00, W30, W03, W33``, bilinear interpolant
``Bil`` of the corners and twist ``d = W00 - W30 - W03 + W33``:

    |S - Bil| <= delta_B = max_ij |W_ij - Bil(i/3, j/3)|      (bilinear precision)
    |Bil - A| <= |d| / 16

where ``A`` is the paper's four-triangle approximation with the averaged corner
point ``W_a = Bil(1/2, 1/2)`` (``Bil - A = d (st - PL(st))`` and
``|st - PL(st)| <= 1/16`` on each of the four triangles). The output mesh
``M`` is ``A`` refined: its centre is the true surface point ``S(1/2, 1/2)``
(``center="surface"``, the default, so that every vertex lies on the surface) or
``W_a`` (``center="average"``, the paper's choice), and each outer edge carries
the corners of finer neighbouring pieces (T-vertices, which are surface
points), so each of the paper's triangles becomes a fan around the centre. Then
``M - A`` is piecewise linear with vertex values ``S(p) - A(p)``: zero at
corners, ``<= delta_E`` (the largest deviation of a boundary control point, which
bounds each edge curve against its chord) at T-vertices, ``r_c = |centre - W_a|``
at the centre. Hence the certificate

    |S - M| <= delta_B + |d|/16 + max(r_c, delta_E)

at corresponding parameters, which bounds the Hausdorff distance both ways. Why not
the paper's Figure 8 test (:func:`plane_flatness`)? It bounds the distance of the
surface to a plane through three corners, which says nothing about the deviation
*within* that plane between the surface and the triangles actually output: a graph
lying in a plane but curved within it passes with distance 0 while the triangles
cut off its curved boundary. It is undefined when those corners are collinear or
coincide (degenerate graphs, e.g. at a pole of a surface of revolution). And for
a twisted graph, nearness to the plane does not control the four-triangle error,
which needs the ``|d|/16`` and ``delta_B`` terms above. The direction to split
follows the paper ("flat along u / along v"): ``delta_u`` (``delta_v``) is the
parametric flatness of the u-curves (v-curves) of the graph; the larger is
split, the wider parameter side when both are below ``eps/8``.

Cracks. Pieces are keyed by exact dyadic parameters (integers at scale
``2^(max_depth+1)``), vertices are shared by key, and T-vertices are inserted, so
the mesh is conforming (watertight): every interior edge belongs to exactly two
triangles, across patch boundaries as well. (Each vertex is computed once, by the
first piece in the sorted order that has it as a corner.) Seams of closed
surfaces (the goblet's v = 0 and v = m - 3) coincide in space but are separate
parameter boundaries, each vertex keeping its own parameters: the mesh does not weld
them (the OBJ/PLY export does, :func:`betaverify.render.export.weld`). It does make
them conform: the last three columns of the control graph equal to the first three
(within :data:`WELD_TOLERANCE` of the graph's size; likewise rows) give
``S(u, 0) = S(u, m - 3)`` for every ``u`` (at ``v = 0`` the basis weights of columns
``0, 1, 2`` are those of columns ``m - 3, m - 2, m - 1`` at ``v = m - 3``, by position
continuity), so the corners of pieces along one side are inserted as T-vertices on the
other, each computed on its own side from the piece's boundary curve (a surface point
on the piece's edge, which the ``delta_E`` term of the certificate covers).

Termination. Depth is capped (``max_depth`` per direction) and so is the number of
pieces; hitting a cap raises :class:`SubdivisionLimitError` (a ``ValueError``),
which in practice means ``eps`` is below what float64 can resolve at the
coordinates' scale.

Domain. ``beta2 >= 0`` is required: BD85 (after BB83) guarantees the convex-hull
property of the Beta2-spline for nonnegative tension. (The Bezier bounds above
would hold for any ``beta2 > -12``, where ``M(beta2)`` exists.)

Beta-splines (:func:`render_spline`). A :class:`~betaverify.numeric.UniformBetaSpline`
with any ``beta1 > 0`` has cubic segments; their Bezier polygons
(:func:`~betaverify.render.bezier.power_to_bezier`) go through the same loop
(:func:`subdivide_bezier`) and bounds. A :class:`~betaverify.numeric.ContinuousBetaSpline`
has rational segments of degree ``N`` (18 for E26)
(:func:`~betaverify.render.bezier.continuous_to_rational_bezier`); with homogeneous
control points ``(w_i R_i, w_i)``, all ``w_i > 0``, the curve piece lies in the hull
of the ``R_i``, which de Casteljau in homogeneous coordinates keeps for each half.
The bounds are the ones above read for that hull:

* ``"chord"`` (:func:`rational_chord_flatness`): ``max_{0<i<N} dist(R_i, [R_0, R_N])``;
  the Hausdorff argument above uses only that the piece lies in the hull and runs
  continuously from ``R_0`` to ``R_N``.
* ``"parametric"`` (:func:`rational_parametric_flatness`): with
  ``L(s) = (1-s) R_0 + s R_N`` and ``W(s) = sum_i B^N_i(s) w_i``,
  ``Q - L = (sum_i B^N_i w_i R_i - L W) / W``. The numerator has degree ``N + 1``
  and Bernstein coefficients ``e_k = ((N+1-k) w_k (R_k - R_0) + k w_{k-1} (R_{k-1} - R_N)) / (N+1)``
  (degree elevation of the first term, the product rule of Bernstein forms for the
  second), and ``W >= min_i w_i``, so ``|Q(s) - L(s)| <= max_k |e_k| / min_i w_i``.

A piece with a weight ``<= 0`` has no hull certificate and is split (its weights
tend to the values of ``delta``, which keeps one sign on a segment); for
``alpha1 > 0``, ``alpha2 >= 0`` (required) no weight is ``<= 0``. The polyline's
vertices are then evaluated by the curve itself (the numeric API) at the pieces'
dyadic parameters, and each piece's bound adds the distance between those points
and the piece's end control points ``R_0``, ``R_N`` (the chord between the
evaluated points lies within that distance of the certified chord, at
corresponding points): float64 rounding of the two routes is counted, not
assumed away; a piece whose total exceeds ``eps`` is split further. A closed
curve's last vertex is its first (``Q(m) = Q(0)``; the rounding difference, if
any, is in the last piece's bound). A 1-D (functional) spline ``y(t)`` is drawn as
its graph ``(t, y(t))``, distances measured in that plane.
"""

from __future__ import annotations

import math
import numbers
from bisect import bisect_left, bisect_right
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from .bezier import (continuous_to_rational_bezier, curve_to_bezier, power_to_bezier, split_half,
                     split_half_homogeneous, surface_to_bezier)

__all__ = [
    "Polyline",
    "Mesh",
    "SubdivisionLimitError",
    "chord_flatness",
    "line_flatness",
    "parametric_flatness",
    "plane_flatness",
    "rational_chord_flatness",
    "rational_parametric_flatness",
    "surface_certificate",
    "render_curve",
    "render_spline",
    "render_surface",
    "subdivide_bezier",
    "BezierPieces",
    "check_beta1",
    "check_beta2",
    "check_eps",
    "check_curve_vertices",
    "check_spline_vertices",
    "check_surface_vertices",
]

#: Largest accepted coordinate magnitude: squared distances must not overflow.
MAX_COORDINATE = 1e150
#: Points (or control points) closer than this, relative to the model size (the diagonal of
#: their bounding box), are one point: seams of closed surfaces are found with it and the
#: OBJ/PLY export welds with it. Copies of one point computed by different routes differ by
#: float64 rounding, a few units in the last place (<= 2e-15 of the size on the goblet's seam
#: and pole and on tori whose wrap-around columns are recomputed); distinct vertices lie far
#: apart (>= 6e-7 of the size on goblets down to eps = 3e-4, the closest next to the pole,
#: where the radius grows like u^3; >= 1e-3 on tori). Closer distinct vertices, at a finer eps
#: next to a pole, merge too; the export states how far that moved the mesh.
WELD_TOLERANCE = 1e-9
CURVE_FLATNESS = ("chord", "parametric")
CENTERS = ("surface", "average")


class SubdivisionLimitError(ValueError):
    """Subdivision hit its depth or size cap before every piece was flat within eps."""


# ----------------------------------------------------------------------------- validation


def _real(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def check_beta2(beta2) -> float:
    """``beta2`` as a float; ``ValueError`` unless it is finite and ``>= 0``."""
    b = _real("beta2", beta2)
    if b < 0:
        raise ValueError(
            f"beta2 must be >= 0 (the Beta2-spline convex-hull guarantee needs nonnegative tension), got {beta2!r}"
        )
    return b


def check_beta1(beta1) -> float:
    """``beta1`` as a float; ``ValueError`` unless it is finite and ``> 0`` (the bias rule of BB83)."""
    b = _real("beta1", beta1)
    if b <= 0:
        raise ValueError(f"beta1 must be > 0 (bias), got {beta1!r}")
    return b


def check_eps(eps) -> float:
    """``eps`` as a float; ``ValueError`` unless it is finite and ``> 0``."""
    e = _real("eps", eps)
    if e <= 0:
        raise ValueError(f"eps must be > 0, got {eps!r}")
    return e


def _array(name: str, vertices) -> np.ndarray:
    try:
        raw = np.asarray(vertices)
    except (ValueError, TypeError) as err:  # ragged nesting
        raise ValueError(f"{name} must be a rectangular numeric array ({err})") from None
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a numeric array of reals, got dtype {raw.dtype}")
    a = raw.astype(np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite: found NaN or infinity")
    if a.size and np.max(np.abs(a)) > MAX_COORDINATE:
        raise ValueError(f"{name} coordinates must have magnitude at most {MAX_COORDINATE:g}")
    return a


def check_curve_vertices(vertices) -> np.ndarray:
    """Control polygon as a float (n, d) array; ``ValueError`` unless ``n >= 4``, ``d`` in {2, 3}, finite."""
    v = _array("vertices", vertices)
    if v.ndim != 2 or v.shape[1] not in (2, 3):
        raise ValueError(f"curve vertices must have shape (n, 2) or (n, 3), got {v.shape}")
    if v.shape[0] < 4:
        raise ValueError(f"a Beta2-spline curve needs at least 4 control vertices, got {v.shape[0]}")
    return v


def check_spline_vertices(vertices, closed: bool = False) -> np.ndarray:
    """Vertices of a curve for :func:`render_spline` as a float (n, d) array.

    ``d`` in {1, 2, 3} (``d = 1``: a functional spline, drawn as its graph), finite,
    at most :data:`MAX_COORDINATE` in magnitude; ``n >= 4`` for an open curve, or with
    ``closed`` the ``m >= 3`` distinct cyclic points of a closed one.

    Raises:
        ValueError: naming the rule broken.
    """
    v = _array("vertices", vertices)
    if v.ndim != 2 or v.shape[1] not in (1, 2, 3):
        raise ValueError(f"curve vertices must have shape (n, 1), (n, 2) or (n, 3), got {v.shape}")
    least = 3 if closed else 4
    if v.shape[0] < least:
        kind = "closed curve needs at least 3 cyclic points" if closed else "curve needs at least 4 control vertices"
        raise ValueError(f"a {kind}, got {v.shape[0]}")
    return v


def check_surface_vertices(vertices) -> np.ndarray:
    """Control graph as a float (n, m, 3) array; ``ValueError`` unless ``n, m >= 4`` and finite."""
    v = _array("vertices", vertices)
    if v.ndim != 3 or v.shape[2] != 3:
        raise ValueError(f"surface vertices must have shape (n, m, 3), got {v.shape}")
    if v.shape[0] < 4 or v.shape[1] < 4:
        raise ValueError(f"a Beta2-spline surface needs at least 4 x 4 control vertices, got {v.shape[0]} x {v.shape[1]}")
    return v


def _check_limits(max_depth, max_pieces) -> tuple[int, int]:
    if isinstance(max_depth, bool) or not isinstance(max_depth, numbers.Integral) or not 0 <= max_depth <= 48:
        raise ValueError(f"max_depth must be an integer in [0, 48], got {max_depth!r}")
    if isinstance(max_pieces, bool) or not isinstance(max_pieces, numbers.Integral) or max_pieces < 1:
        raise ValueError(f"max_pieces must be a positive integer, got {max_pieces!r}")
    return int(max_depth), int(max_pieces)


# ----------------------------------------------------------------------------- flatness tests


def _norm(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(x * x, axis=-1))


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from ``p`` to the segment ``[a, b]`` (a point when ``a == b``), batched."""
    ab = b - a
    den = np.sum(ab * ab, axis=-1)
    safe = np.where(den > 0, den, 1.0)
    s = np.where(den > 0, np.clip(np.sum((p - a) * ab, axis=-1) / safe, 0.0, 1.0), 0.0)
    return _norm(p - (a + s[..., None] * ab))


def chord_flatness(w: np.ndarray) -> np.ndarray:
    """BD85 Figure 7 with the chord segment: ``max_{i=1,2} dist(w_i, [w_0, w_3])``.

    Args:
        w: (..., 4, d) Bezier polygons.

    Returns:
        (...,) bound on the Hausdorff distance between each curve and its chord.
    """
    return np.maximum(_segment_distance(w[..., 1, :], w[..., 0, :], w[..., 3, :]),
                      _segment_distance(w[..., 2, :], w[..., 0, :], w[..., 3, :]))


def line_flatness(w: np.ndarray) -> np.ndarray:
    """Perpendicular distance of ``w_1, w_2`` to the infinite line through ``w_0, w_3``.

    The literal reading of Figure 7; **not** a sound bound (collinear polygons
    that overshoot the chord score 0). Kept for comparison and tests.
    """
    a, b = w[..., 0, :], w[..., 3, :]
    ab = b - a
    den = np.sum(ab * ab, axis=-1)
    safe = np.where(den > 0, den, 1.0)

    def dist(p):
        s = np.where(den > 0, np.sum((p - a) * ab, axis=-1) / safe, 0.0)
        return _norm(p - (a + s[..., None] * ab))

    return np.maximum(dist(w[..., 1, :]), dist(w[..., 2, :]))


def parametric_flatness(w: np.ndarray) -> np.ndarray:
    """``max_{i=1,2} |w_i - ((3-i) w_0 + i w_3)/3|``: bounds ``|P(s) - ((1-s) w_0 + s w_3)|``."""
    a, b = w[..., 0, :], w[..., 3, :]
    return np.maximum(_norm(w[..., 1, :] - (2 * a + b) / 3), _norm(w[..., 2, :] - (a + 2 * b) / 3))


def plane_flatness(w: np.ndarray) -> np.ndarray:
    """BD85 Figure 8: largest distance of the graph's vertices to the plane through
    ``W00, W30, W03``; ``inf`` where those corners are collinear (plane undefined).

    Not sound as an approximation criterion (see the module docstring); kept for
    comparison and tests.

    Args:
        w: (..., 4, 4, 3) Bezier graphs.
    """
    o = w[..., 0, 0, :]
    n = np.cross(w[..., 3, 0, :] - o, w[..., 0, 3, :] - o)
    size = _norm(n)
    safe = np.where(size > 0, size, 1.0)
    dist = np.abs(np.einsum("...ijx,...x->...ij", w - o[..., None, None, :], n)) / safe[..., None, None]
    return np.where(size > 0, dist.max(axis=(-1, -2)), np.inf)


def _project(h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points ``R_i`` and weights ``w_i`` of homogeneous control points ``(..., N + 1, D + 1)``."""
    weight = h[..., -1]
    safe = np.where(weight > 0, weight, 1.0)  # pieces with a weight <= 0 score inf anyway
    return h[..., :-1] / safe[..., None], weight


def rational_chord_flatness(h: np.ndarray) -> np.ndarray:
    """``max_{0<i<N} dist(R_i, [R_0, R_N])`` of rational Bezier curves (``inf`` if a weight is ``<= 0``).

    Args:
        h: (..., N + 1, D + 1) homogeneous control points ``(w_i R_i, w_i)``, ``N >= 2``.

    Returns:
        (...,) bound on the Hausdorff distance between each curve and its chord
        (module docstring: the curve lies in the hull of the ``R_i`` when all ``w_i > 0``).
    """
    r, weight = _project(h)
    dist = _segment_distance(r[..., 1:-1, :], r[..., :1, :], r[..., -1:, :]).max(axis=-1)
    return np.where(np.all(weight > 0, axis=-1), dist, np.inf)


def rational_parametric_flatness(h: np.ndarray) -> np.ndarray:
    """``max_k |e_k| / min_i w_i`` (module docstring): bounds ``|Q(s) - ((1-s) R_0 + s R_N)|``.

    Args:
        h: (..., N + 1, D + 1) homogeneous control points ``(w_i R_i, w_i)``.

    Returns:
        (...,) bound at corresponding parameters; ``inf`` where a weight is ``<= 0``.
    """
    r, weight = _project(h)
    n = r.shape[-2] - 1
    k = np.arange(n + 1, dtype=np.float64)
    e = np.zeros(r.shape[:-2] + (n + 2, r.shape[-1]))
    e[..., :-1, :] += ((n + 1 - k) / (n + 1))[:, None] * weight[..., None] * (r - r[..., :1, :])
    e[..., 1:, :] += ((k + 1) / (n + 1))[:, None] * weight[..., None] * (r - r[..., -1:, :])
    bound = _norm(e).max(axis=-1) / np.where(weight.min(axis=-1) > 0, weight.min(axis=-1), 1.0)
    return np.where(np.all(weight > 0, axis=-1), bound, np.inf)


_THIRDS = np.arange(4) / 3.0
_HALF = np.array([1.0, 3.0, 3.0, 1.0]) / 8.0  # Bernstein values at 1/2


def surface_certificate(w: np.ndarray, center: str = "surface") -> dict[str, np.ndarray]:
    """The terms of the surface bound (module docstring) for Bezier graphs ``w`` (..., 4, 4, 3).

    Returns:
        dict with ``bound`` (``delta_B + |d|/16 + max(r_c, delta_E)``), ``delta_B``,
        ``twist`` (``|d|``), ``delta_E``, ``r_c``, ``delta_u``, ``delta_v`` and the
        centre points ``centre`` (..., 3).
    """
    c00, c30, c03, c33 = w[..., 0, 0, :], w[..., 3, 0, :], w[..., 0, 3, :], w[..., 3, 3, :]
    s = _THIRDS[:, None, None]
    t = _THIRDS[None, :, None]
    e = (..., None, None, slice(None))
    bil = (1 - s) * (1 - t) * c00[e] + s * (1 - t) * c30[e] + (1 - s) * t * c03[e] + s * t * c33[e]
    dev = _norm(w - bil)
    delta_b = dev.max(axis=(-1, -2))
    delta_e = np.max(np.stack([dev[..., 0, :], dev[..., 3, :], dev[..., :, 0], dev[..., :, 3]]), axis=(0, -1))
    twist = _norm(c00 - c30 - c03 + c33)
    # u-curves: columns w[:, j]; v-curves: rows w[i, :]
    lin_u = (1 - s) * w[..., 0:1, :, :] + s * w[..., 3:4, :, :]
    lin_v = (1 - t) * w[..., :, 0:1, :] + t * w[..., :, 3:4, :]
    delta_u = _norm(w - lin_u).max(axis=(-1, -2))
    delta_v = _norm(w - lin_v).max(axis=(-1, -2))
    average = 0.25 * (c00 + c30 + c03 + c33)
    if center == "surface":
        centre = np.einsum("i,j,...ijx->...x", _HALF, _HALF, w)
    elif center == "average":
        centre = average
    else:
        raise ValueError(f"center must be one of {CENTERS}, got {center!r}")
    r_c = _norm(centre - average)
    bound = delta_b + twist / 16 + np.maximum(r_c, delta_e)
    return dict(bound=bound, delta_B=delta_b, twist=twist, delta_E=delta_e, r_c=r_c,
                delta_u=delta_u, delta_v=delta_v, centre=centre)


# ----------------------------------------------------------------------------- curves


@dataclass(frozen=True)
class Polyline:
    """Piecewise-linear approximation of a Beta-spline curve.

    Attributes:
        points: (N, d) vertices, each the curve point at ``params`` (shared joints once);
            for a graph the points ``(t, y(t))`` (``d = 2``); for a closed curve the last
            point is the first.
        params: (N,) increasing global parameters from 0 to the curve's number of segments.
        bounds: (N - 1,) certified bound for each piece (``<= eps``).
        beta2, eps, flatness: the inputs (``beta2`` is ``None`` for a continuously-shaped curve).
        beta1: bias of a uniformly-shaped curve (1 for the Beta2-spline of
            :func:`render_curve`; ``None`` for a continuously-shaped curve).
        kind: ``"uniform"`` (one ``beta1, beta2``) or ``"continuous"`` (BB83 §5).
        closed: the curve is closed (:func:`betaverify.numeric.closed_curve`).
        graph: the curve is the graph ``(t, y(t))`` of a functional (1-D) spline.
    """

    points: np.ndarray
    params: np.ndarray
    bounds: np.ndarray
    beta2: float | None
    eps: float
    flatness: str
    beta1: float | None = 1.0
    kind: str = "uniform"
    closed: bool = False
    graph: bool = False

    @property
    def segments(self) -> int:
        """Number of line segments."""
        return len(self.points) - 1

    @property
    def max_bound(self) -> float:
        """Largest certified piece bound."""
        return float(self.bounds.max())


@dataclass(frozen=True)
class BezierPieces:
    """The flat pieces of an adaptive subdivision, in parameter order.

    Attributes:
        ends: (L, 2, D) first and last control point of each piece (homogeneous
            ``(w R, w)`` for rational pieces): the curve's points at the piece's ends.
        lo, width: (L,) int64 start and width of each piece's parameter interval in
            units of ``1 / scale``; the pieces tile ``[0, segments]``.
        bounds: (L,) flatness bound of each piece (``<= eps``).
        scale: ``2 ** max_depth``; segment ``k`` is ``[k scale, (k + 1) scale]``.
    """

    ends: np.ndarray
    lo: np.ndarray
    width: np.ndarray
    bounds: np.ndarray
    scale: int

    @property
    def params(self) -> np.ndarray:
        """(L + 1,) global parameters of the pieces' ends (exact dyadic rationals)."""
        return np.concatenate([self.lo, self.lo[-1:] + self.width[-1:]]).astype(np.float64) / self.scale


def _limit_error(what: str, eps: float, detail: str) -> SubdivisionLimitError:
    return SubdivisionLimitError(
        f"subdivision of the {what} {detail} before every piece was flat within eps={eps:g}; "
        "raise that limit, or choose a larger eps if it is below float64 resolution at this coordinate scale"
    )


def _subdivide(w, lo, width, eps, test, split, max_depth, max_pieces, count=0):
    """Split pieces at parameter 1/2 until ``test(w) <= eps``; returns ``(ends, lo, width, bound)``
    of the flat pieces, unordered. ``width == 1`` is the depth cap; ``count`` pieces exist already."""
    done_w, done_lo, done_width, done_bound = [], [], [], []
    while True:
        bound = test(w)
        ok = bound <= eps
        done_w.append(w[ok][:, [0, -1]])  # only the ends: a rational piece has 19 control points
        done_lo.append(lo[ok])
        done_width.append(width[ok])
        done_bound.append(bound[ok])
        count += int(ok.sum())
        keep = ~ok
        w, lo, width = w[keep], lo[keep], width[keep]
        if not len(w):
            break
        if np.any(width == 1):
            raise _limit_error("curve", eps, f"reached max_depth={max_depth} with {len(w)} pieces left")
        if count + 2 * len(w) > max_pieces:
            raise _limit_error("curve", eps, f"would exceed max_pieces={max_pieces}")
        left, right = split(w, axis=1)
        half = width // 2
        w = np.concatenate([left, right])
        lo = np.concatenate([lo, lo + half])
        width = np.concatenate([half, half])
    return tuple(np.concatenate(x) for x in (done_w, done_lo, done_width, done_bound))


def _ordered(ends, lo, width, bound, scale) -> BezierPieces:
    order = np.argsort(lo, kind="stable")
    ends, lo, width, bound = ends[order], lo[order], width[order], bound[order]
    assert np.array_equal(lo[1:], lo[:-1] + width[:-1]), "pieces must tile the parameter domain"
    return BezierPieces(ends=ends, lo=lo, width=width, bounds=bound, scale=scale)


def _descend(root: np.ndarray, lo: int, width: int, scale: int, split) -> np.ndarray:
    """The control points of the piece ``[lo, lo + width]`` (units ``1 / scale``), split again
    from its segment's ``root[lo // scale]`` by the same halvings, so bit-identical."""
    w = root[lo // scale][None]
    offset, size = lo % scale, scale
    while size > width:
        size //= 2
        left, right = split(w, axis=1)
        w, offset = (right, offset - size) if offset >= size else (left, offset)
    return w[0]


def _curve_test(flatness: str, rational: bool):
    if flatness not in CURVE_FLATNESS:
        raise ValueError(f"flatness must be one of {CURVE_FLATNESS}, got {flatness!r}")
    if rational:
        return rational_chord_flatness if flatness == "chord" else rational_parametric_flatness
    return chord_flatness if flatness == "chord" else parametric_flatness


def subdivide_bezier(pieces, eps, *, flatness: str = "chord", rational: bool = False, max_depth: int = 40,
                     max_pieces: int = 1_000_000) -> BezierPieces:
    """Certified adaptive subdivision of Bezier curves, one per unit parameter interval.

    Piece ``k`` of ``pieces`` is the curve on global parameters ``[k, k + 1]``; every
    piece is split at parameter 1/2 (de Casteljau) until its flatness bound
    (module docstring) is at most ``eps``.

    Args:
        pieces: (s, 4, d) cubic Bezier polygons, or with ``rational`` (s, N + 1, d + 1)
            homogeneous control points ``(w_i R_i, w_i)`` of rational Bezier curves.
        eps: tolerance, finite and ``> 0``.
        flatness: ``"chord"`` (Hausdorff distance to the chord) or ``"parametric"``
            (distance at corresponding parameters).
        rational: the pieces are rational (a piece with a weight ``<= 0`` is split
            until its weights are positive, the hull property's condition).
        max_depth: subdivision depth cap per piece.
        max_pieces: cap on the number of pieces.

    Returns:
        :class:`BezierPieces`, each within ``bounds <= eps`` of its chord.

    Raises:
        ValueError: bad input; :class:`SubdivisionLimitError` when a cap is hit.
    """
    e = check_eps(eps)
    max_depth, max_pieces = _check_limits(max_depth, max_pieces)
    test = _curve_test(flatness, rational)
    w = _array("pieces", pieces)
    if w.ndim != 3 or w.shape[0] < 1 or (w.shape[1] < 3 if rational else w.shape[1] != 4):
        want = "(s, N + 1, D) with N >= 2" if rational else "(s, 4, d)"
        raise ValueError(f"pieces must have shape {want}, got {w.shape}")
    return _first_pieces(w, e, test, split_half_homogeneous if rational else split_half, max_depth, max_pieces)


def _first_pieces(w, eps, test, split, max_depth, max_pieces) -> BezierPieces:
    """:func:`_subdivide` of one piece per unit parameter interval, ordered."""
    scale = 1 << max_depth
    lo = np.arange(w.shape[0], dtype=np.int64) * scale
    width = np.full(w.shape[0], scale, dtype=np.int64)
    return _ordered(*_subdivide(w, lo, width, eps, test, split, max_depth, max_pieces), scale)


def render_curve(vertices, beta2, eps, *, flatness: str = "chord", max_depth: int = 40,
                 max_pieces: int = 1_000_000) -> Polyline:
    """Adaptive subdivision of a Beta2-spline curve into a polyline within ``eps``.

    Args:
        vertices: (n, d) control polygon, ``n >= 4``, ``d`` in {2, 3}.
        beta2: tension, finite and ``>= 0``.
        eps: tolerance, finite and ``> 0``.
        flatness: ``"chord"`` (Hausdorff bound, BD85 Figure 7) or ``"parametric"``
            (bound at corresponding parameters).
        max_depth: subdivision depth cap per segment.
        max_pieces: cap on the number of pieces alive at once.

    Returns:
        :class:`Polyline`; the Hausdorff distance between each curve piece and its
        chord is at most ``eps`` (for ``"parametric"`` also at corresponding parameters).
        Its vertices are the Bezier pieces' end points.

    Raises:
        ValueError: bad input; :class:`SubdivisionLimitError` when a cap is hit.
    """
    v = check_curve_vertices(vertices)
    b = check_beta2(beta2)
    e = check_eps(eps)
    max_depth, max_pieces = _check_limits(max_depth, max_pieces)
    test = _curve_test(flatness, False)
    pieces = _first_pieces(curve_to_bezier(v, b), e, test, split_half, max_depth, max_pieces)
    ends = pieces.ends
    points = np.concatenate([ends[:, 0], ends[-1:, 1]])
    return Polyline(points=points, params=pieces.params, bounds=pieces.bounds, beta2=b, eps=e, flatness=flatness)


def render_spline(curve, eps, *, flatness: str = "chord", max_depth: int = 40,
                  max_pieces: int = 1_000_000) -> Polyline:
    """Adaptive subdivision of a Beta-spline of :mod:`betaverify.numeric` into a polyline within ``eps``.

    A :class:`~betaverify.numeric.UniformBetaSpline` (any ``beta1 > 0``, cubic segments)
    is subdivided in Bezier form, a :class:`~betaverify.numeric.ContinuousBetaSpline`
    (E26 shape interpolation, rational segments) in rational Bezier form; both
    certified by the convex-hull bounds of the module docstring. Open and closed
    curves (:func:`~betaverify.numeric.closed_curve`); a 1-D spline ``y(t)`` is drawn as
    its graph ``(t, y(t))``.

    Args:
        curve: the curve; vertices ``(n, d)``, ``d`` in {1, 2, 3}, tension ``>= 0`` at
            every joint (``beta2``, or every ``alpha2``).
        eps: tolerance, finite and ``> 0`` (a distance in the vertices' units).
        flatness: ``"chord"`` (Hausdorff bound) or ``"parametric"`` (bound at
            corresponding parameters).
        max_depth: subdivision depth cap per segment.
        max_pieces: cap on the number of pieces.

    Returns:
        :class:`Polyline` whose vertices are ``curve(params)`` (evaluated by the curve
        itself; ``(t, y(t))`` for a graph; the last equal to the first when closed), each
        piece certified within its bound ``<= eps``: the flatness bound of the piece plus
        the distance between the evaluated points and its Bezier end points.

    Raises:
        ValueError: a curve of another kind, bad vertices, negative tension, bad ``eps``,
            ``flatness`` or limits; :class:`SubdivisionLimitError` when a cap is hit.
    """
    from betaverify.numeric import ContinuousBetaSpline, UniformBetaSpline

    if isinstance(curve, UniformBetaSpline):
        kind = "uniform"
    elif isinstance(curve, ContinuousBetaSpline):
        kind = "continuous"
    else:
        raise ValueError("render_spline draws a UniformBetaSpline or a ContinuousBetaSpline, "
                         f"got {type(curve).__name__}")
    check_spline_vertices(np.asarray(curve.vertices))
    e = check_eps(eps)
    max_depth, max_pieces = _check_limits(max_depth, max_pieces)
    rational = kind == "continuous"
    test = _curve_test(flatness, rational)
    graph = curve.dim == 1
    if rational:
        tension = np.asarray(curve.alpha2)
        if np.any(tension < 0):
            j = int(np.argmax(tension < 0))
            raise ValueError(f"alpha2 must be >= 0 at every joint (nonnegative tension, as for beta2); "
                             f"joint {j} has {float(tension[j])!r}")
        beta1 = beta2 = None
        w = continuous_to_rational_bezier(curve, graph=graph)
        split = split_half_homogeneous
    else:
        beta1, beta2 = check_beta1(float(curve.beta1)), check_beta2(float(curve.beta2))
        w = power_to_bezier(np.asarray(curve.power_coefficients()), graph=graph)
        split = split_half

    pieces = _first_pieces(w, e, test, split, max_depth, max_pieces)
    while True:
        params = pieces.params
        values = np.array(curve(params), dtype=np.float64)  # a writable copy
        points = np.concatenate([params[:, None], values], axis=1) if graph else values
        if curve.closed:
            points[-1] = points[0]
        first, last = pieces.ends[:, 0], pieces.ends[:, 1]
        if rational:
            first, last = first[:, :-1] / first[:, -1:], last[:, :-1] / last[:, -1:]
        bounds = pieces.bounds + np.maximum(_norm(first - points[:-1]), _norm(last - points[1:]))
        bad = bounds > e
        if not bad.any():
            break
        # Rare (a flatness bound within rounding of eps): split those pieces further,
        # their control points recomputed from their segments by the same halvings.
        if np.any(pieces.width[bad] == 1):
            raise _limit_error("curve", e, f"reached max_depth={max_depth} with {int(bad.sum())} pieces left")
        redo = np.stack([_descend(w, int(a), int(b), pieces.scale, split)
                         for a, b in zip(pieces.lo[bad], pieces.width[bad])])
        left, right = split(redo, axis=1)
        lo, half = pieces.lo[bad], pieces.width[bad] // 2
        good = ~bad
        more = _subdivide(np.concatenate([left, right]), np.concatenate([lo, lo + half]), np.concatenate([half, half]),
                          e, test, split, max_depth, max_pieces, count=int(good.sum()))
        kept = (pieces.ends[good], pieces.lo[good], pieces.width[good], pieces.bounds[good])
        pieces = _ordered(*(np.concatenate([a, b]) for a, b in zip(kept, more)), pieces.scale)
    return Polyline(points=points, params=params, bounds=bounds, beta2=beta2, eps=e, flatness=flatness, beta1=beta1,
                    kind=kind, closed=bool(curve.closed), graph=graph)


# ----------------------------------------------------------------------------- surfaces


@dataclass(frozen=True)
class Mesh:
    """Conforming triangle mesh approximating a Beta2-spline surface.

    Attributes:
        vertices: (N, 3) positions; corners and T-vertices are surface points, and so are
            the piece centres when ``center == "surface"``.
        params: (N, 2) global parameters ``(u, v)`` of each vertex.
        triangles: (T, 3) vertex indices, counter-clockwise in ``(u, v)``.
        pieces: (L, 4) parameter rectangles ``(u0, u1, v0, v1)`` of the flat pieces.
        piece_of_triangle: (T,) the piece each triangle belongs to.
        bounds: (L,) certified bound of each piece (``<= eps``).
        beta2, eps, center: the inputs.
    """

    vertices: np.ndarray
    params: np.ndarray
    triangles: np.ndarray
    pieces: np.ndarray
    piece_of_triangle: np.ndarray
    bounds: np.ndarray
    beta2: float
    eps: float
    center: str

    @property
    def max_bound(self) -> float:
        """Largest certified piece bound."""
        return float(self.bounds.max())


def render_surface(vertices, beta2, eps, *, center: str = "surface", max_depth: int = 40,
                   max_pieces: int = 200_000) -> Mesh:
    """Adaptive subdivision of a Beta2-spline surface into a conforming triangle mesh within ``eps``.

    Args:
        vertices: (n, m, 3) control graph, ``n, m >= 4``, first index along ``u``.
        beta2: tension, finite and ``>= 0``.
        eps: tolerance, finite and ``> 0``.
        center: ``"surface"`` (centre vertex ``S(1/2, 1/2)`` of each piece) or
            ``"average"`` (the paper's averaged corner point).
        max_depth: subdivision depth cap per direction.
        max_pieces: cap on the number of pieces alive at once.

    Returns:
        :class:`Mesh` with ``|S(u, v) - M(u, v)| <= eps`` at corresponding parameters.

    Raises:
        ValueError: bad input; :class:`SubdivisionLimitError` when a cap is hit.
    """
    g = check_surface_vertices(vertices)
    b = check_beta2(beta2)
    e = check_eps(eps)
    max_depth, max_pieces = _check_limits(max_depth, max_pieces)
    if center not in CENTERS:
        raise ValueError(f"center must be one of {CENTERS}, got {center!r}")

    scale = 1 << (max_depth + 1)
    graphs = surface_to_bezier(g, b)
    n_u, n_v = graphs.shape[:2]
    w = graphs.reshape(-1, 4, 4, 3)
    ii, jj = np.meshgrid(np.arange(n_u, dtype=np.int64), np.arange(n_v, dtype=np.int64), indexing="ij")
    a0, b0 = ii.ravel() * scale, jj.ravel() * scale
    du = np.zeros(len(w), dtype=np.int64)  # depth along u
    dv = np.zeros(len(w), dtype=np.int64)
    done = defaultdict(list)
    count = 0
    while len(w):
        cert = surface_certificate(w, center)
        ok = cert["bound"] <= e
        for key, val in (("w", w), ("a0", a0), ("b0", b0), ("du", du), ("dv", dv),
                         ("bound", cert["bound"]), ("centre", cert["centre"])):
            done[key].append(val[ok])
        count += int(ok.sum())
        keep = ~ok
        w, a0, b0, du, dv = w[keep], a0[keep], b0[keep], du[keep], dv[keep]
        if not len(w):
            break
        if count + 2 * len(w) > max_pieces:
            raise _limit_error("surface", e, f"would exceed max_pieces={max_pieces}")
        su, sv = cert["delta_u"][keep], cert["delta_v"][keep]
        flat_u, flat_v = su <= e / 8, sv <= e / 8
        along_u = np.where(flat_u & flat_v, du <= dv, np.where(flat_u != flat_v, ~flat_u, su >= sv))
        along_u = np.where(du >= max_depth, False, np.where(dv >= max_depth, True, along_u))
        if np.any((du >= max_depth) & (dv >= max_depth)):
            raise _limit_error("surface", e, f"reached max_depth={max_depth} in both directions")
        cross = ~along_u
        lu, ru = split_half(w[along_u], axis=1)
        lv, rv = split_half(w[cross], axis=2)
        half_u = scale >> (du[along_u] + 1)
        half_v = scale >> (dv[cross] + 1)
        w = np.concatenate([lu, ru, lv, rv])
        a0 = np.concatenate([a0[along_u], a0[along_u] + half_u, a0[cross], a0[cross]])
        b0 = np.concatenate([b0[along_u], b0[along_u], b0[cross], b0[cross] + half_v])
        du = np.concatenate([du[along_u] + 1, du[along_u] + 1, du[cross], du[cross]])
        dv = np.concatenate([dv[along_u], dv[along_u], dv[cross] + 1, dv[cross] + 1])

    leaves = {k: np.concatenate(v) for k, v in done.items()}
    size = float(np.linalg.norm(np.ptp(g.reshape(-1, 3), axis=0)))
    closed = tuple(bool(np.max(np.abs(np.take(g, [-3, -2, -1], axis) - np.take(g, [0, 1, 2], axis)))
                        <= WELD_TOLERANCE * size) for axis in (0, 1))
    return _build_mesh(leaves, scale, b, e, center, closed)


def _build_mesh(leaves: dict[str, np.ndarray], scale: int, beta2: float, eps: float, center: str,
                closed: tuple[bool, bool] = (False, False)) -> Mesh:
    """Shared-vertex fan triangulation of the flat pieces (see "Cracks" in the module docstring);
    ``closed`` says which of ``u``, ``v`` closes up, its two parameter ends one seam."""
    a0 = leaves["a0"].tolist()
    b0 = leaves["b0"].tolist()
    a1 = (leaves["a0"] + (scale >> leaves["du"])).tolist()
    b1 = (leaves["b0"] + (scale >> leaves["dv"])).tolist()
    order = sorted(range(len(a0)), key=lambda k: (a0[k], b0[k]))
    w = leaves["w"]

    index: dict[tuple[int, int], int] = {}
    positions: list[np.ndarray] = []
    keys: list[tuple[int, int]] = []

    def register(key, point):
        if key not in index:
            index[key] = len(positions)
            positions.append(point)
            keys.append(key)

    for k in order:
        register((a0[k], b0[k]), w[k, 0, 0])
        register((a1[k], b0[k]), w[k, 3, 0])
        register((a1[k], b1[k]), w[k, 3, 3])
        register((a0[k], b1[k]), w[k, 0, 3])
    # After all corners, so that a mesh whose seams already conform is unchanged.
    top = (max(a1), max(b1))
    for axis in (0, 1):
        if closed[axis]:
            _seam_vertices(axis, top[axis], (a0, a1, b0, b1), w, index, register)
    by_v: dict[int, list[int]] = defaultdict(list)
    by_u: dict[int, list[int]] = defaultdict(list)
    for ua, vb in keys:
        by_v[vb].append(ua)
        by_u[ua].append(vb)
    for lst in (*by_v.values(), *by_u.values()):
        lst.sort()

    triangles, owner, centre_keys, pieces, bounds = [], [], [], [], []
    for piece, k in enumerate(order):
        row_b0, row_b1, col_a0, col_a1 = by_v[b0[k]], by_v[b1[k]], by_u[a0[k]], by_u[a1[k]]
        ring = [(ua, b0[k]) for ua in row_b0[bisect_left(row_b0, a0[k]):bisect_left(row_b0, a1[k])]]
        ring += [(a1[k], vb) for vb in col_a1[bisect_left(col_a1, b0[k]):bisect_left(col_a1, b1[k])]]
        ring += [(ua, b1[k]) for ua in reversed(row_b1[bisect_right(row_b1, a0[k]):bisect_right(row_b1, a1[k])])]
        ring += [(a0[k], vb) for vb in reversed(col_a0[bisect_right(col_a0, b0[k]):bisect_right(col_a0, b1[k])])]
        c = len(positions)
        positions.append(leaves["centre"][k])
        centre_keys.append(((a0[k] + a1[k]) / 2, (b0[k] + b1[k]) / 2))
        ids = [index[p] for p in ring]
        for p, q in zip(ids, ids[1:] + ids[:1]):
            triangles.append((p, q, c))
            owner.append(piece)
        pieces.append((a0[k], a1[k], b0[k], b1[k]))
        bounds.append(leaves["bound"][k])

    params = np.array([*keys, *centre_keys], dtype=np.float64) / scale
    return Mesh(
        vertices=np.array(positions, dtype=np.float64).reshape(-1, 3),
        params=params.reshape(-1, 2),
        triangles=np.array(triangles, dtype=np.int64).reshape(-1, 3),
        pieces=np.array(pieces, dtype=np.float64).reshape(-1, 4) / scale,
        piece_of_triangle=np.array(owner, dtype=np.int64),
        bounds=np.array(bounds, dtype=np.float64),
        beta2=beta2,
        eps=eps,
        center=center,
    )


def _seam_vertices(axis, top, bounds, w, index, register) -> None:
    """Register, on each side of the seam ``param[axis] in {0, top}``, the piece corners of
    the other side that it lacks: the boundary curve (a cubic Bezier polygon) of the piece on
    this side containing the point, evaluated there (de Casteljau at a dyadic fraction)."""
    a0, a1, b0, b1 = bounds
    lo, hi = (a0, a1) if axis == 1 else (b0, b1)  # the piece's extent along the seam
    ends = (b0, b1) if axis == 1 else (a0, a1)
    along = {end: {key[1 - axis] for key in index if key[axis] == end} for end in (0, top)}
    for end, other, row in ((0, top, 0), (top, 0, 3)):
        sides = sorted((lo[k], hi[k], k) for k in range(len(lo)) if ends[row // 3][k] == end)
        starts = [s[0] for s in sides]
        for t in sorted(along[other] - along[end]):
            start, stop, k = sides[bisect_right(starts, t) - 1]
            curve = w[k][:, row] if axis == 1 else w[k][row, :]
            s = (t - start) / (stop - start)
            pts = list(curve)
            while len(pts) > 1:
                pts = [(1 - s) * p + s * q for p, q in zip(pts[:-1], pts[1:])]
            register((t, end) if axis == 1 else (end, t), pts[0])
