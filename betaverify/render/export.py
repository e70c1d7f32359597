"""Deterministic text export: curves as CSV / SVG, meshes as OBJ / PLY (ASCII).

Meshes are written welded (:func:`weld`): one vertex per point (seams and collapsed edges
glued), no degenerate faces, the parameters of each face corner kept as texture coordinates.

Numbers are written with ``repr(float)`` (shortest round-trip form), so equal
inputs give byte-identical files and the files read back to the same float64s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..files import write_atomic
from .subdivision import WELD_TOLERANCE, Mesh, Polyline

__all__ = ["curve_csv", "curve_svg", "curve_title", "mesh_obj", "mesh_ply", "weld", "write", "WeldedMesh",
           "CURVE_FORMATS", "SURFACE_FORMATS", "WELD_TOLERANCE"]

CURVE_FORMATS = (".csv", ".svg")
SURFACE_FORMATS = (".obj", ".ply")


def _f(x) -> str:
    return repr(float(x))


def curve_title(poly: Polyline) -> str:
    """What the polyline draws, for file headers: ``"Beta2-spline curve, beta2=B"`` for the
    open curves of :func:`~betaverify.render.render_curve` (as always), otherwise the
    kind, shape parameters, ``closed`` and ``graph (t, y(t))`` where they apply."""
    if poly.kind == "continuous":
        text = "continuously-shaped Beta-spline curve (BB83 E26)"
    elif poly.beta1 == 1.0:
        text = f"Beta2-spline curve, beta2={_f(poly.beta2)}"
    else:
        text = f"Beta-spline curve, beta1={_f(poly.beta1)}, beta2={_f(poly.beta2)}"
    if poly.closed:
        text = "closed " + text
    return text + (", graph (t, y(t))" if poly.graph else "")


def curve_csv(poly: Polyline) -> str:
    """``t,x,y[,z]`` header, then one row per polyline vertex (global parameter first).

    For a graph of a 1-D spline the columns are ``t, x, y`` with ``x = t``; for a closed
    curve the last row repeats the first point (at the parameter where the curve closes).
    """
    d = poly.points.shape[1]
    lines = [",".join(["t", "x", "y", "z"][: d + 1])]
    lines += [",".join([_f(t), *map(_f, p)]) for t, p in zip(poly.params, poly.points)]
    return "\n".join(lines) + "\n"


def curve_svg(poly: Polyline, control: np.ndarray | None = None, size: int = 640) -> str:
    """SVG drawing of a 2-D polyline (y up), optionally with its control polygon dashed.

    An open curve is a ``<polyline>``; a closed one a ``<path>`` through its distinct
    points ending with ``Z`` (closed up, with a line join where it closes, no gap).

    Raises:
        ValueError: for curves that are not 2-D.
    """
    if poly.points.shape[1] != 2:
        raise ValueError(f"SVG export needs a 2-D curve, this one is {poly.points.shape[1]}-D (use .csv)")
    flip = np.array([1.0, -1.0])  # SVG's y axis points down
    pts = poly.points * flip
    ctrl = None if control is None else np.asarray(control, float)[:, :2] * flip
    allpts = pts if ctrl is None else np.concatenate([pts, ctrl])
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    extent = float(max(hi[0] - lo[0], hi[1] - lo[1])) or 1.0
    pad = 0.05 * extent
    box = hi - lo + 2 * pad
    frame = np.maximum(box, extent * 0.1)  # a straight line still gets some height
    origin = lo - pad - 0.5 * (frame - box)  # centred in the frame
    # Drawn in pixels (the viewBox is the image's own size), so a plain stroke width is one in
    # pixels at any size of the data: vector-effect="non-scaling-stroke", which did that in data
    # units, is not drawn by librsvg. + 0.0 turns -0.0 into 0.0.
    scale = size / frame.max()
    pts = (pts - origin) * scale + 0.0
    ctrl = None if ctrl is None else (ctrl - origin) * scale + 0.0
    width, height = frame * scale

    def path(p):
        return " ".join(f"{_f(x)},{_f(y)}" for x, y in p)

    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{max(1, round(width))}" height="{max(1, round(height))}" '
        f'viewBox="0 0 {_f(width)} {_f(height)}">',
        f"<title>{curve_title(poly)}, eps={_f(poly.eps)}, {poly.segments} segments</title>",
    ]
    if ctrl is not None:
        out.append(f'<polyline fill="none" stroke="#888888" stroke-dasharray="4 3" stroke-width="1" '
                   f'points="{path(ctrl)}"/>')
    style = 'fill="none" stroke="#1f4e9c" stroke-width="1.5"'
    if poly.closed:
        # The last point is the first: Z draws the closing chord back to it.
        out.append(f'<path {style} d="M {path(pts[:1])} L {path(pts[1:-1])} Z"/>')
    else:
        out.append(f'<polyline {style} points="{path(pts)}"/>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


# ----------------------------------------------------------------------------- meshes

#: Rounds of "drop degenerate faces, split edges at T-vertices" (each round splits one edge of
#: a face; a face has three); a mesh that needs more keeps its remaining open edges.
_MAX_ROUNDS = 8


@dataclass(frozen=True)
class WeldedMesh:
    """A :class:`~betaverify.render.subdivision.Mesh` with coincident vertices merged, as
    :func:`mesh_obj` and :func:`mesh_ply` write it (built by :func:`weld`).

    Attributes:
        positions: (P, 3) distinct points, each one of the mesh's vertices (the first of the
            vertices merged into it), in the order of those first vertices.
        texcoords: (Q, 2) global parameters ``(u, v)``: the mesh's ``params``, then those of
            corners added where an edge was split at a T-vertex.
        faces: (F, 3) indices into ``positions``, oriented as the mesh's triangles
            (counter-clockwise in ``(u, v)``).
        face_texcoords: (F, 3) indices into ``texcoords``, corner by corner: a point on a
            seam keeps the parameters of each side.
        vertex_of: (N,) the position each mesh vertex was merged into.
        tolerance: the absolute weld distance (relative tolerance times the model size).
        shift: largest distance the mesh moved anywhere (a vertex to the point it was merged
            into, a T-vertex from the edge it was inserted on); at most ``tolerance`` unless
            points chain (``a`` near ``b`` near ``c``).
        dropped: degenerate faces dropped.
        splits: edges split at T-vertices.
    """

    positions: np.ndarray
    texcoords: np.ndarray
    faces: np.ndarray
    face_texcoords: np.ndarray
    vertex_of: np.ndarray
    tolerance: float
    shift: float
    dropped: int
    splits: int


def weld(mesh: Mesh, tolerance: float = WELD_TOLERANCE) -> WeldedMesh:
    """Merge the mesh's coincident vertices, drop the faces that collapse, close T-junctions.

    With ``size`` the diagonal of the vertices' bounding box and ``tol = tolerance * size``:

    1. *Weld.* Vertices are merged into the connected components of the graph "closer than
       ``tol``" (exact copies first, then neighbours on a grid of cells at least ``tol`` wide);
       each component becomes the position of its first vertex.
    2. *Drop.* A face is degenerate when two of its corners are one position or its vertices lie
       within ``tol`` of a line (height ``2 area / longest edge <= tol``); it is dropped. A
       collapsed edge (the goblet's foot, ``u = 0``, is one point) leaves the faces around it
       sharing their remaining edges.
    3. *Split.* An open edge ``(a, b)`` (its reverse ``(b, a)`` in no face) with a vertex of
       another open edge within ``tol`` of its interior is a T-junction (left by a dropped face
       ``(a, m, b)`` thinner than ``tol``; the seams of closed surfaces already conform, see
       "Cracks" in :mod:`betaverify.render.subdivision`): the face ``(a, b, c)`` becomes the
       fan ``(a, m_1, c), ..., (m_k, b, c)``, the parameters of the new corners interpolated
       linearly along ``(a, b)``.

    Steps 2 and 3 repeat until no edge is split (at most 8 rounds). The order of each face's corners is kept
    (splitting preserves it), so faces stay oriented as in the parameter domain; where two
    sides of a seam are glued with the same orientation every directed edge of the result
    appears once. Read at corresponding parameters (the corners' texcoords) each kept face
    moved by at most ``shift``: ``|S - W| <= mesh.max_bound + shift`` there; a dropped face
    is a segment or a point within ``tol``.

    Args:
        mesh: a mesh of :func:`~betaverify.render.render_surface`.
        tolerance: weld distance relative to the model size, ``0 <= tolerance <= 2**-20``
            (0: exact copies only).

    Returns:
        :class:`WeldedMesh`.

    Raises:
        ValueError: for a tolerance outside that range.
    """
    if not (isinstance(tolerance, (int, float, np.floating)) and 0 <= tolerance <= 2.0 ** -20):
        raise ValueError(f"weld tolerance must be a number in [0, 2**-20] (relative to the model size), "
                         f"got {tolerance!r}")
    vertices = np.asarray(mesh.vertices, dtype=np.float64).reshape(-1, 3)
    size = float(np.linalg.norm(np.ptp(vertices, axis=0))) if len(vertices) else 0.0
    tol = float(tolerance) * size
    vertex_of, first = _components(vertices, tol, size)
    positions = vertices[first]
    shift = float(np.max(np.linalg.norm(vertices - positions[vertex_of], axis=1), initial=0.0))
    faces = vertex_of[np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)]
    corners = np.asarray(mesh.triangles, dtype=np.int64).reshape(-1, 3)
    texcoords = np.asarray(mesh.params, dtype=np.float64).reshape(-1, 2)
    dropped = splits = 0
    for _ in range(_MAX_ROUNDS):
        keep = ~_degenerate(positions, faces, tol)
        dropped += int((~keep).sum())
        faces, corners = faces[keep], corners[keep]
        faces, corners, texcoords, count, moved = _split_t_junctions(positions, faces, corners, texcoords, tol)
        splits += count
        shift = max(shift, moved)
        if not count:
            break
    else:
        keep = ~_degenerate(positions, faces, tol)
        dropped += int((~keep).sum())
        faces, corners = faces[keep], corners[keep]
    return WeldedMesh(positions=positions, texcoords=texcoords, faces=faces, face_texcoords=corners,
                      vertex_of=vertex_of, tolerance=tol, shift=shift, dropped=dropped, splits=splits)


def _components(points: np.ndarray, tol: float, size: float) -> tuple[np.ndarray, np.ndarray]:
    """``(component of each point, first point of each component)``, components of "closer
    than ``tol``" numbered in the order of their first points."""
    n = len(points)
    if n == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    # Exact copies first: a grid cell holding k copies would cost k^2 distance tests.
    unique, inverse = np.unique(points, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    label = np.arange(len(unique))
    if tol > 0 and len(unique) > 1:
        # Cells at least tol wide, so points within tol are in the same or adjacent cells; at
        # most 2^20 + 3 of them per axis, so a cell's three indices pack into one int64.
        cell = max(tol, size * 2.0 ** -20)
        c = np.floor((unique - unique.min(axis=0)) / cell).astype(np.int64) + 1
        key = (c[:, 0] << 42) | (c[:, 1] << 21) | c[:, 2]
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        left, right = [], []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    target = key + ((dx << 42) + (dy << 21) + dz)
                    lo = np.searchsorted(sorted_key, target, side="left")
                    hi = np.searchsorted(sorted_key, target, side="right")
                    count = hi - lo
                    i = np.repeat(np.arange(len(unique)), count)
                    start = np.repeat(lo - np.cumsum(count) + count, count)
                    j = order[start + np.arange(len(i))]
                    near = (i < j) & (np.linalg.norm(unique[i] - unique[j], axis=1) <= tol)
                    left.append(i[near])
                    right.append(j[near])
        i, j = np.concatenate(left), np.concatenate(right)
        # Connected components: each point takes the smallest label among its pairs, then the
        # label of its label (pointer jumping), until no label changes. Labels only decrease and
        # stay within a component, so at the end each component has one label, its smallest point.
        while len(i):
            new = label.copy()
            low = np.minimum(label[i], label[j])
            np.minimum.at(new, i, low)
            np.minimum.at(new, j, low)
            new = new[new]
            if np.array_equal(new, label):
                break
            label = new
    component = label[inverse]
    first_of = np.full(n, n, dtype=np.int64)
    np.minimum.at(first_of, component, np.arange(n))
    roots = np.flatnonzero(first_of < n)
    roots = roots[np.argsort(first_of[roots], kind="stable")]
    rank = np.empty(n, dtype=np.int64)
    rank[roots] = np.arange(len(roots))
    return rank[component], first_of[roots]


def _degenerate(positions: np.ndarray, faces: np.ndarray, tol: float) -> np.ndarray:
    """Faces with a repeated position or with all corners within ``tol`` of a line."""
    if not len(faces):
        return np.zeros(0, dtype=bool)
    p = positions[faces]
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    longest = np.max(np.linalg.norm(np.stack([b - a, c - b, a - c], axis=1), axis=2), axis=1)
    twice_area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 2] == faces[:, 0])
    return repeated | (twice_area <= tol * longest)


def _split_t_junctions(positions, faces, corners, texcoords, tol):
    """One round of step 3 of :func:`weld`: ``(faces, corners, texcoords, edges split,
    largest distance of an inserted vertex from its edge)``."""
    n = len(positions)
    if not len(faces):
        return faces, corners, texcoords, 0, 0.0
    start, end = faces.reshape(-1), np.roll(faces, -1, axis=1).reshape(-1)
    codes = np.sort(start * n + end)
    reverse = end * n + start
    at = np.minimum(np.searchsorted(codes, reverse), len(codes) - 1)
    open_edge = codes[at] != reverse  # a sorted search: np.isin was 3x slower on 3e5 faces
    if not open_edge.any():
        return faces, corners, texcoords, 0, 0.0
    ends = np.unique(np.concatenate([start[open_edge], end[open_edge]]))
    by_x = ends[np.argsort(positions[ends, 0], kind="stable")]
    xs = positions[by_x, 0]
    chosen: dict[int, tuple[int, np.ndarray, np.ndarray]] = {}  # face -> (corner, vertices, fractions)
    moved = 0.0
    for edge in np.flatnonzero(open_edge):
        face, k = divmod(int(edge), 3)
        if face in chosen:
            continue  # one edge of a face per round; its other edges are split in the next
        a, b = positions[start[edge]], positions[end[edge]]
        lo = np.searchsorted(xs, min(a[0], b[0]) - tol, side="left")
        hi = np.searchsorted(xs, max(a[0], b[0]) + tol, side="right")
        m = by_x[lo:hi]
        m = m[(m != start[edge]) & (m != end[edge])]
        if not len(m):
            continue
        d = b - a
        q = positions[m]
        t = (q - a) @ d / (d @ d)
        off = np.linalg.norm(q - (a + t[:, None] * d), axis=1)
        inside = ((off <= tol) & (t > 0) & (t < 1) & (np.linalg.norm(q - a, axis=1) > tol)
                  & (np.linalg.norm(q - b, axis=1) > tol))
        if inside.any():
            order = np.argsort(t[inside], kind="stable")
            chosen[face] = (k, m[inside][order], t[inside][order])
            moved = max(moved, float(off[inside].max()))
    if not chosen:
        return faces, corners, texcoords, 0, 0.0
    new_faces, new_corners, new_tex = [], [], [texcoords]
    next_tex = len(texcoords)
    for face in range(len(faces)):
        if face not in chosen:
            new_faces.append(faces[face])
            new_corners.append(corners[face])
            continue
        k, m, t = chosen[face]
        ia, ib, ic = faces[face, k], faces[face, (k + 1) % 3], faces[face, (k + 2) % 3]
        ta, tb, tc = corners[face, k], corners[face, (k + 1) % 3], corners[face, (k + 2) % 3]
        # The new corners' parameters lie on the edge's parameter segment, so the face keeps
        # covering its own parameter triangle.
        new_tex.append(texcoords[ta] + t[:, None] * (texcoords[tb] - texcoords[ta]))
        chain = [ia, *m.tolist(), ib]
        tchain = [ta, *range(next_tex, next_tex + len(m)), tb]
        next_tex += len(m)
        for s in range(len(chain) - 1):
            new_faces.append(np.array([chain[s], chain[s + 1], ic]))
            new_corners.append(np.array([tchain[s], tchain[s + 1], tc]))
    return (np.array(new_faces, dtype=np.int64).reshape(-1, 3), np.array(new_corners, dtype=np.int64).reshape(-1, 3),
            np.concatenate(new_tex), len(chosen), moved)


def _weld_note(w: WeldedMesh) -> str:
    return (f"welded: points within {_f(w.tolerance)} merged, {w.dropped} degenerate triangles dropped, "
            f"{w.splits} edges split at T-vertices, largest move {_f(w.shift)}")


def mesh_obj(mesh: Mesh, tolerance: float = WELD_TOLERANCE) -> str:
    """Wavefront OBJ of the welded mesh (:func:`weld`): ``v`` positions, ``vt`` global
    parameters ``(u, v)``, 1-based ``f v/vt`` (a point on a seam is one ``v`` with a ``vt``
    for each side)."""
    w = weld(mesh, tolerance)
    lines = [f"# Beta2-spline surface, beta2={_f(mesh.beta2)}, eps={_f(mesh.eps)}, center={mesh.center}",
             f"# {len(w.positions)} vertices, {len(w.faces)} triangles",
             f"# {_weld_note(w)}"]
    lines += [f"v {_f(x)} {_f(y)} {_f(z)}" for x, y, z in w.positions]
    lines += [f"vt {_f(u)} {_f(v)}" for u, v in w.texcoords]
    lines += ["f " + " ".join(f"{p + 1}/{t + 1}" for p, t in zip(f, ft))
              for f, ft in zip(w.faces.tolist(), w.face_texcoords.tolist())]
    return "\n".join(lines) + "\n"


def mesh_ply(mesh: Mesh, tolerance: float = WELD_TOLERANCE) -> str:
    """ASCII PLY 1.0 of the welded mesh (:func:`weld`): double vertex coordinates with the
    ``u, v`` of the first mesh vertex merged into each, and per face its corners' ``u, v``
    (``texcoord``, 6 values: a point on a seam has one per side)."""
    w = weld(mesh, tolerance)
    first = np.full(len(w.positions), len(w.vertex_of), dtype=np.int64)
    np.minimum.at(first, w.vertex_of, np.arange(len(w.vertex_of)))
    header = [
        "ply",
        "format ascii 1.0",
        f"comment Beta2-spline surface, beta2={_f(mesh.beta2)}, eps={_f(mesh.eps)}, center={mesh.center}",
        f"comment {_weld_note(w)}",
        f"element vertex {len(w.positions)}",
        "property double x", "property double y", "property double z",
        "property double u", "property double v",
        f"element face {len(w.faces)}",
        "property list uchar int vertex_indices",
        "property list uchar double texcoord",
        "end_header",
    ]
    params = np.asarray(mesh.params, dtype=np.float64).reshape(-1, 2)
    body = [" ".join(map(_f, (*p, *t))) for p, t in zip(w.positions, params[first])]
    body += ["3 " + " ".join(map(str, f)) + " 6 " + " ".join(map(_f, w.texcoords[ft].ravel()))
             for f, ft in zip(w.faces.tolist(), w.face_texcoords.tolist())]
    return "\n".join(header + body) + "\n"


def write(result: Polyline | Mesh, path: str | Path, control: np.ndarray | None = None) -> Path:
    """Write a polyline (.csv/.svg) or mesh (.obj/.ply), format chosen by the suffix.

    Raises:
        ValueError: for a suffix that does not fit the result.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if isinstance(result, Polyline):
        if suffix == ".csv":
            text = curve_csv(result)
        elif suffix == ".svg":
            text = curve_svg(result, control)
        else:
            raise ValueError(f"a curve is written as {' or '.join(CURVE_FORMATS)}, not {suffix or 'no suffix'!r}: {path}")
    elif isinstance(result, Mesh):
        if suffix == ".obj":
            text = mesh_obj(result)
        elif suffix == ".ply":
            text = mesh_ply(result)
        else:
            raise ValueError(f"a surface is written as {' or '.join(SURFACE_FORMATS)}, not {suffix or 'no suffix'!r}: {path}")
    else:
        raise TypeError(f"cannot export {type(result).__name__}")
    write_atomic(path, text.encode("utf-8"))
    return path
