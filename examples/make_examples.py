"""Write the example data files of this folder (the README's commands run on them).

    python examples/make_examples.py

Deterministic: fixed seeds, fixed font (DejaVu Sans, shipped with matplotlib), numbers
written with 12 significant digits (so last-bit differences of sin/cos between machines
do not change the files). NumPy and matplotlib only. Files, written next to this script:

- ``arc.txt``: an open 3/4 circle arc (radius 1, angles 0 .. 3 pi / 2), 200 points at
  equal angle steps, whitespace separated, one ``# `` comment line;
- ``circle.csv``: a closed circle (radius 1), 240 points at equal angle steps (the first
  point not repeated), header ``x,y``;
- ``glyph.svg``: the outer contour of the letter "S" of DejaVu Sans
  (``matplotlib.textpath.TextPath``, size 10) as one closed path of absolute ``M``, ``L``,
  ``Q`` commands and ``Z``, in the font's own coordinates (y up: a browser, whose SVG y
  axis points down, shows the S upside down; ``betaverify fit`` reads the coordinates as
  written, so its plot shows it upright);
- ``glyph_noisy.txt``: 300 points at equal arc length along that contour (its quadratic
  Beziers evaluated densely), plus Gaussian noise of sigma = 0.5 % of the contour's size
  (the larger side of its bounding box), seed 0, whitespace separated;
- ``polygon.csv``: a control polygon of 8 2-D vertices (a wave), header ``x,y``, for
  ``betaverify render``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.font_manager import FontProperties
from matplotlib.path import Path as MplPath
from matplotlib.textpath import TextPath

HERE = Path(__file__).resolve().parent
FMT = "%.12g"
GLYPH, GLYPH_SIZE, GLYPH_SAMPLES, GLYPH_NOISE, SEED = "S", 10.0, 300, 0.005, 0


def arc(count: int = 200) -> np.ndarray:
    angle = np.linspace(0.0, 1.5 * np.pi, count)
    return np.stack([np.cos(angle), np.sin(angle)], axis=1)


def circle(count: int = 240) -> np.ndarray:
    angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    return np.stack([np.cos(angle), np.sin(angle)], axis=1)


def glyph_contour(char: str = GLYPH) -> list[tuple[str, np.ndarray]]:
    """The longest closed contour of ``char``: ``[("M", p0), ("L", p1) | ("Q", (c, p1)), ...]``,
    its last point the first one (the contour ends where it began; SVG closes it with Z)."""
    path = TextPath((0, 0), char, size=GLYPH_SIZE, prop=FontProperties(family="DejaVu Sans"))
    contours, current = [], None
    i, codes, vertices = 0, path.codes, path.vertices
    while i < len(codes):
        code = codes[i]
        if code == MplPath.MOVETO:
            current = [("M", vertices[i])]
            i += 1
        elif code == MplPath.LINETO:
            current.append(("L", vertices[i]))
            i += 1
        elif code == MplPath.CURVE3:
            current.append(("Q", vertices[i : i + 2]))
            i += 2
        elif code == MplPath.CURVE4:
            current.append(("C", vertices[i : i + 3]))
            i += 3
        elif code == MplPath.CLOSEPOLY:
            contours.append(current)
            current = None
            i += 1
        else:  # STOP
            i += 1
    return max(contours, key=len)


def _end(command: tuple[str, np.ndarray]) -> np.ndarray:
    kind, points = command
    return points if kind in ("M", "L") else points[-1]


def glyph_svg(contour) -> str:
    """One closed ``<path>`` of absolute commands, without transforms or a DOCTYPE."""
    def xy(p):
        return f"{FMT % p[0]} {FMT % p[1]}"

    start = _end(contour[0])
    parts = [f"M {xy(start)}"]
    for index, (kind, points) in enumerate(contour[1:], start=1):
        last = index == len(contour) - 1
        if kind == "L":
            if last and np.allclose(points, start):
                continue  # Z draws the closing line
            parts.append(f"L {xy(points)}")
        else:
            parts.append(f"{kind} " + " ".join(xy(p) for p in points))
    parts.append("Z")
    everything = np.array([_end(c) for c in contour])
    lo, hi = everything.min(axis=0) - 0.5, everything.max(axis=0) + 0.5
    d = " ".join(parts)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{FMT % lo[0]} {FMT % lo[1]} '
        f'{FMT % (hi[0] - lo[0])} {FMT % (hi[1] - lo[1])}">\n'
        f'  <!-- outer contour of the letter "{GLYPH}", DejaVu Sans, matplotlib TextPath size {GLYPH_SIZE:g}; '
        "font coordinates (y up) -->\n"
        f'  <path d="{d}" fill="none" stroke="black" stroke-width="0.05"/>\n'
        "</svg>\n"
    )


def dense_polyline(contour, per_segment: int = 256) -> np.ndarray:
    """The contour evaluated at ``per_segment`` equal parameter steps per Bezier segment."""
    points = [_end(contour[0])[None, :]]
    here = points[0][0]
    u = np.linspace(0.0, 1.0, per_segment + 1)[1:, None]
    for kind, ctrl in contour[1:]:
        if kind == "L":
            points.append(here + u * (ctrl - here))
        elif kind == "Q":
            c, end = ctrl
            points.append((1 - u) ** 2 * here + 2 * u * (1 - u) * c + u**2 * end)
        else:
            c1, c2, end = ctrl
            points.append((1 - u) ** 3 * here + 3 * u * (1 - u) ** 2 * c1 + 3 * u**2 * (1 - u) * c2 + u**3 * end)
        here = points[-1][-1]
    line = np.concatenate(points)
    if not np.allclose(line[-1], line[0]):
        line = np.concatenate([line, line[:1]])  # the closing line
    return line


def glyph_noisy(contour, count: int = GLYPH_SAMPLES) -> np.ndarray:
    line = dense_polyline(contour)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
    target = np.linspace(0.0, s[-1], count, endpoint=False)
    samples = np.stack([np.interp(target, s, line[:, k]) for k in range(2)], axis=1)
    size = float(np.max(line.max(axis=0) - line.min(axis=0)))
    rng = np.random.default_rng(SEED)
    return samples + rng.normal(scale=GLYPH_NOISE * size, size=samples.shape), size


def polygon() -> np.ndarray:
    x = np.arange(8, dtype=float)
    y = np.array([0.0, 1.5, -0.5, 2.0, 0.0, 2.5, 0.5, 1.0])
    return np.stack([x, y], axis=1)


def main() -> int:
    np.savetxt(HERE / "arc.txt", arc(), fmt=FMT,
               header="open 3/4 circle arc: radius 1, angles 0 .. 3 pi/2, 200 points (x y); examples/make_examples.py",
               comments="# ")
    np.savetxt(HERE / "circle.csv", circle(), fmt=FMT, delimiter=",", header="x,y", comments="")
    contour = glyph_contour()
    (HERE / "glyph.svg").write_text(glyph_svg(contour))
    noisy, size = glyph_noisy(contour)
    np.savetxt(HERE / "glyph_noisy.txt", noisy, fmt=FMT,
               header=f'{GLYPH_SAMPLES} points at equal arc length along the outer contour of "{GLYPH}" '
                      f"(DejaVu Sans, font size {GLYPH_SIZE:g}) + Gaussian noise sigma {GLYPH_NOISE * size:.4g} "
                      f"(0.5 % of its size {size:.4g}), seed {SEED}; examples/make_examples.py",
               comments="# ")
    np.savetxt(HERE / "polygon.csv", polygon(), fmt=FMT, delimiter=",", header="x,y", comments="")
    for name in ("arc.txt", "circle.csv", "glyph.svg", "glyph_noisy.txt", "polygon.csv"):
        print(HERE / name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
