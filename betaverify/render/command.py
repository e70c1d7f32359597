"""The ``render`` sub-command: adaptive subdivision of a Beta-spline curve or a Beta2-spline surface to a file.

    betaverify render VERTICES [--beta1 B1] [--beta2 B2] --eps E --out PATH
    betaverify render fit.json --eps E --out PATH
    betaverify render VERTICES --surface --beta2 B --eps E --out PATH
    betaverify render --sample goblet --surface --beta2 5 --eps 0.01 --out goblet.obj

``VERTICES`` is ``.csv``/``.txt`` (one vertex per line, ``d`` comma-separated
numbers, optional header of names, ``#`` comments), ``.json`` (nested lists, or an
object with key ``"vertices"``) or ``.npy``, read by :func:`betaverify.tables.read_table`:
``n x d`` (d = 2 or 3) for curves, ``n x m x 3`` with ``--surface`` (``.json`` or
``.npy``). The output format follows the suffix of ``--out``: ``.csv``/``.svg`` for
curves, ``.obj``/``.ply`` for surfaces.

Curves from vertices. Without ``--beta1`` (or with ``--beta1 1``) the curve is the
Beta2-spline of BD85, rendered by :func:`~betaverify.render.render_curve` as it always
was. With another ``beta1 > 0`` it is the uniformly-shaped Beta-spline
``UniformBetaSpline(V, beta1, beta2)`` (BB83 §4), whose segments are cubics: rendered by
:func:`~betaverify.render.render_spline` from their Bezier polygons, certified the same way.

Fit results. A ``.json`` object with ``"alpha1"`` or ``"alpha2"`` (the output of
``betaverify fit --out``) carries the shape, and ``render`` draws exactly that curve
(:func:`load_fit`):

* ``"vertices"``: ``(n, d)`` list, ``d`` in 1..3; ``d = 1`` is a functional spline
  ``y(t)``, drawn as its graph ``(t, y(t))``;
* ``"alpha1"``, ``"alpha2"``: one value per joint, ``alpha1 > 0``, ``alpha2 >= 0``:
  ``n - 2`` of each for an open curve; for ``"closed": true`` the ``n`` vertices are
  the distinct cyclic points ``P_0 .. P_{n-1}`` and there are ``n`` values (the curve
  is :func:`betaverify.numeric.closed_curve`, joint ``n`` repeating joint 0);
* ``"closed"``: ``true``/``false`` (absent: ``false``);
* ``"mode"``: ``"continuous"`` (absent: this) or ``"beta2"`` (every ``alpha1`` is 1):
  the continuously-shaped Beta-spline of BB83 §5 (E26 shape interpolation), rendered
  in rational Bezier form, certified (see :mod:`betaverify.render.subdivision`);
  ``"uniform"``: every ``alpha1`` equal (``beta1``) and every ``alpha2`` equal
  (``beta2``), rendered as that uniformly-shaped curve (an open 2-/3-D one with
  ``beta1 = 1`` by ``render_curve``, the same output as ``--beta2``).

Other keys (the fit's statistics) are ignored. With such a file ``--beta1``/``--beta2``
are an error (the file gives the shape), and so is ``--surface``.

Closed curves are drawn without a gap: the polyline's last point is its first, and SVG
closes the path with ``Z``. Surfaces are Beta2-spline surfaces: ``--beta1`` other than
1 with ``--surface`` is an error. The summary printed names what was drawn and its
certified error bound.

:func:`run` raises ``ValueError`` with a one-line message on any bad input; the
CLI turns it into ``betaverify: error: ...`` and exit code 2.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..tables import decimal, read_table
from .export import CURVE_FORMATS, SURFACE_FORMATS, curve_title, weld, write
from .samples import goblet, sample_curves
from .subdivision import (CENTERS, CURVE_FLATNESS, check_beta1, check_beta2,
                          check_spline_vertices, check_surface_vertices, render_curve, render_spline, render_surface)

if TYPE_CHECKING:
    from jaxtyping import Float

__all__ = ["add_parser", "run", "load_vertices", "load_fit", "FitShape", "FIT_MODES", "SAMPLES"]


def _curve_sample(name: str):
    return dict((k.split(" ")[0], v) for k, v in sample_curves().items())[name][0]


#: ``--sample`` names: surface samples need ``--surface``.
SAMPLES = {"goblet": ("surface", goblet), "wave": ("curve", lambda: _curve_sample("wave")),
           "helix": ("curve", lambda: _curve_sample("helix")), "corners": ("curve", lambda: _curve_sample("corners"))}

#: Values of a fit result's ``"mode"`` (as ``betaverify fit --mode`` writes them).
FIT_MODES = ("continuous", "uniform", "beta2")


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``render`` to an ``argparse`` sub-parser collection; returns the new parser."""
    p = subparsers.add_parser(
        "render",
        help="render a Beta-spline curve (or a fit result) or a Beta2-spline surface by adaptive subdivision (BD85)",
        description="Adaptive Bezier subdivision of a Beta-spline curve (polyline) or a Beta2-spline surface "
                    "(conforming triangle mesh), certified within --eps of the true curve/surface. A fit result "
                    "(JSON from 'betaverify fit --out') is drawn with the shape it gives: per-joint alphas "
                    "(continuously shaped, BB83 E26), open or closed.",
    )
    p.add_argument("vertices", nargs="?", metavar="VERTICES",
                   help="control vertices: .csv, .json or .npy (n x d; n x m x 3 with --surface), "
                        "or a fit result .json with vertices, alpha1, alpha2 (and optional closed, mode)")
    p.add_argument("--sample", choices=sorted(SAMPLES), help="use a built-in control polygon/graph instead of VERTICES")
    p.add_argument("--surface", action="store_true", help="VERTICES is a control graph n x m x 3")
    p.add_argument("--beta1", type=decimal, default=None,
                   help="bias beta1 > 0 of a uniformly-shaped curve (default 1: the Beta2-spline; "
                        "surfaces take only 1; not with a fit result, which gives the shape)")
    p.add_argument("--beta2", type=decimal, default=None,
                   help="tension beta2 >= 0 (default 0: with beta1 = 1 the uniform cubic B-spline; "
                        "not with a fit result, which gives the shape)")
    p.add_argument("--eps", type=decimal, required=True, help="tolerance > 0 (distance in the vertices' units)")
    p.add_argument("--out", required=True, metavar="PATH",
                   help=f"output file: {'/'.join(CURVE_FORMATS)} for curves, {'/'.join(SURFACE_FORMATS)} for surfaces")
    p.add_argument("--flatness", choices=CURVE_FLATNESS, default="chord",
                   help="curve flatness bound: chord (Hausdorff, BD85 Fig. 7) or parametric")
    p.add_argument("--center", choices=CENTERS, default="surface",
                   help="centre vertex of each flat surface piece: a surface point or the paper's corner average")
    p.add_argument("--max-depth", type=int, default=40, help="subdivision depth cap (default 40)")
    p.add_argument("--max-pieces", type=int, default=None, metavar="N",
                   help="cap on the pieces of the subdivision (default 1000000 for a curve, 200000 for a surface)")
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
        return check_surface_vertices(vertices) if surface else check_spline_vertices(vertices)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None


@dataclass(frozen=True)
class FitShape:
    """The curve a fit result describes (module docstring), checked by :func:`load_fit`.

    Attributes:
        path: the file (named in messages).
        vertices: (n, d) vertices as in the file (the distinct cyclic points when closed).
        alpha1, alpha2: (j,) joint values, ``j = n - 2`` (open) or ``n`` (closed).
        closed: a closed curve.
        mode: one of :data:`FIT_MODES`.
    """

    path: str
    vertices: np.ndarray
    alpha1: np.ndarray
    alpha2: np.ndarray
    closed: bool
    mode: str

    @property
    def betas(self) -> tuple[float, float] | None:
        """``(beta1, beta2)`` in ``"uniform"`` mode, else ``None``."""
        return (float(self.alpha1[0]), float(self.alpha2[0])) if self.mode == "uniform" else None

    def curve(self):
        """The numeric curve: ``UniformBetaSpline`` / ``ContinuousBetaSpline``, or
        :func:`~betaverify.numeric.closed_curve` of the cyclic points when closed.

        Raises:
            ValueError: the numeric package's rules, one line naming the file.
        """
        from betaverify.numeric import shaped_curve

        try:
            if self.betas is not None:
                return shaped_curve(self.vertices, *self.betas, closed=self.closed, uniform=True)
            return shaped_curve(self.vertices, self.alpha1, self.alpha2, closed=self.closed)
        except ValueError as err:
            raise ValueError(f"{self.path}: {' '.join(str(err).split())}") from None


def _first_bad(mask: np.ndarray) -> int:
    return int(np.argmax(mask))


def load_fit(path: str | Path) -> FitShape | None:
    """The shape of a fit result, or ``None`` if ``path`` is not a ``.json`` object with
    ``"alpha1"`` or ``"alpha2"`` (then it holds plain vertices, or is unreadable and
    :func:`load_vertices` says why).

    Rules (module docstring): keys ``vertices``, ``alpha1``, ``alpha2`` present; vertices
    ``(n, d)``, ``d`` in 1..3, finite, ``n >= 4`` (open) or ``>= 3`` (closed); alphas flat
    lists of finite numbers, one per joint (``n - 2`` open, ``n`` closed), ``alpha1 > 0``,
    ``alpha2 >= 0``; ``closed`` a boolean; ``mode`` one of :data:`FIT_MODES`; in
    ``"uniform"`` mode each alpha list constant, in ``"beta2"`` mode every ``alpha1`` 1.

    Raises:
        ValueError: one line naming the file and the rule broken.
    """
    path = Path(path)
    if path.suffix.lower() != ".json" or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None  # not readable JSON: read_table reports it with its usual message
    if not isinstance(data, dict) or not {"alpha1", "alpha2"} & data.keys():
        return None
    missing = [k for k in ("vertices", "alpha1", "alpha2") if k not in data]
    if missing:
        raise ValueError(f"{path}: a fit result (a JSON object with alpha1/alpha2) needs the keys vertices, "
                         f"alpha1 and alpha2; missing: {', '.join(missing)}")
    mode = data.get("mode", "continuous")
    if mode not in FIT_MODES:  # a number or a list is no member either
        raise ValueError(f"{path}: \"mode\" must be one of {', '.join(FIT_MODES)}; got {json.dumps(mode)[:40]}")
    closed = data.get("closed", False)
    if not isinstance(closed, bool):
        raise ValueError(f"{path}: \"closed\" must be true or false; got {json.dumps(closed)[:40]}")
    vertices = read_table(path, what="vertices", keys=("vertices",), max_ndim=2)
    try:
        vertices = check_spline_vertices(vertices, closed=closed)
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    n = vertices.shape[0]
    if closed:
        joints, rule = n, f"a closed curve of {n} cyclic points"
    else:
        joints, rule = n - 2, f"an open curve of n = {n} vertices"
    alphas = {}
    for name in ("alpha1", "alpha2"):
        a = read_table(path, what=f"{name} values", keys=(name,), max_ndim=1)
        if a.shape != (joints,):
            raise ValueError(f"{path}: {name} has {a.size} values; {rule} needs {joints} (one per joint"
                             + (")" if closed else ", n - 2)"))
        alphas[name] = a
    a1, a2 = alphas["alpha1"], alphas["alpha2"]
    if np.any(a1 <= 0):
        j = _first_bad(a1 <= 0)
        raise ValueError(f"{path}: alpha1 must be > 0 (bias) at every joint; joint {j} has {float(a1[j])!r}")
    if np.any(a2 < 0):
        j = _first_bad(a2 < 0)
        raise ValueError(f"{path}: alpha2 must be >= 0 (tension, as for --beta2) at every joint; "
                         f"joint {j} has {float(a2[j])!r}")
    if mode == "uniform":
        for name, a in (("alpha1", a1), ("alpha2", a2)):
            if np.any(a != a[0]):
                j = _first_bad(a != a[0])
                raise ValueError(f"{path}: mode \"uniform\" has one beta1 and one beta2, so every {name} must be "
                                 f"equal; joint 0 has {float(a[0])!r}, joint {j} {float(a[j])!r}")
    if mode == "beta2" and np.any(a1 != 1):
        j = _first_bad(a1 != 1)
        raise ValueError(f"{path}: mode \"beta2\" has beta1 = 1 at every joint; "
                         f"alpha1 of joint {j} is {float(a1[j])!r}")
    return FitShape(path=str(path), vertices=vertices, alpha1=a1, alpha2=a2, closed=closed, mode=mode)


def _limits(args) -> dict:
    """The subdivision limits the options give (``--max-pieces`` only when set: the curve and
    surface routines have their own defaults)."""
    return {"max_depth": args.max_depth, **({"max_pieces": args.max_pieces} if args.max_pieces is not None else {})}


def _render_fit(shape: FitShape, args):
    """The polyline of a fit result's curve."""
    betas = shape.betas
    if betas is not None and betas[0] == 1.0 and not shape.closed and shape.vertices.shape[1] in (2, 3):
        # The Beta2-spline: the same route, and output, as rendering the vertices with --beta2.
        return render_curve(shape.vertices, betas[1], args.eps, flatness=args.flatness, **_limits(args))
    return render_spline(shape.curve(), args.eps, flatness=args.flatness, **_limits(args))


def run(args) -> int:
    """Execute ``render`` for parsed ``args``; returns 0, raises ``ValueError`` on bad input."""
    if (args.vertices is None) == (args.sample is None):
        raise ValueError("give exactly one of VERTICES or --sample")
    suffix = Path(args.out).suffix.lower()
    formats = SURFACE_FORMATS if args.surface else CURVE_FORMATS
    if suffix not in formats:
        kind = "surface" if args.surface else "curve"
        raise ValueError(f"--out {args.out}: a {kind} is written as {' or '.join(formats)}")
    beta1 = None if args.beta1 is None else check_beta1(args.beta1)
    if args.surface and beta1 is not None and beta1 != 1.0:
        raise ValueError(f"--beta1 {args.beta1:g}: surfaces are Beta2-spline surfaces (beta1 = 1); drop --beta1")
    shape = None
    if args.sample is not None:
        kind, make = SAMPLES[args.sample]
        if (kind == "surface") != args.surface:
            raise ValueError(f"--sample {args.sample} is a {kind}: {'add' if kind == 'surface' else 'drop'} --surface")
        vertices = make()
    else:
        shape = load_fit(args.vertices)
        if shape is None:
            vertices = load_vertices(args.vertices, args.surface)
        elif args.surface:
            raise ValueError(f"{args.vertices}: a fit result describes a curve, not a surface; drop --surface")
        elif args.beta1 is not None or args.beta2 is not None:
            raise ValueError(f"{args.vertices}: the file gives the shape; drop --beta1/--beta2")
        else:
            vertices = shape.vertices
    beta2 = 0.0 if args.beta2 is None else args.beta2
    control = None
    if args.surface:
        result = render_surface(vertices, beta2, args.eps, center=args.center, **_limits(args))
        welded = weld(result)  # what the OBJ/PLY file holds
        summary = f"{len(welded.faces)} triangles, {len(welded.positions)} vertices"
    else:
        # Vertices rendered as a Beta2-spline print what they always printed; else say what was drawn.
        plain = shape is None and (beta1 is None or beta1 == 1.0) and vertices.shape[1] > 1
        if shape is not None:
            result = _render_fit(shape, args)
        elif plain:
            result = render_curve(vertices, beta2, args.eps, flatness=args.flatness, **_limits(args))
        else:
            from betaverify.numeric import UniformBetaSpline

            check_beta2(beta2)  # the renderer's rule, before the numeric package's own checks
            result = render_spline(UniformBetaSpline(vertices, 1.0 if beta1 is None else beta1, beta2), args.eps, flatness=args.flatness,
                                   **_limits(args))
        summary = f"{result.segments} segments" if plain else f"{curve_title(result)}, {result.segments} segments"
        if args.control and suffix == ".svg":
            if result.graph:
                raise ValueError("--control: a 1-D (functional) spline has no control polygon in the (t, y) plane")
            control = np.asarray(vertices, dtype=np.float64)
            if shape is not None and shape.closed:
                control = np.concatenate([control, control[:1]])  # the cyclic polygon, closed
    try:
        write(result, args.out, control)
    except OSError as err:
        raise ValueError(f"cannot write {args.out}: {err.strerror or err}") from None
    print(f"wrote {args.out}: {summary}, certified max error {result.max_bound:.3g} <= eps {result.eps:g}")
    return 0
