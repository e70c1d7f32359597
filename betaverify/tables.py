"""One strict reader for the numeric tables the commands take from files.

``betaverify render`` (control vertices, control graphs) and ``betaverify fit``
(samples, vertices, parameters) read their arrays with :func:`read_table` and
then check the shape they need. Only the standard library and NumPy are imported
here: starting the CLI must not import JAX.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from jaxtyping import Float

__all__ = ["decimal", "read_table", "SUFFIXES"]

#: Suffix (lower case) -> format. ``.txt`` is read as CSV.
SUFFIXES = {".csv": "csv", ".txt": "csv", ".json": "json", ".npy": "npy"}


def read_table(
    path: str | os.PathLike,
    *,
    what: str,
    keys: tuple[str, ...],
    max_ndim: int = 2,
    csv: bool = True,
    error: type[Exception] = ValueError,
) -> Float[np.ndarray, "*shape"]:
    """A non-empty, finite float64 array ``A`` with ``1 <= A.ndim <= max_ndim``, read from ``path``.

    The format follows the suffix (case-insensitive):

    * ``.csv`` / ``.txt`` (unless ``csv=False``): UTF-8 text, optionally starting with
      a byte-order mark, without NUL bytes. Everything after ``#`` on a line is a
      comment; blank lines are skipped. Each remaining line is one row of
      comma-separated numbers (Python ``float`` syntax); all rows have the same
      number ``d`` of cells. The first such line may instead be a header, a line
      in which no cell is a number; it is skipped. Result: shape ``(N, d)``.
    * ``.json``: UTF-8 text (a byte-order mark is allowed) holding either nested
      lists or an object whose value under the first of ``keys`` that it has is
      the nested lists. The lists are rectangular, nested at most ``max_ndim``
      deep, and their leaves are JSON numbers (not ``true``/``false``/``null``),
      finite after conversion to float64. Result: the lists' shape.
    * ``.npy``: a NumPy ``.npy`` file (``allow_pickle=False``) of an integer or
      floating dtype (not bool, complex, string, structured or object) with at
      most ``max_ndim`` dimensions; converted to float64, every entry finite.

    A size-0 array or a bare number (0-d) is rejected in every format.

    Args:
        path: the file.
        what: plural noun for the rows (``"vertices"``, ``"samples"``) used in messages.
        keys: the keys accepted in a JSON object, in order of preference.
        max_ndim: the largest rank accepted.
        csv: whether ``.csv``/``.txt`` is accepted (``False`` for ranks CSV cannot hold).
        error: exception class raised for every problem.

    Raises:
        error: a one-line message that names ``path`` (and the line or entry where
            the problem is).
    """
    path = Path(path)
    if not path.exists():
        raise error(f"{path}: no such file")
    if not path.is_file():
        raise error(f"{path}: not a file")
    suffix = path.suffix.lower()
    kind = SUFFIXES.get(suffix)
    if kind is None:
        raise error(f"{path}: unknown format {suffix or '(no suffix)'}; use .csv, .json or .npy")
    if kind == "csv" and not csv:
        raise error(f"{path}: {what} are read from .npy or .json, not {suffix} (CSV holds only flat tables)")
    try:
        if kind == "npy":
            return _read_npy(path, what, max_ndim, error)
        # utf-8-sig: a spreadsheet's byte-order mark must not become part of the first cell
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise error(f"cannot read {path}: not a text {kind.upper()} file (binary data?)") from None
    except OSError as err:
        raise error(f"cannot read {path}: {err.strerror or type(err).__name__}") from None
    if kind == "csv":
        return _read_csv(path, text, what, error)
    return _read_json(path, text, what, keys, max_ndim, error)


def _entry(index: tuple[int, ...]) -> str:
    return f"entry {index[0]}" if len(index) == 1 else f"entry {index}"


#: A CSV cell's number: ASCII decimal digits with an optional exponent, or a word of NaN/inf
#: (read so as to be rejected as not finite). Python's ``float`` takes more, silently:
#: ``"1_0"`` as 10, other scripts' digits (``"\u0661"`` as 1).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:nan|inf|infinity)", re.IGNORECASE)


def _number(cell: str) -> float | None:
    """The value of a CSV cell, or ``None`` if it is not a number."""
    return float(cell) if _NUMBER.fullmatch(cell) else None


def _is_number(cell: str) -> bool:
    return _number(cell) is not None


def decimal(text: str) -> float:
    """A number written as in a CSV cell: the ``type`` of the commands' numeric options.

    Raises:
        ValueError: ``text`` is no such number (argparse reports it as invalid).
    """
    value = _number(text.strip())
    if value is None:
        raise ValueError(f"not a decimal number: {text!r}")
    return value


def _read_csv(path: Path, text: str, what: str, error: type[Exception]) -> np.ndarray:
    if "\x00" in text:
        raise error(f"cannot read {path}: not a text CSV file (contains NUL bytes)")
    rows: list[list[float]] = []
    first = True
    width_line = 0
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        if first:
            first = False
            # Only a first line without any number is a header: a typo in the first
            # data row must be reported, not silently drop that row.
            if not any(_is_number(c) for c in cells):
                continue
        row = []
        for cell in cells:
            value = _number(cell)
            if value is None:
                raise error(f"{path}:{number}: not a row of numbers: {cell[:40]!r} is not a number")
            if not math.isfinite(value):
                raise error(f"{path}:{number}: {cell[:40]!r} is not finite (no NaN/inf)")
            row.append(value)
        if rows and len(row) != len(rows[0]):
            raise error(f"{path}:{number}: rows have different numbers of columns "
                        f"({len(row)} here, {len(rows[0])} on line {width_line})")
        if not rows:
            width_line = number
        rows.append(row)
    if not rows:
        raise error(f"{path}: no {what} found (no data rows)")
    return np.asarray(rows, dtype=np.float64)


def _read_json(path: Path, text: str, what: str, keys: tuple[str, ...], max_ndim: int,
               error: type[Exception]) -> np.ndarray:
    try:
        data: Any = json.loads(text)
    except json.JSONDecodeError as err:
        raise error(f"cannot read {path}: malformed JSON ({err.msg} at line {err.lineno})") from None
    except RecursionError:  # the decoder recurses per nesting level
        raise error(f"cannot read {path}: JSON nested too deeply") from None
    if isinstance(data, dict):
        found = [k for k in keys if k in data]
        if not found:
            if not keys:
                raise error(f"{path}: expected a JSON list of {what}, not an object")
            if len(keys) == 1:
                raise error(f"{path}: JSON object has no {keys[0]!r} key")
            raise error(f"{path}: JSON object has none of the keys {', '.join(keys)}")
        data = data[found[0]]
    if not isinstance(data, list):
        raise error(f"{path}: expected a non-empty list of {what}, got {json.dumps(data)[:40]}")
    # The shape is read along the first elements, then every node is checked
    # against it without recursion (deep nesting must not overflow the stack).
    shape: list[int] = []
    node: Any = data
    while isinstance(node, list):
        if len(shape) == max_ndim:
            raise error(f"{path}: {what} nested too deeply (more than {max_ndim} levels of lists)")
        shape.append(len(node))
        if not node:
            break
        node = node[0]
    rank = len(shape)
    stack: list[tuple[tuple[int, ...], Any]] = [((), data)]
    while stack:
        index, node = stack.pop()
        depth = len(index)
        if depth < rank:
            if not isinstance(node, list):
                raise error(f"{path}: not a rectangular numeric array: {_entry(index)} is "
                            f"{json.dumps(node)[:40]}, expected a list of {shape[depth]}")
            if len(node) != shape[depth]:
                raise error(f"{path}: not a rectangular numeric array: rows have different lengths "
                            f"({_entry(index)} has {len(node)}, expected {shape[depth]})")
            stack.extend(((*index, i), x) for i, x in reversed(list(enumerate(node))))
            continue
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            raise error(f"{path}: {_entry(index)} is {json.dumps(node)[:40]}, not a number")
        try:
            value = float(node)
        except OverflowError:
            raise error(f"{path}: {_entry(index)} is too large for a float") from None
        if not math.isfinite(value):
            raise error(f"{path}: {_entry(index)} is not finite (no NaN/inf)")
    array = np.asarray(data, dtype=np.float64)
    if array.size == 0:
        raise error(f"{path}: expected a non-empty list of {what}, got shape {array.shape}")
    return array


def _read_npy(path: Path, what: str, max_ndim: int, error: type[Exception]) -> np.ndarray:
    fmt = np.lib.format
    with path.open("rb") as f:
        try:
            version = fmt.read_magic(f)
            # Compare the declared size with the file before reading: a forged header
            # must not make NumPy allocate terabytes.
            read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, _, dtype = read_header(f)
            declared = math.prod(shape) * dtype.itemsize
            available = path.stat().st_size - f.tell()
            if declared > available:
                raise ValueError(f"data truncated: header declares {declared} bytes, file has {available}")
            f.seek(0)
            array = fmt.read_array(f, allow_pickle=False)
        except (ValueError, TypeError, SyntaxError, EOFError, UnicodeDecodeError) as err:
            reason = (str(err).splitlines() or [type(err).__name__])[0][:80]
            raise error(f"cannot read {path}: not a valid .npy file ({reason})") from None
    if array.dtype.kind not in "iuf":
        raise error(f"{path}: expected a numeric array of reals, got dtype {array.dtype}")
    if array.ndim > max_ndim:
        raise error(f"{path}: {what} must have at most {max_ndim} dimensions, got shape {array.shape}")
    if array.size == 0 or array.ndim == 0:
        raise error(f"{path}: expected a non-empty array of {what}, got shape {array.shape}")
    # Conversion first: float128 or huge integers can overflow to inf in float64.
    with np.errstate(over="ignore"):
        values = array.astype(np.float64)
    bad = ~np.isfinite(values)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise error(f"{path}: {_entry(where)} is not finite (no NaN/inf)")
    return values
