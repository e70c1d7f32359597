"""Samples of the one path drawn in an SVG file, equally spaced along it.

:func:`read_svg_path` reads the ``d`` attribute of the single ``<path>`` element of an
``.svg`` file (a shape drawn in a vector editor) and returns points spaced equally in
arc length along it, for ``betaverify fit``. Coordinates are the path's own user
coordinates, as written in ``d`` (SVG's y axis points down; nothing is flipped).

Supported path data (SVG 1.1, "Paths"): the commands ``M L H V C Q Z`` and their
relative lowercase forms, repeated coordinate groups after a command letter (and the
implicit ``L``/``l`` after the first pair of an ``M``/``m``), numbers separated by
whitespace, one comma or nothing (``1-2`` and ``.5.5`` are two numbers each). One
subpath only, which may be closed by ``Z``. Everything else is refused with a one-line
error rather than read approximately: the smooth and arc commands ``S T A``, several
subpaths, ``transform`` attributes (and CSS transforms, nested ``<svg>`` viewports) on
the path or its ancestors, and any ``<!DOCTYPE``/``<!ENTITY`` declaration (so no
entity expansion or external entity can be triggered by the XML parser).

Only the standard library and NumPy are imported here: starting the CLI must not
import JAX.
"""

from __future__ import annotations

import math
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

__all__ = ["read_svg_path"]

_SVG_NS = "{http://www.w3.org/2000/svg}"

#: Pieces each Bézier segment is cut into (equal steps of its parameter) for the table
#: of arc length against parameter. Each piece's length is a 4-point Gauss-Legendre
#: integral of the speed, so the table is exact to rounding for any smooth segment.
_FLATTEN = 64

#: 4-point Gauss-Legendre nodes and weights on [-1, 1].
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)

#: Newton steps refining each sample's parameter within its piece of the table: linear
#: interpolation in the table alone leaves spacing errors of about 2e-3 (relative) at
#: 400 samples on a circle; two steps bring them to rounding level.
_NEWTON_STEPS = 2

#: An SVG path-data number (SVG 1.1 grammar: ASCII digits, optional sign, point, exponent).
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")

#: Command letter -> number of arguments per coordinate group.
_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "Q": 4, "Z": 0}
_UNSUPPORTED = {"S": "smooth cubic", "T": "smooth quadratic", "A": "elliptical arc"}

#: SVG path-data whitespace (SVG 1.1: space, tab, CR, LF; SVG 2 adds form feed).
_WSP = " \t\r\n\f"


def read_svg_path(path: str | os.PathLike, *, count: int = 400,
                  error: type[Exception] = ValueError) -> tuple[np.ndarray, bool]:
    """``count`` points equally spaced in arc length along the one path of an SVG file.

    The file must be a UTF-8 ``.svg`` document (without ``<!DOCTYPE``/``<!ENTITY``)
    whose root is ``<svg>`` and which holds exactly one ``<path>`` element (in the SVG
    namespace or none), with no ``transform`` on it or its ancestors. Its ``d`` is one
    subpath of ``M L H V C Q Z`` commands (absolute or relative), see the module
    docstring. Arc length is tabulated against the parameter of every Bézier segment
    at 64 equal parameter steps (each step's length integrated from the exact speed),
    the parameter of each sample is interpolated in that table and refined by Newton
    steps, and the sample is the segment's exact point there: successive samples are
    equally far apart along the path to about 1e-6 relative (a circle, 400 samples).

    Args:
        path: the ``.svg`` file.
        count: the number of samples, an integer >= 2.
        error: exception class raised for every problem.

    Returns:
        ``(samples, closed)``: a float64 array of shape ``(count, 2)`` and whether the
        subpath ends with ``Z``. Open path: the first and last samples are its two end
        points. Closed path: the samples are spaced over the whole loop, including the
        straight closing segment from the last point back to the first, starting at
        the first point, which is not repeated at the end.

    Raises:
        error: a one-line message naming ``path`` and the problem (bad ``count``,
            missing file, not UTF-8, not XML, DOCTYPE/ENTITY, no or several paths,
            transforms, malformed or unsupported path data, zero-length path).
    """
    path = Path(path)
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 2:
        raise error(f"{path}: the sample count must be an integer >= 2, got {count!r}")
    d = _path_data(path, error)
    segments, closed = _parse(d, lambda problem: error(f"{path}: path data: {problem}"))
    samples = _sample(segments, int(count), closed)
    if samples is None:
        raise error(f"{path}: the path has zero length")
    if not np.isfinite(samples).all():
        raise error(f"{path}: the path's coordinates are too large (its length is not finite)")
    return samples, closed


def _local(tag: object) -> str | None:
    """An element's tag without the SVG namespace, or ``None`` in any other namespace
    (comments and processing instructions have no string tag)."""
    if not isinstance(tag, str):
        return None
    if tag.startswith(_SVG_NS):
        return tag[len(_SVG_NS):]
    return None if tag.startswith("{") else tag


def _path_data(path: Path, error: type[Exception]) -> str:
    """The ``d`` attribute of the file's one ``<path>`` element, after every check of
    the document."""
    if path.suffix.lower() != ".svg":
        raise error(f"{path}: not an .svg file (SVG paths are read from .svg files)")
    if not path.exists():
        raise error(f"{path}: no such file")
    if not path.is_file():
        raise error(f"{path}: not a file")
    try:
        # utf-8-sig: a byte-order mark is allowed. The declared encoding, if any, is
        # ignored: ElementTree parses the decoded text.
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error(f"cannot read {path}: not UTF-8 text (byte {err.start})") from None
    except OSError as err:
        raise error(f"cannot read {path}: {err.strerror or type(err).__name__}") from None
    # Entities are the XML parser's only way to expand text or reach other files;
    # an SVG never needs them, so their declarations are refused before parsing.
    for word in ("<!DOCTYPE", "<!ENTITY"):
        if word.lower() in text.lower():
            raise error(f"{path}: {word} declarations are not allowed in an SVG (XML safety)")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise error(f"cannot read {path}: not well-formed XML ({err})") from None
    if _local(root.tag) != "svg":
        raise error(f"{path}: not an SVG document (the root element is <{root.tag}>, not <svg>)")
    found = [node for node in root.iter() if _local(node.tag) == "path"]
    if not found:
        raise error(f"{path}: no <path> element")
    if len(found) > 1:
        raise error(f"{path}: {len(found)} <path> elements; the file must hold exactly one")
    # A transform on the path or anywhere above it changes its coordinates: walk up
    # (a parent map, linear in the document, however deeply it nests).
    parents = {child: parent for parent in root.iter() for child in parent}
    node: ET.Element | None = found[0]
    while node is not None:
        name = _local(node.tag)
        # CSS property names are case-insensitive: style="Transform: ..." transforms too
        if "transform" in node.attrib or "transform" in node.get("style", "").lower():
            raise error(f"{path}: transforms are not supported (<{name}> has a transform); "
                        "apply them to the path's coordinates first")
        if name == "svg" and node is not root:
            raise error(f"{path}: a nested <svg> viewport around the path is not supported")
        node = parents.get(node)
    element = found[0]
    d = element.get("d")
    if d is None:
        raise error(f"{path}: the <path> element has no d attribute")
    if not d.strip(_WSP):
        raise error(f"{path}: the <path> element's d attribute is empty")
    return d


def _tokens(d: str, fail) -> list[tuple[str, str | float, int]]:
    """``(kind, value, position)`` for each command letter (``"cmd"``, the letter) and
    number (``"num"``, its value) of ``d``; ``position`` counts from 1.

    Separators follow the SVG grammar: whitespace anywhere, and at most one comma,
    only between two numbers.
    """
    tokens: list[tuple[str, str | float, int]] = []
    i, n = 0, len(d)
    comma = 0  # position of a comma still waiting for its number, 0 if none
    while i < n:
        c = d[i]
        if c in _WSP:
            i += 1
            continue
        if c == ",":
            if comma or not tokens or tokens[-1][0] != "num":
                raise fail(f"unexpected ',' at character {i + 1}")
            comma = i + 1
            i += 1
            continue
        if c.isascii() and c.isalpha():
            if comma:
                raise fail(f"unexpected ',' at character {comma}")
            upper = c.upper()
            if upper in _UNSUPPORTED:
                raise fail(f"unsupported command {c!r} ({_UNSUPPORTED[upper]}) at character {i + 1}; "
                           "use M, L, H, V, C, Q and Z")
            if upper not in _ARITY:
                raise fail(f"bad path data at character {i + 1}: {d[i:i + 12]!r} is neither a number "
                           "nor a command")
            tokens.append(("cmd", c, i + 1))
            i += 1
            continue
        match = _NUMBER.match(d, i)
        if not match:
            raise fail(f"bad number at character {i + 1}: {d[i:i + 12]!r}")
        value = float(match.group())
        if not math.isfinite(value):
            raise fail(f"number {match.group()[:20]!r} at character {i + 1} is too large")
        comma = 0
        tokens.append(("num", value, i + 1))
        i = match.end()
    if comma:
        raise fail(f"unexpected ',' at character {comma}")
    return tokens


def _parse(d: str, fail) -> tuple[list[np.ndarray], bool]:
    """The segments of ``d``'s one subpath as Bézier control points (arrays of shape
    ``(2, 2)`` for lines, ``(3, 2)`` quadratics, ``(4, 2)`` cubics), absolute, and
    whether it is closed (the closing line is the last segment).

    ``fail(problem)`` makes the exception to raise.
    """
    tokens = _tokens(d, fail)
    if not tokens:
        raise fail("no commands")
    if tokens[0][0] != "cmd" or str(tokens[0][1]).upper() != "M":
        raise fail(f"must start with M or m, not {_show(tokens[0])} at character {tokens[0][2]}")
    segments: list[np.ndarray] = []
    current = start = np.zeros(2)
    closed = False
    k = 0
    while k < len(tokens):
        _, letter, where = tokens[k]
        letter = str(letter)
        k += 1
        if closed:
            # After Z, any command starts a new subpath (at the start point, per the spec).
            raise fail(f"several subpaths ({letter!r} after Z at character {where}); only one is supported")
        upper, relative = letter.upper(), letter.islower()
        arity = _ARITY[upper]
        numbers: list[float] = []
        while k < len(tokens) and tokens[k][0] == "num":
            numbers.append(float(tokens[k][1]))
            k += 1
        if upper == "Z":
            if numbers:
                raise fail(f"numbers after {letter!r} at character {where} (Z takes none)")
            segments.append(np.array([current, start]))
            current, closed = start, True
            continue
        if not numbers:
            raise fail(f"{letter!r} at character {where} has no coordinates")
        if len(numbers) % arity:
            raise fail(f"{letter!r} at character {where} needs groups of {arity} numbers, got {len(numbers)}")
        for g in range(0, len(numbers), arity):
            args = np.array(numbers[g:g + arity])
            if upper == "M" and g == 0:
                if segments:
                    raise fail(f"several subpaths ({letter!r} at character {where} after drawing); "
                               "only one is supported")
                # The first m of a path is relative to (0, 0), i.e. absolute: current is 0 then.
                current = start = current + args if relative else args
                continue
            if upper in ("M", "L"):  # pairs after a moveto's first are implicit linetos
                end = current + args if relative else args
                segment = np.array([current, end])
            elif upper == "H":
                end = np.array([current[0] + args[0] if relative else args[0], current[1]])
                segment = np.array([current, end])
            elif upper == "V":
                end = np.array([current[0], current[1] + args[0] if relative else args[0]])
                segment = np.array([current, end])
            else:  # C or Q: every control point of a relative group is relative to its start
                points = args.reshape(-1, 2) + (current if relative else 0.0)
                segment = np.vstack([current, points])
                end = points[-1]
            segments.append(segment)
            current = end
    return segments, closed


def _show(token: tuple[str, str | float, int]) -> str:
    """A token as a message shows it."""
    return f"the number {token[1]:g}" if token[0] == "num" else repr(token[1])


def _bezier(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points ``(len(t), 2)`` of the Bézier curve with ``control`` points ``(k, 2)`` at
    parameters ``t`` (Bernstein form: exact at ``t = 0`` and ``t = 1``)."""
    degree = control.shape[0] - 1
    t = np.asarray(t, dtype=np.float64)[:, None]
    return sum(math.comb(degree, i) * (1 - t) ** (degree - i) * t ** i * control[i]
               for i in range(degree + 1))


def _speed(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``|B'(t)|`` of the Bézier curve ``control``: its hodograph is the Bézier curve
    of the scaled differences of the control points."""
    hodograph = (control.shape[0] - 1) * np.diff(control, axis=0)
    return np.hypot(*_bezier(hodograph, t).T)


def _arc(control: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Arc lengths of ``control`` from parameters ``a`` to ``b`` (arrays of one shape)."""
    mid, half = (a + b) / 2, (b - a) / 2
    nodes = mid[:, None] + half[:, None] * _GAUSS_X
    return half * (_speed(control, nodes.ravel()).reshape(nodes.shape) @ _GAUSS_W)


def _sample(segments: list[np.ndarray], count: int, closed: bool) -> np.ndarray | None:
    """``count`` points equally spaced in arc length, or ``None`` if the path has zero
    length (points of an infinite length are inf: the caller reports it)."""
    tables = []  # per segment of nonzero length: (control, parameters, cumulative lengths)
    with np.errstate(over="ignore", invalid="ignore"):
        for control in segments:
            # A line's arc length is linear in its parameter: its two ends are the table.
            t = np.linspace(0.0, 1.0, 2 if control.shape[0] == 2 else _FLATTEN + 1)
            s = np.concatenate([[0.0], np.cumsum(_arc(control, t[:-1], t[1:]))])
            if not s[-1] > 0 and np.isfinite(s[-1]):
                continue  # zero length (a line to the current point, a Z at the start)
            tables.append((control, t, s))
        if not tables:
            return None
        lengths = np.array([s[-1] for _, _, s in tables])
        ends = np.cumsum(lengths)
        total = ends[-1]
    if not np.isfinite(total):
        return np.full((count, 2), np.inf)
    # Closed: the start is not repeated, so the last target is one step before the end.
    targets = np.linspace(0.0, total, count, endpoint=not closed)
    # The segment each target falls in: the first whose end reaches it (the clip keeps
    # the final target in the last segment whatever the rounding in the cumsum).
    which = np.minimum(np.searchsorted(ends, targets, side="left"), len(tables) - 1)
    samples = np.empty((count, 2))
    for index, (control, t, s) in enumerate(tables):
        mask = which == index
        if not mask.any():
            continue
        local = targets[mask] - (ends[index] - lengths[index])
        piece = np.clip(np.searchsorted(s, local, side="right") - 1, 0, len(t) - 2)
        lo, hi = t[piece], t[piece + 1]
        u = np.interp(local, s, t)
        # Newton on "arc length from 0 to u = local", kept inside the piece (where the
        # length is monotonic); a zero speed (a cusp) leaves u where it is.
        for _ in range(_NEWTON_STEPS if control.shape[0] > 2 else 0):
            residual = s[piece] + _arc(control, lo, u) - local
            speed = _speed(control, u)
            step = np.divide(residual, speed, out=np.zeros_like(u), where=speed > 0)
            u = np.clip(u - step, lo, hi)
        samples[mask] = _bezier(control, u)
    # The ends are exact, not within rounding of the Newton steps.
    samples[0] = tables[0][0][0]
    if not closed:
        samples[-1] = tables[-1][0][-1]
    return samples
