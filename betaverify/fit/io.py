"""Strict loaders and writers for the ``fit`` command.

Points (samples, vertices) are ``(N, d)`` float arrays, ``d >= 1``, parameters ``(N,)``,
read by :func:`betaverify.tables.read_table` from

* ``.csv``/``.txt``/``.dat``/``.tsv``: one point per line, numbers separated by commas,
  by semicolons or by whitespace (spaces and/or tabs, as ``numpy.savetxt`` writes),
  one separator per file (detected from the first data row; a file mixing them is
  refused, naming the line); one header line of non-numeric names is allowed, blank
  lines and ``#`` comments are skipped, and comments and the header may be in any
  encoding (Latin-1, ...);
* ``.json``: a list of rows (``[[x, y], ...]``), or an object with the array under
  ``"points"``, ``"samples"``, ``"vertices"`` or ``"params"`` (the first present;
  for parameters ``"params"`` comes first);
* ``.npy``: a NumPy array (``allow_pickle=False``).

Points may also come from an ``.svg`` file (:func:`load_points`, :func:`load_samples`):
its one ``<path>`` is sampled at ``count`` points equally spaced in arc length by
:func:`betaverify.svgpath.read_svg_path` (2-D, in the SVG's own coordinates, y down);
:func:`load_samples` also returns whether the path is closed.

Every problem (missing file, binary garbage, ragged rows, mixed separators, empty
data, NaN/inf, wrong rank or dimension, malformed or unsupported SVG) raises
:class:`~betaverify.fit.core.FitError` with a one-line message naming the file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..files import write_atomic
from ..svgpath import read_svg_path
from ..tables import read_table
from .options import FitError, FitResult

if TYPE_CHECKING:
    from jaxtyping import Float

__all__ = ["load_params", "load_points", "load_samples", "plot_fit", "write_json"]

#: JSON object keys, in order of preference; parameters prefer "params" so that a
#: ``fit --out`` result file (which also has "vertices") gives its parameters.
_POINT_KEYS = ("points", "samples", "vertices", "params")
_PARAM_KEYS = ("params", "points", "samples", "vertices")


def load_points(path, *, dim: int | None = None, what: str = "points",
                count: int = 400) -> Float[np.ndarray, "N d"]:
    """An ``(N, d)`` array of points, ``d >= 1`` (and ``d == dim`` if given).

    A table (``.csv``/``.txt``/``.dat``/``.tsv``/``.json``/``.npy``) gives its rows; an
    ``.svg`` file gives ``count`` points equally spaced along its one path (``d = 2``;
    :func:`load_samples` also tells whether the path is closed).

    Args:
        path: the file.
        dim: the dimension the points must have, if given.
        what: plural noun for the points in messages (``"samples"``, ``"vertices"``).
        count: the number of points sampled from an ``.svg`` path (unused for tables).

    Raises:
        FitError: naming the file and the problem.
    """
    return _read_points(path, dim, what, count)[0]


def load_samples(path, *, dim: int | None = None,
                 count: int = 400) -> tuple[Float[np.ndarray, "N d"], bool | None]:
    """Samples to fit, and whether they go round a closed curve, if the file says so.

    Args:
        path: a table (as for :func:`load_points`) or an ``.svg`` file.
        dim: the dimension the samples must have, if given.
        count: the number of samples taken from an ``.svg`` path, an integer >= 2
            (unused for tables, whose rows are the samples).

    Returns:
        ``(samples, closed)``: an ``(N, d)`` float64 array and, for an ``.svg`` file,
        whether its path ends with ``Z`` (then the samples go once round the loop and
        do not repeat the first one); ``None`` (unknown) for a table.

    Raises:
        FitError: naming the file and the problem.
    """
    return _read_points(path, dim, "samples", count)


def _read_points(path, dim: int | None, what: str, count: int) -> tuple[np.ndarray, bool | None]:
    """:func:`load_samples` with the noun for messages: ``(points, closed or None)``."""
    closed: bool | None = None
    if Path(path).suffix.lower() == ".svg":
        arr, closed = read_svg_path(path, count=count, error=FitError)
    else:
        arr = read_table(path, what=what, keys=_POINT_KEYS, max_ndim=2, error=FitError)
        if arr.ndim != 2:
            raise FitError(f"{path}: {what} must be a table of shape (N, d); got shape {arr.shape}")
        # d = 1 is a functional (graph) spline; read_table never returns a 0-column table,
        # the check keeps that guarantee here.
        if arr.shape[1] < 1:
            raise FitError(f"{path}: {what} need at least 1 coordinate per row; got {arr.shape[1]}")
    if dim is not None and arr.shape[1] != dim:
        raise FitError(f"{path}: {what} have dimension {arr.shape[1]}, expected {dim}")
    return arr, closed


def load_params(path, count: int | None = None) -> Float[np.ndarray, " N"]:
    """An ``(N,)`` array of sample parameters (a single column table is accepted).

    Raises:
        FitError: naming the file and the problem.
    """
    arr = read_table(path, what="params", keys=_PARAM_KEYS, max_ndim=2, error=FitError)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim != 1:
        raise FitError(f"{path}: params must be one number per sample; got shape {arr.shape}")
    if count is not None and arr.shape[0] != count:
        raise FitError(f"{path}: {arr.shape[0]} params for {count} samples")
    return arr


def write_json(path, result: FitResult, **extra) -> None:
    """Write ``result.to_json()`` (plus ``extra`` keys) to ``path``, whole or not at all.

    Raises:
        FitError: a non-finite value (never written as the invalid ``NaN``/``Infinity``).
        OSError: if it cannot be written.
    """
    data = result.to_json()
    data.update(extra)
    try:
        text = json.dumps(data, indent=2, allow_nan=False)  # NaN/Infinity are not JSON
    except ValueError:
        raise FitError(f"cannot write {path}: the result has non-finite values") from None
    write_atomic(Path(path), (text + "\n").encode("utf-8"))


def plot_fit(path, result: FitResult, samples: np.ndarray, *, title: str = "") -> None:
    """A PNG: samples, fitted curve, control polygon (2-D projection) and the alphas per joint,
    written whole or not at all.

    Raises:
        OSError: if it cannot be written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..report.figures import render_png

    fig = draw_fit(result, samples, title=title)
    try:
        write_atomic(Path(path), render_png(fig))
    finally:
        plt.close(fig)


def draw_fit(result: FitResult, samples: np.ndarray, *, title: str = "", show_iterations: bool = True):
    """The figure of :func:`plot_fit` (returned, for the report figures, which
    leave out the solver's step count: it varies with the CPU's rounding).

    Left: the samples, the fitted curve (:meth:`FitResult.curve`, closed curves drawn
    round their seam) and the control polygon, framed on the samples (a polygon vertex
    far outside does not shrink the curve to a dot; it is drawn clipped). A 1-D
    (functional) fit is drawn as graphs ``y(t)`` over the sample parameters.
    Right: alpha1 and alpha2 per joint.
    """
    import matplotlib.pyplot as plt

    curve = result.curve()
    segments = curve.num_segments
    t = np.linspace(0.0, segments, 40 * segments + 1)
    q = np.asarray(curve(t))
    v = result.vertices
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.5, 4.2), gridspec_kw={"width_ratios": [1.4, 1]})
    if v.shape[1] == 1:
        left.plot(result.params, samples[:, 0], ".", color="tab:orange", ms=2.5, label="samples")
        left.plot(t, q[:, 0], "-", color="tab:blue", lw=1.2, label="fitted y(t)")
        left.set_xlabel("t")
        framed = np.c_[result.params, samples[:, 0]]
    else:
        polygon = np.concatenate([v, v[:1]]) if result.closed else v
        left.plot(polygon[:, 0], polygon[:, 1], "o--", color="0.6", lw=0.8, ms=3, label="control polygon")
        left.plot(samples[:, 0], samples[:, 1], ".", color="tab:orange", ms=2.5, label="samples")
        left.plot(q[:, 0], q[:, 1], "-", color="tab:blue", lw=1.2, label="fitted curve")
        left.set_aspect("equal", adjustable="box")
        framed = samples[:, :2]
    lo, hi = framed.min(axis=0), framed.max(axis=0)
    pad = 0.08 * np.maximum(hi - lo, 1e-12 + 1e-3 * np.abs(hi - lo).max())
    left.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    left.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    left.legend(loc="best", fontsize=7)
    left.set_title(title or f"RMS {result.rms:.3g}, max {result.max_residual:.3g}", fontsize=9)
    joints = np.arange(result.alpha1.size)
    right.plot(joints, result.alpha1, "o-", ms=3, label="alpha1 (bias)")
    right.plot(joints, result.alpha2, "s-", ms=3, label="alpha2 (tension)")
    right.set_xlabel("joint")
    right.legend(fontsize=7)
    steps = f", {result.iterations} iterations" if show_iterations else ""
    right.set_title(f"{result.options.mode}{', closed' if result.closed else ''}{steps}", fontsize=9)
    fig.tight_layout()
    return fig
