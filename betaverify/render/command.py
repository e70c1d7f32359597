"""The ``render`` sub-command: adaptive subdivision of a Beta2-spline to a file.

    betaverify render VERTICES --beta2 B --eps E --out PATH [--surface]
    betaverify render --sample goblet --surface --beta2 5 --eps 0.01 --out goblet.obj

``VERTICES`` is ``.csv``/``.txt`` (one vertex per line, ``d`` comma-separated
numbers, optional header of names, ``#`` comments), ``.json`` (nested lists, or an
object with key ``"vertices"``) or ``.npy``, read by :func:`betaverify.tables.read_table`:
``n x d`` (d = 2 or 3) for curves, ``n x m x 3`` with ``--surface`` (``.json`` or
``.npy``). The output format follows the suffix of ``--out``: ``.csv``/``.svg`` for
curves, ``.obj``/``.ply`` for surfaces.

:func:`run` raises ``ValueError`` with a one-line message on any bad input; the
CLI turns it into ``betaverify: error: ...`` and exit code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..tables import decimal, read_table
from .export import CURVE_FORMATS, SURFACE_FORMATS, write
from .samples import goblet, sample_curves
from .subdivision import (CENTERS, CURVE_FLATNESS, check_curve_vertices, check_surface_vertices, render_curve,
                          render_surface)

if TYPE_CHECKING:
    from jaxtyping import Float

__all__ = ["add_parser", "run", "load_vertices", "SAMPLES"]


def _curve_sample(name: str):
    return dict((k.split(" ")[0], v) for k, v in sample_curves().items())[name][0]


#: ``--sample`` names: surface samples need ``--surface``.
SAMPLES = {"goblet": ("surface", goblet), "wave": ("curve", lambda: _curve_sample("wave")),
           "helix": ("curve", lambda: _curve_sample("helix")), "corners": ("curve", lambda: _curve_sample("corners"))}


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``render`` to an ``argparse`` sub-parser collection; returns the new parser."""
    p = subparsers.add_parser(
        "render",
        help="render a Beta2-spline curve or surface by adaptive subdivision (BD85)",
        description="Adaptive Bezier subdivision of a Beta2-spline curve (polyline) or surface "
                    "(conforming triangle mesh), certified within --eps of the true curve/surface.",
    )
    p.add_argument("vertices", nargs="?", metavar="VERTICES",
                   help="control vertices: .csv, .json or .npy (n x d; n x m x 3 with --surface)")
    p.add_argument("--sample", choices=sorted(SAMPLES), help="use a built-in control polygon/graph instead of VERTICES")
    p.add_argument("--surface", action="store_true", help="VERTICES is a control graph n x m x 3")
    p.add_argument("--beta2", type=decimal, default=0.0, help="tension beta2 >= 0 (default 0: uniform cubic B-spline)")
    p.add_argument("--eps", type=decimal, required=True, help="tolerance > 0 (distance in the vertices' units)")
    p.add_argument("--out", required=True, metavar="PATH",
                   help=f"output file: {'/'.join(CURVE_FORMATS)} for curves, {'/'.join(SURFACE_FORMATS)} for surfaces")
    p.add_argument("--flatness", choices=CURVE_FLATNESS, default="chord",
                   help="curve flatness bound: chord (Hausdorff, BD85 Fig. 7) or parametric")
    p.add_argument("--center", choices=CENTERS, default="surface",
                   help="centre vertex of each flat surface piece: a surface point or the paper's corner average")
    p.add_argument("--max-depth", type=int, default=40, help="subdivision depth cap (default 40)")
    p.add_argument("--control", action="store_true", help="SVG: also draw the control polygon")
    p.set_defaults(run=run)
    return p


def load_vertices(path: str | Path, surface: bool = False) -> Float[np.ndarray, "n d"] | Float[np.ndarray, "n m 3"]:
    """A control polygon ``(n, d)``, ``n >= 4``, ``d`` in {2, 3}, or with ``surface`` a
    control graph ``(n, m, 3)``, ``n, m >= 4``, read by :func:`betaverify.tables.read_table`
    (JSON key ``"vertices"``; no CSV for surfaces), finite, coordinates at most
    :data:`~betaverify.render.subdivision.MAX_COORDINATE` in magnitude.

    Raises:
        ValueError: one line naming the file: unreadable, malformed, empty or
            wrongly shaped data, unsupported suffixes.
    """
    vertices = read_table(path, what="vertices", keys=("vertices",), max_ndim=3, csv=not surface)
    # The shape is checked here (again in render_*) so that its message names the file.
    try:
        return check_surface_vertices(vertices) if surface else check_curve_vertices(vertices)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


def run(args) -> int:
    """Execute ``render`` for parsed ``args``; returns 0, raises ``ValueError`` on bad input."""
    if (args.vertices is None) == (args.sample is None):
        raise ValueError("give exactly one of VERTICES or --sample")
    suffix = Path(args.out).suffix.lower()
    formats = SURFACE_FORMATS if args.surface else CURVE_FORMATS
    if suffix not in formats:
        kind = "surface" if args.surface else "curve"
        raise ValueError(f"--out {args.out}: a {kind} is written as {' or '.join(formats)}")
    if args.sample is not None:
        kind, make = SAMPLES[args.sample]
        if (kind == "surface") != args.surface:
            raise ValueError(f"--sample {args.sample} is a {kind}: {'add' if kind == 'surface' else 'drop'} --surface")
        vertices = make()
    else:
        vertices = load_vertices(args.vertices, args.surface)
    if args.surface:
        result = render_surface(vertices, args.beta2, args.eps, center=args.center, max_depth=args.max_depth)
        summary = f"{len(result.triangles)} triangles, {len(result.vertices)} vertices"
        control = None
    else:
        result = render_curve(vertices, args.beta2, args.eps, flatness=args.flatness, max_depth=args.max_depth)
        summary = f"{result.segments} segments"
        control = np.asarray(vertices, dtype=np.float64) if args.control else None
    try:
        write(result, args.out, control)
    except OSError as err:
        raise ValueError(f"cannot write {args.out}: {err.strerror or err}") from None
    print(f"wrote {args.out}: {summary}, certified max error {result.max_bound:.3g} <= eps {result.eps:g}")
    return 0
