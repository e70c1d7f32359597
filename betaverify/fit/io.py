"""Strict loaders and writers for the ``fit`` command.

Points (samples, vertices) are ``(N, d)`` float arrays, parameters ``(N,)``, read from

* ``.csv``: one point per line, comma-separated numbers; one header line of
  non-numeric names is allowed, blank lines and ``#`` comments are skipped;
* ``.json``: a list of rows (``[[x, y], ...]``), or an object with the array under
  ``"points"``, ``"samples"``, ``"vertices"`` or ``"params"``;
* ``.npy``: a NumPy array (``allow_pickle=False``).

Every problem (missing file, binary garbage, ragged rows, empty data, NaN/inf,
wrong rank or dimension) raises :class:`~betaverify.fit.core.FitError` with a
one-line message naming the file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .core import FitError, FitResult

__all__ = ["load_params", "load_points", "plot_fit", "write_json"]

_KEYS = ("points", "samples", "vertices", "params")


def _number(text: str, where: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise FitError(f"{where}: {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise FitError(f"{where}: {text.strip()!r} is not finite (no NaN/inf)")
    return value


def _read_csv(path: Path) -> np.ndarray:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise FitError(f"{path}: not a text CSV file (binary data?)") from None
    if "\x00" in text:
        raise FitError(f"{path}: not a text CSV file (contains NUL bytes)")
    rows: list[list[float]] = []
    first = True
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        if first:
            first = False
            if all(c and not _looks_numeric(c) for c in cells):
                continue  # a header of column names
        rows.append([_number(c, f"{path}:{number}") for c in cells])
    if not rows:
        raise FitError(f"{path}: no data rows")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        raise FitError(f"{path}: rows have different numbers of columns ({sorted(widths)})")
    return np.asarray(rows, dtype=np.float64)


def _looks_numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _read_json(path: Path) -> np.ndarray:
    try:
        data: Any = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise FitError(f"{path}: not a text JSON file (binary data?)") from None
    except json.JSONDecodeError as exc:
        raise FitError(f"{path}: malformed JSON ({exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise FitError(f"{path}: JSON nested too deeply") from None
    if isinstance(data, dict):
        found = [k for k in _KEYS if k in data]
        if not found:
            raise FitError(f"{path}: JSON object has none of the keys {', '.join(_KEYS)}")
        data = data[found[0]]
    if not isinstance(data, list):
        raise FitError(f"{path}: expected a JSON list of numbers or of rows")

    def check(x, where):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise FitError(f"{path}: {where} is {json.dumps(x)[:40]}, not a number")
        try:
            value = float(x)
        except OverflowError:
            raise FitError(f"{path}: {where} is too large for a float") from None
        if not math.isfinite(value):
            raise FitError(f"{path}: {where} is not finite (no NaN/inf)")
        return value

    if data and all(isinstance(r, list) for r in data):
        widths = {len(r) for r in data}
        if len(widths) != 1:
            raise FitError(f"{path}: rows have different lengths ({sorted(widths)})")
        return np.asarray([[check(x, f"row {i} entry {j}") for j, x in enumerate(r)] for i, r in enumerate(data)])
    return np.asarray([check(x, f"entry {i}") for i, x in enumerate(data)], dtype=np.float64)


def _read_npy(path: Path) -> np.ndarray:
    try:
        arr = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise FitError(f"{path}: not a valid .npy file ({str(exc).splitlines()[0][:80]})") from None
    if not isinstance(arr, np.ndarray) or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise FitError(f"{path}: .npy array must be real numbers; got dtype {getattr(arr, 'dtype', type(arr))}")
    arr = arr.astype(np.float64)
    if arr.size and not np.isfinite(arr).all():
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise FitError(f"{path}: entry {where} is not finite (no NaN/inf)")
    return arr


def _read(path) -> np.ndarray:
    path = Path(path)
    if not path.is_file():
        raise FitError(f"{path}: no such file")
    suffix = path.suffix.lower()
    readers = {".csv": _read_csv, ".txt": _read_csv, ".json": _read_json, ".npy": _read_npy}
    if suffix not in readers:
        raise FitError(f"{path}: unknown format {suffix or '(no suffix)'}; use .csv, .json or .npy")
    arr = readers[suffix](path)
    if arr.size == 0:
        raise FitError(f"{path}: no data")
    return arr


def load_points(path, *, dim: int | None = None, what: str = "points") -> np.ndarray:
    """An ``(N, d)`` array of points, ``d >= 2`` (and ``d == dim`` if given).

    Raises:
        FitError: naming the file and the problem.
    """
    arr = _read(path)
    if arr.ndim != 2:
        raise FitError(f"{path}: {what} must be a table of shape (N, d); got shape {arr.shape}")
    if arr.shape[1] < 2:
        raise FitError(f"{path}: {what} need at least 2 coordinates per row; got {arr.shape[1]}")
    if dim is not None and arr.shape[1] != dim:
        raise FitError(f"{path}: {what} have dimension {arr.shape[1]}, expected {dim}")
    return arr


def load_params(path, count: int | None = None) -> np.ndarray:
    """An ``(N,)`` array of sample parameters (a single column table is accepted).

    Raises:
        FitError: naming the file and the problem.
    """
    arr = _read(path)
    if arr.ndim == 2 and arr.shape[1] == 1:
        arr = arr[:, 0]
    if arr.ndim != 1:
        raise FitError(f"{path}: params must be one number per sample; got shape {arr.shape}")
    if count is not None and arr.shape[0] != count:
        raise FitError(f"{path}: {arr.shape[0]} params for {count} samples")
    return arr


def write_json(path, result: FitResult, **extra) -> None:
    """Write ``result.to_json()`` (plus ``extra`` keys) to ``path``."""
    data = result.to_json()
    data.update(extra)
    Path(path).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")


def plot_fit(path, result: FitResult, samples: np.ndarray, *, title: str = "") -> None:
    """A PNG: samples, fitted curve, control polygon (2-D projection) and the alphas per joint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..report.figures import render_png

    fig = draw_fit(result, samples, title=title)
    Path(path).write_bytes(render_png(fig))
    plt.close(fig)


def draw_fit(result: FitResult, samples: np.ndarray, *, title: str = "", ax=None):
    """The figure of :func:`plot_fit` (returned, for the report figures)."""
    import matplotlib.pyplot as plt

    from ..numeric import ContinuousBetaSpline

    v = result.vertices
    curve = ContinuousBetaSpline(v, result.alpha1, result.alpha2)
    t = np.linspace(0.0, v.shape[0] - 3, 40 * (v.shape[0] - 3) + 1)
    q = np.asarray(curve(t))
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.5, 4.2), gridspec_kw={"width_ratios": [1.4, 1]})
    left.plot(v[:, 0], v[:, 1], "o--", color="0.6", lw=0.8, ms=3, label="control polygon")
    left.plot(samples[:, 0], samples[:, 1], ".", color="tab:orange", ms=2.5, label="samples")
    left.plot(q[:, 0], q[:, 1], "-", color="tab:blue", lw=1.2, label="fitted curve")
    left.set_aspect("equal", adjustable="datalim")
    left.legend(loc="best", fontsize=7)
    left.set_title(title or f"RMS {result.rms:.3g}, max {result.max_residual:.3g}", fontsize=9)
    joints = np.arange(result.alpha1.size)
    right.plot(joints, result.alpha1, "o-", ms=3, label="alpha1 (bias)")
    right.plot(joints, result.alpha2, "s-", ms=3, label="alpha2 (tension)")
    right.set_xlabel("joint")
    right.legend(fontsize=7)
    right.set_title(f"{result.options.mode}, {result.iterations} iterations", fontsize=9)
    fig.tight_layout()
    return fig
