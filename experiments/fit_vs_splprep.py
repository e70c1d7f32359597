"""Fit against splprep: betaverify.fit and scipy's least-squares parametric spline on the
same samples, side by side in one run.

Shapes (unit radius, 300 samples each, made here): a closed circle (equal angle steps,
the first point not repeated), an open 3/4 circle arc (equal angle steps), and an open
"S" of two unit semicircles (the upper one anticlockwise from the top, the lower one
clockwise, joined with a common tangent where the curvature changes sign; equal arc
length steps). Each noise-free and with Gaussian noise sigma = 0.02 (fixed seeds), for
control-point counts 8, 10 and 14.

* ours: ``fit_shape(count, samples, options=FitOptions(closed=...))``: the continuously-
  shaped Beta-spline (per-joint alpha1, alpha2, BB83 E26) on ``count`` control vertices,
  started from the least-squares uniform cubic B-spline at chord-length parameters, then
  shape and sample parameters fitted (the vertices stay at that start: no
  ``fit_vertices``). Its unknowns are the ``2 x joints`` alphas and the 300 parameters.
* scipy: ``splprep(k=3, task=-1, t=knots)``, FITPACK's weighted least-squares parametric
  spline on *given* knots (``per=1`` for the circle: a periodic spline; the data then
  repeat the first point at the end, as ``per`` requires). Its parameters are FITPACK's
  own chord-length ones, normalised to [0, 1], and are not changed by the fit; its
  knots are uniform in that parameter: open ``[0]*4 + interior + [1]*4`` with ``count - 4``
  interior knots (``count`` coefficients, a clamped spline: it interpolates its end
  coefficients), periodic with ``count`` spans (``count + 3`` coefficients of which the
  last 3 repeat the first 3: ``count`` distinct control points). Its unknowns are the
  control points. ``splprep`` rather than ``make_lsq_spline`` because it fits the periodic
  case on the same footing (``make_lsq_spline`` has no periodic option) and chooses the
  parameters itself, as a user calling it would. This is the problem betaverify's start
  solves (:mod:`betaverify.fit.start`), on clamped knots for an open curve; the difference
  between the columns is what fitting the shape and the parameters adds.

Both are measured by the same code (:func:`orthogonal_distances`): the *orthogonal*
distance of each sample to the fitted curve, not the residual at the fit's parameters:
nearest of 4096 points evaluated along the curve, then a golden-section search of the
squared distance within one grid step on either side (60 iterations). Times: ours the
first call in the process (which includes compiling when the problem's shape, i.e.
vertex count, sample count and open/closed, is new in the process, marked "compile") and
a second, warm call; scipy the best of 5.

"ours reported rms" is ``FitResult.rms``, the fit's own residual ``|Q(t_k) - P_k|`` at its
estimated parameters, on the curve it returns; the orthogonal rms can only be smaller or
equal (a difference beyond the search's precision would mean the fit reports residuals
of another curve: it did, for open curves, until the joint solve was kept inside the
parameter domain; see :mod:`betaverify.fit.core`).

    python experiments/fit_vs_splprep.py [--write]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import jax
import numpy as np
import scipy
from scipy.interpolate import splev, splprep

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.fit import FitOptions, fit_shape  # noqa: E402
from experiments.bench_sections import write_section  # noqa: E402

SAMPLES = 300
SIGMA = 0.02
COUNTS = (8, 10, 14)
SHAPES = ("circle", "arc", "S")
DENSE = 4096
GOLDEN_STEPS = 60
SCIPY_REPEATS = 5
TITLE, SCRIPT, NOTES = "Fit against splprep", "fit_vs_splprep.py", "fit against splprep"


def shape(name: str, noise: float, count: int = SAMPLES, seed: int = 0) -> tuple[np.ndarray, bool]:
    """``(samples (count, 2), closed)`` of a named shape, with Gaussian noise ``noise``
    (seed ``seed`` plus a fixed offset per shape)."""
    if name == "circle":
        angle = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
        points, closed = np.stack([np.cos(angle), np.sin(angle)], axis=1), True
    elif name == "arc":
        angle = np.linspace(0.0, 1.5 * np.pi, count)
        points, closed = np.stack([np.cos(angle), np.sin(angle)], axis=1), False
    elif name == "S":
        s = np.linspace(0.0, 2.0 * np.pi, count)  # arc length over two unit semicircles
        upper = s <= np.pi
        a_up = 0.5 * np.pi + s  # anticlockwise from the top (0, 2) to (0, 0), centre (0, 1)
        a_lo = 0.5 * np.pi - (s - np.pi)  # clockwise from (0, 0) to (0, -2), centre (0, -1)
        points = np.where(upper[:, None],
                          np.stack([np.cos(a_up), 1.0 + np.sin(a_up)], axis=1),
                          np.stack([np.cos(a_lo), -1.0 + np.sin(a_lo)], axis=1))
        closed = False
    else:
        raise ValueError(name)
    if noise:
        rng = np.random.default_rng(seed + 1000 * SHAPES.index(name))
        points = points + rng.normal(scale=noise, size=points.shape)
    return points, closed


# ---- the same distance code for both ------------------------------------------------

def orthogonal_distances(evaluate, lo: float, hi: float, closed: bool, points: np.ndarray,
                         dense: int = DENSE, steps: int = GOLDEN_STEPS) -> np.ndarray:
    """Distance of each of ``points`` (N, d) to the curve ``evaluate(t) -> (len(t), d)``,
    ``t`` in ``[lo, hi]`` (periodic for ``closed``): the nearest of ``dense`` evaluated
    points, refined by a golden-section search within one grid step on either side."""
    points = np.asarray(points, dtype=np.float64)
    period = hi - lo
    grid = np.linspace(lo, hi, dense, endpoint=not closed)
    step = grid[1] - grid[0]
    curve = np.asarray(evaluate(grid), dtype=np.float64)
    squared = ((points[:, None, :] - curve[None, :, :]) ** 2).sum(axis=2)
    nearest = np.argmin(squared, axis=1)
    best_grid = squared[np.arange(len(points)), nearest]

    def wrap(t):
        return lo + np.mod(t - lo, period) if closed else np.clip(t, lo, hi)

    def f(t):
        return ((np.asarray(evaluate(wrap(t)), dtype=np.float64) - points) ** 2).sum(axis=1)

    a, b = grid[nearest] - step, grid[nearest] + step
    if not closed:
        a, b = np.maximum(a, lo), np.minimum(b, hi)
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(steps):
        left = fc < fd  # the minimum is in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c_new, d_new = b - ratio * (b - a), a + ratio * (b - a)
        # one of the two interior points carries over
        c, d = np.where(left, c_new, d), np.where(left, c, d_new)
        fc, fd = np.where(left, f(c_new), fd), np.where(left, fc, f(d_new))
        # (both evaluated every time: vectorised over the samples)
    refined = f(0.5 * (a + b))
    return np.sqrt(np.minimum(np.minimum(refined, best_grid), np.minimum(fc, fd)))


def stats(distances: np.ndarray) -> tuple[float, float]:
    return float(np.sqrt(np.mean(distances**2))), float(distances.max())


# ---- ours ---------------------------------------------------------------------------

def ours_evaluator(result):
    curve = result.curve()

    def evaluate(t):
        with jax.enable_x64(True):
            return np.asarray(curve(np.asarray(t, dtype=np.float64)))

    return evaluate, 0.0, float(curve.num_segments)


def fit_ours(samples: np.ndarray, closed: bool, count: int):
    """``(result, first seconds, warm seconds)``: two identical calls."""
    options = FitOptions(closed=closed)
    t0 = time.perf_counter()
    fit_shape(count, samples, options=options)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = fit_shape(count, samples, options=options)
    return result, first, time.perf_counter() - t0


# ---- scipy --------------------------------------------------------------------------

def splprep_knots(count: int, closed: bool, k: int = 3) -> np.ndarray:
    """Knots on [0, 1] uniform in the parameter, for ``count`` control points (distinct
    ones, for a periodic spline). FITPACK with ``task=-1`` reads the interior knots
    ``t[k+1 : n-k-1]`` and sets the others itself; all are given consistently here."""
    if closed:
        spans = count
        inner = np.linspace(0.0, 1.0, spans + 1)  # t[k] .. t[k + spans]
        h = 1.0 / spans
        return np.concatenate([inner[0] - h * np.arange(k, 0, -1), inner, inner[-1] + h * np.arange(1, k + 1)])
    interior = np.linspace(0.0, 1.0, count - k + 1)[1:-1]  # count - 4 for k = 3
    return np.concatenate([np.zeros(k + 1), interior, np.ones(k + 1)])


def fit_scipy(samples: np.ndarray, closed: bool, count: int):
    """``(tck, u, distinct control points (count, d))`` of the least-squares splprep fit."""
    x = np.concatenate([samples, samples[:1]]) if closed else samples
    tck, u = splprep(x.T.copy(), k=3, task=-1, t=splprep_knots(count, closed), per=1 if closed else 0, quiet=1)
    t, c, k = tck
    coefficients = np.stack(c, axis=1)
    if closed:
        assert np.allclose(coefficients[:k], coefficients[-k:]), "periodic coefficients do not wrap"
        coefficients = coefficients[:-k]
    return tck, u, coefficients


def scipy_evaluator(tck):
    def evaluate(t):
        return np.stack(splev(np.asarray(t, dtype=np.float64), tck), axis=1)

    return evaluate, 0.0, 1.0


def time_scipy(samples: np.ndarray, closed: bool, count: int) -> float:
    best = np.inf
    for _ in range(SCIPY_REPEATS):
        t0 = time.perf_counter()
        fit_scipy(samples, closed, count)
        best = min(best, time.perf_counter() - t0)
    return best


# ---- the run ------------------------------------------------------------------------

def compare(name: str, noise: float, count: int, seen: set | None = None) -> dict:
    """One row: both fits of one case, measured by :func:`orthogonal_distances`."""
    samples, closed = shape(name, noise)
    key = (count, samples.shape[0], closed)
    new_shape = seen is not None and key not in seen
    if seen is not None:
        seen.add(key)
    result, first, warm = fit_ours(samples, closed, count)
    evaluate, lo, hi = ours_evaluator(result)
    ours_rms, ours_max = stats(orthogonal_distances(evaluate, lo, hi, closed, samples))
    tck, _, coefficients = fit_scipy(samples, closed, count)
    evaluate, lo, hi = scipy_evaluator(tck)
    scipy_rms, scipy_max = stats(orthogonal_distances(evaluate, lo, hi, closed, samples))
    return {
        "shape": name + (" (closed)" if closed else ""), "noise": noise, "count": count,
        "ours_points": result.vertices.shape[0], "scipy_points": coefficients.shape[0],
        "ours_rms": ours_rms, "ours_max": ours_max, "scipy_rms": scipy_rms, "scipy_max": scipy_max,
        "ratio": ours_rms / scipy_rms, "first": first, "compiled": new_shape, "warm": warm,
        "scipy_time": time_scipy(samples, closed, count),
        "termination": result.termination if result.converged else f"NOT converged: {result.termination}",
        "reported_rms": result.rms,
    }


def table(rows: list[dict]) -> str:
    lines = [
        f"Samples: {SAMPLES} per shape, unit radius, noise-free and Gaussian sigma = {SIGMA}; ours: "
        "`fit_shape(count, samples, options=FitOptions(closed=...))` (continuous alphas, parameters estimated, "
        "vertices from the least-squares cubic B-spline start); scipy: `splprep(k=3, task=-1, t=uniform knots)` "
        f"(`per=1` closed), the same number of control points. Distances: orthogonal, the same code for both; "
        "\"ours reported rms\" is `FitResult.rms`, at the fit's own parameters on the curve it returns. "
        f"scipy {scipy.__version__}, jax {jax.__version__}, on a shared 2-core machine.",
        "",
        "| shape | noise | control points | ours rms | ours max | ours reported rms | scipy rms | scipy max "
        "| rms ours/scipy | ours first call | ours warm | scipy (best of 5) | our termination |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        first = f"{r['first']:.1f} s" + (" (compile)" if r["compiled"] else "")
        lines.append(
            f"| {r['shape']} | {r['noise']:g} | {r['count']} | {r['ours_rms']:.3g} | {r['ours_max']:.3g} | "
            f"{r['reported_rms']:.3g} | "
            f"{r['scipy_rms']:.3g} | {r['scipy_max']:.3g} | {r['ratio']:.3g} | {first} | {r['warm']:.2f} s | "
            f"{r['scipy_time'] * 1e3:.2f} ms | {r['termination']} |"
        )
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help=f"write the table as the '{TITLE}' section of reports/bench.md")
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "bench.md", help="with --write: the file")
    args = ap.parse_args(argv)
    rows, seen = [], set()
    for name in SHAPES:
        for noise in (0.0, SIGMA):
            for count in COUNTS:
                row = compare(name, noise, count, seen)
                assert row["ours_points"] == row["scipy_points"] == count, row
                rows.append(row)
                print({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
    text = table(rows)
    print(text)
    if args.write:
        write_section(args.out, text, title=TITLE, script=SCRIPT, notes=NOTES)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
