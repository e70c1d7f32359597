"""The ``render`` sub-command: adaptive subdivision of a Beta2-spline to a file.

    betaverify render VERTICES --beta2 B --eps E --out PATH [--surface]
    betaverify render --sample goblet --surface --beta2 5 --eps 0.01 --out goblet.obj

``VERTICES`` is ``.csv`` (one vertex per line, ``d`` comma-separated numbers,
optional header of names, ``#`` comments), ``.json`` (nested lists, or an object
with key ``"vertices"``) or ``.npy``: ``n x d`` (d = 2 or 3) for curves, ``n x m x 3``
with ``--surface`` (``.json`` or ``.npy``). The output format follows the suffix of
``--out``: ``.csv``/``.svg`` for curves, ``.obj``/``.ply`` for surfaces.

:func:`run` raises ``ValueError`` with a one-line message on any bad input; the
CLI turns it into ``betaverify: error: ...`` and exit code 2.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from .export import CURVE_FORMATS, SURFACE_FORMATS, write
from .samples import goblet, sample_curves
from .subdivision import CENTERS, CURVE_FLATNESS, render_curve, render_surface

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
    p.add_argument("--beta2", type=float, default=0.0, help="tension beta2 >= 0 (default 0: uniform cubic B-spline)")
    p.add_argument("--eps", type=float, required=True, help="tolerance > 0 (distance in the vertices' units)")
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


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _read_csv(path: Path) -> np.ndarray:
    rows = []
    header = False
    # utf-8-sig: a byte-order mark (spreadsheet exports) must not turn the first row into a "header"
    for number, line in enumerate(path.read_text(encoding="utf-8-sig").splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            # Only a first line with no number at all is a header; a typo in the first
            # data row must not silently drop that vertex.
            if rows or header or any(_is_number(c) for c in cells):
                raise ValueError(f"{path}:{number}: not a row of numbers: {line!r}") from None
            header = True
    if not rows:
        raise ValueError(f"{path}: no vertices found")
    if len({len(r) for r in rows}) != 1:
        raise ValueError(f"{path}: rows have different numbers of columns")
    return np.array(rows, dtype=np.float64)


def _check_json_numbers(path: Path, data: list) -> None:
    """Every leaf of nested JSON lists is a number: NumPy would quietly read ``true`` as 1."""
    stack = [data]
    while stack:
        for item in stack.pop():
            if isinstance(item, list):
                stack.append(item)
            elif isinstance(item, bool) or not isinstance(item, (int, float)):
                raise ValueError(f"{path}: vertex coordinates must be numbers, found {json.dumps(item)[:40]}")


def load_vertices(path: str | Path, surface: bool = False) -> np.ndarray:
    """Read a control polygon or graph from ``.csv`` / ``.json`` / ``.npy``.

    Raises:
        ValueError: unreadable, malformed or empty files, unsupported suffixes.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if not path.is_file():
        raise ValueError(f"VERTICES file not found: {path}")
    try:
        if suffix == ".npy":
            data = np.load(path, allow_pickle=False)
        elif suffix == ".json":
            data = json.loads(path.read_text(encoding="utf-8"))
            if isinstance(data, dict):
                if "vertices" not in data:
                    raise ValueError(f"{path}: a JSON object must have a 'vertices' key")
                data = data["vertices"]
            if not isinstance(data, list) or not data:
                raise ValueError(f"{path}: expected a non-empty list of vertices")
            _check_json_numbers(path, data)
        elif suffix == ".csv":
            if surface:
                raise ValueError(f"{path}: surface control graphs are read from .npy or .json, not .csv")
            data = _read_csv(path)
        else:
            raise ValueError(f"{path}: VERTICES must be .csv, .json or .npy, not {suffix or 'no suffix'!r}")
    except (OSError, EOFError, UnicodeDecodeError, json.JSONDecodeError) as err:  # EOFError: empty/truncated .npy
        raise ValueError(f"cannot read {path}: {(str(err).splitlines() or [type(err).__name__])[0]}") from None
    except RecursionError:
        raise ValueError(f"cannot read {path}: JSON nested too deeply") from None
    except ValueError as err:
        if str(err).startswith(str(path)):
            raise
        raise ValueError(f"cannot read {path}: {(str(err).splitlines() or [type(err).__name__])[0]}") from None
    return data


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
