"""Deterministic text export: curves as CSV / SVG, meshes as OBJ / PLY (ASCII).

Numbers are written with ``repr(float)`` (shortest round-trip form), so equal
inputs give byte-identical files and the files read back to the same float64s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import write_atomic
from .subdivision import Mesh, Polyline

__all__ = ["curve_csv", "curve_svg", "curve_title", "mesh_obj", "mesh_ply", "write", "CURVE_FORMATS", "SURFACE_FORMATS"]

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


def mesh_obj(mesh: Mesh) -> str:
    """Wavefront OBJ: ``v`` positions, ``vt`` global parameters ``(u, v)``, 1-based ``f v/vt``."""
    lines = [f"# Beta2-spline surface, beta2={_f(mesh.beta2)}, eps={_f(mesh.eps)}, center={mesh.center}",
             f"# {len(mesh.vertices)} vertices, {len(mesh.triangles)} triangles"]
    lines += [f"v {_f(x)} {_f(y)} {_f(z)}" for x, y, z in mesh.vertices]
    lines += [f"vt {_f(u)} {_f(v)}" for u, v in mesh.params]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in tri) for tri in mesh.triangles.tolist()]
    return "\n".join(lines) + "\n"


def mesh_ply(mesh: Mesh) -> str:
    """ASCII PLY 1.0 with double vertex coordinates and ``u, v`` parameters."""
    header = [
        "ply",
        "format ascii 1.0",
        f"comment Beta2-spline surface, beta2={_f(mesh.beta2)}, eps={_f(mesh.eps)}, center={mesh.center}",
        f"element vertex {len(mesh.vertices)}",
        "property double x", "property double y", "property double z",
        "property double u", "property double v",
        f"element face {len(mesh.triangles)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    body = [" ".join(map(_f, (*p, *t))) for p, t in zip(mesh.vertices, mesh.params)]
    body += ["3 " + " ".join(map(str, tri)) for tri in mesh.triangles.tolist()]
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
