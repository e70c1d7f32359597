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
parameter boundaries and are not welded.

Termination. Depth is capped (``max_depth`` per direction) and so is the number of
pieces; hitting a cap raises :class:`SubdivisionLimitError` (a ``ValueError``),
which in practice means ``eps`` is below what float64 can resolve at the
coordinates' scale.

Domain. ``beta2 >= 0`` is required: BD85 (after BB83) guarantees the convex-hull
property of the Beta2-spline for nonnegative tension. (The Bezier bounds above
would hold for any ``beta2 > -12``, where ``M(beta2)`` exists.)
"""

from __future__ import annotations

import math
import numbers
from bisect import bisect_left, bisect_right
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from .bezier import curve_to_bezier, split_half, surface_to_bezier

__all__ = [
    "Polyline",
    "Mesh",
    "SubdivisionLimitError",
    "chord_flatness",
    "line_flatness",
    "parametric_flatness",
    "plane_flatness",
    "surface_certificate",
    "render_curve",
    "render_surface",
    "check_beta2",
    "check_eps",
    "check_curve_vertices",
    "check_surface_vertices",
]

#: Largest accepted coordinate magnitude: squared distances must not overflow.
MAX_COORDINATE = 1e150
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
    """Piecewise-linear approximation of a Beta2-spline curve.

    Attributes:
        points: (N, d) vertices, each the curve point at ``params`` (shared joints once).
        params: (N,) increasing global parameters in ``[0, n - 3]``.
        bounds: (N - 1,) certified bound for each piece (``<= eps``).
        beta2, eps, flatness: the inputs.
    """

    points: np.ndarray
    params: np.ndarray
    bounds: np.ndarray
    beta2: float
    eps: float
    flatness: str

    @property
    def segments(self) -> int:
        """Number of line segments."""
        return len(self.points) - 1

    @property
    def max_bound(self) -> float:
        """Largest certified piece bound."""
        return float(self.bounds.max())


def _limit_error(what: str, eps: float, detail: str) -> SubdivisionLimitError:
    return SubdivisionLimitError(
        f"subdivision of the {what} {detail} before every piece was flat within eps={eps:g}; "
        "raise that limit, or choose a larger eps if it is below float64 resolution at this coordinate scale"
    )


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

    Raises:
        ValueError: bad input; :class:`SubdivisionLimitError` when a cap is hit.
    """
    v = check_curve_vertices(vertices)
    b = check_beta2(beta2)
    e = check_eps(eps)
    max_depth, max_pieces = _check_limits(max_depth, max_pieces)
    if flatness not in CURVE_FLATNESS:
        raise ValueError(f"flatness must be one of {CURVE_FLATNESS}, got {flatness!r}")
    test = chord_flatness if flatness == "chord" else parametric_flatness

    scale = 1 << max_depth
    w = curve_to_bezier(v, b)
    lo = np.arange(w.shape[0], dtype=np.int64) * scale
    width = scale
    done_w, done_lo, done_width, done_bound = [], [], [], []
    count = 0
    for depth in range(max_depth + 1):
        bound = test(w)
        ok = bound <= e
        done_w.append(w[ok][:, [0, 3]])
        done_lo.append(lo[ok])
        done_width.append(np.full(int(ok.sum()), width, dtype=np.int64))
        done_bound.append(bound[ok])
        count += int(ok.sum())
        w, lo = w[~ok], lo[~ok]
        if not len(w):
            break
        if depth == max_depth:
            raise _limit_error("curve", e, f"reached max_depth={max_depth} with {len(w)} pieces left")
        if count + 2 * len(w) > max_pieces:
            raise _limit_error("curve", e, f"would exceed max_pieces={max_pieces}")
        left, right = split_half(w, axis=1)
        w = np.concatenate([left, right])
        lo = np.concatenate([lo, lo + width // 2])
        width //= 2

    ends = np.concatenate(done_w)
    lo = np.concatenate(done_lo)
    widths = np.concatenate(done_width)
    bounds = np.concatenate(done_bound)
    order = np.argsort(lo, kind="stable")
    ends, lo, widths, bounds = ends[order], lo[order], widths[order], bounds[order]
    assert np.array_equal(lo[1:], lo[:-1] + widths[:-1]), "pieces must tile the parameter domain"
    points = np.concatenate([ends[:, 0], ends[-1:, 1]])
    params = np.concatenate([lo, lo[-1:] + widths[-1:]]).astype(np.float64) / scale
    return Polyline(points=points, params=params, bounds=bounds, beta2=b, eps=e, flatness=flatness)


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
    return _build_mesh(leaves, scale, b, e, center)


def _build_mesh(leaves: dict[str, np.ndarray], scale: int, beta2: float, eps: float, center: str) -> Mesh:
    """Shared-vertex fan triangulation of the flat pieces (see "Cracks" in the module docstring)."""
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
