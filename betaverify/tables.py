"""One strict reader for the numeric tables the commands take from files.

``betaverify render`` (control vertices, control graphs) and ``betaverify fit``
(samples, vertices, parameters) read their arrays with :func:`read_table` and
then check the shape they need. Only the standard library and NumPy are imported
here: starting the CLI must not import JAX.
"""

from __future__ import annotations

import codecs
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

#: Suffix (lower case) -> format. ``.txt``, ``.dat`` and ``.tsv`` are text tables read
#: like ``.csv`` (the separator is detected per file, see :func:`read_table`).
SUFFIXES = {".csv": "csv", ".txt": "csv", ".dat": "csv", ".tsv": "csv", ".json": "json", ".npy": "npy"}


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

    * ``.csv`` / ``.txt`` / ``.dat`` / ``.tsv`` (unless ``csv=False``): a text table,
      read as bytes. It holds no NUL byte and no other control byte than tab, LF,
      VT, FF and CR (a file that does is binary); a leading UTF-8 byte-order mark is
      ignored. Lines end at LF, CR or CRLF. Everything from ``#`` to the end of a
      line is a comment, in any encoding (the line is cut at the byte ``#`` before
      it is decoded); lines that are then blank are skipped. Each remaining line is
      one row of ``d`` cells, the same ``d`` on every row. A cell is an ASCII
      decimal number (digits, optional sign, point and exponent; ``nan``/``inf``
      are read only to be rejected as not finite). The separator is detected once,
      from the first data row: a comma if it has one, else ``;`` if it has one,
      else whitespace (a run of spaces and/or tabs, as ``numpy.savetxt`` writes
      by default); a first data row of one cell fixes no separator (then every row
      has one cell). Every other row uses the same separator: a row that has
      another one between its numbers (a ``;`` in a comma file, a comma or a
      number-space-number cell in a ``;`` file, ...) is an error naming the line.
      Spaces and tabs around a cell, and at either end of a line, are ignored.
      The first non-blank line may instead be a header, a line in which no cell
      (split at its own separator, by the rule above) is a number; it may be in
      any encoding and is skipped. Result: shape ``(N, d)``.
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
        raise error(f"{path}: unknown format {suffix or '(no suffix)'}; use .csv, .json or .npy "
                    "(or a .txt, .dat or .tsv table)")
    if kind == "csv" and not csv:
        raise error(f"{path}: {what} are read from .npy or .json, not {suffix} (CSV holds only flat tables)")
    try:
        if kind == "npy":
            return _read_npy(path, what, max_ndim, error)
        if kind == "csv":
            # Bytes, not text: comments and a header may be in any encoding (see _read_csv).
            data = path.read_bytes()
        else:
            # utf-8-sig: a byte-order mark must not make the JSON malformed
            text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise error(f"cannot read {path}: not a text {kind.upper()} file (binary data?)") from None
    except OSError as err:
        raise error(f"cannot read {path}: {err.strerror or type(err).__name__}") from None
    if kind == "csv":
        return _read_csv(path, data, what, error)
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


#: Control bytes that no text table holds (tab, LF, VT, FF and CR are allowed). Since a
#: table's comments and header may be in any encoding, these bytes, not a failed UTF-8
#: decoding, are what tells a binary file (an image, an archive) from text.
_CONTROL = re.compile(rb"[\x00-\x08\x0e-\x1f\x7f]")

#: The whitespace separator: a run of spaces and/or tabs.
_BLANKS = re.compile(r"[ \t]+")

_SEPARATOR_NAMES = {",": "commas", ";": "semicolons", " ": "whitespace"}


def _separator(line: str) -> str | None:
    """The separator a stripped, non-empty line uses by itself: ``","``, ``";"``,
    ``" "`` (whitespace) or ``None`` (one cell)."""
    if "," in line:
        return ","
    if ";" in line:
        return ";"
    return " " if _BLANKS.search(line) else None


def _cells(line: str, sep: str | None) -> list[str]:
    if sep is None:
        return [line]
    if sep == " ":
        return _BLANKS.split(line)
    return [c.strip() for c in line.split(sep)]


def _read_csv(path: Path, data: bytes, what: str, error: type[Exception]) -> np.ndarray:
    if b"\x00" in data:
        raise error(f"cannot read {path}: not a text CSV file (contains NUL bytes)")
    control = _CONTROL.search(data)
    if control:
        raise error(f"cannot read {path}: not a text CSV file (binary data? control byte "
                    f"0x{control.group()[0]:02x} at byte {control.start()})")
    if data.startswith(codecs.BOM_UTF8):
        # a spreadsheet's byte-order mark must not become part of the first cell
        data = data[len(codecs.BOM_UTF8):]
    rows: list[list[float]] = []
    first = True
    sep: str | None = None  # the file's separator, fixed by the first data row
    width_line = 0
    # bytes.splitlines ends lines at LF, CR and CRLF only: in a non-UTF-8 comment a
    # byte such as 0x85 (NEL in Latin-1) is a character, not a line break.
    for number, raw in enumerate(data.splitlines(), 1):
        # Cut the comment off before decoding: it may be in any encoding. Data rows
        # must be ASCII numbers, so decoding the rest with "replace" loses nothing a
        # row could hold (a header may be in any encoding: it is skipped unread).
        line = raw.split(b"#", 1)[0].decode("utf-8", errors="replace").strip()
        if not line:
            continue
        own = _separator(line)
        if first:
            first = False
            # Only a first line without any number is a header: a typo in the first
            # data row must be reported, not silently drop that row.
            if not any(_is_number(c) for c in _cells(line, own)):
                continue
        if not rows:
            sep, width_line = own, number
        elif sep is not None and own is not None and own != sep:
            raise error(f"{path}:{number}: mixed separators: {_SEPARATOR_NAMES[own]} here, "
                        f"{_SEPARATOR_NAMES[sep]} on line {width_line} (use one separator throughout)")
        cells = _cells(line, own if sep is None else sep)
        if sep == "," and ";" in line:
            raise error(f"{path}:{number}: mixed separators: commas and semicolons on one line "
                        "(use one separator throughout; decimal commas are not read)")
        row = []
        for cell in cells:
            value = _number(cell)
            if value is None:
                if sep in (",", ";") and _BLANKS.search(cell) and all(map(_is_number, _BLANKS.split(cell))):
                    raise error(f"{path}:{number}: mixed separators: {_SEPARATOR_NAMES[sep]} and whitespace "
                                f"on one line ({cell[:40]!r} is two numbers; use one separator throughout)")
                raise error(f"{path}:{number}: not a row of numbers: {cell[:40]!r} is not a number")
            if not math.isfinite(value):
                raise error(f"{path}:{number}: {cell[:40]!r} is not finite (no NaN/inf)")
            row.append(value)
        if rows and len(row) != len(rows[0]):
            raise error(f"{path}:{number}: rows have different numbers of columns "
                        f"({len(row)} here, {len(rows[0])} on line {width_line})")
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
