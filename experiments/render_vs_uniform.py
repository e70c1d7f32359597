"""Adaptive subdivision (BD85) versus uniform parameter sampling of Beta2-spline curves.

For each sample curve and tolerance eps:

* adaptive: ``render_curve(..., flatness="chord")``: its segment count, certified bound,
  and measured error;
* uniform: ``N`` equal steps of the global parameter over ``[0, n - 3]``; the smallest
  ``N`` whose measured error is at most the adaptive's *measured* error (same accuracy),
  and the smallest ``N`` within ``eps`` (same guarantee level), both by doubling then
  bisection on ``N``.

Error of a polyline whose vertices are curve points ``Q(t_k)``: the largest Hausdorff
distance between an arc ``Q([t_k, t_{k+1}])`` and its chord, which equals the largest
distance of the arc to the chord segment (the arc's projection onto the chord sweeps it,
see :mod:`betaverify.render.subdivision`); measured with 64 samples per arc. The error
of uniform sampling is not exactly monotone in ``N``; bisection returns an ``N`` with
``error(N) <= target < error(N')`` for the ``N'`` it last rejected.

Run:  .venv/bin/python experiments/render_vs_uniform.py
"""

from __future__ import annotations

import numpy as np

from betaverify.render import evaluate_curve, render_curve, sample_curves

SAMPLES_PER_ARC = 64
EPSILONS = (1e-2, 1e-3, 1e-4)


def polyline_error(vertices: np.ndarray, beta2: float, params: np.ndarray) -> float:
    """Largest arc-to-chord distance over the pieces ``[params[k], params[k+1]]``."""
    s = np.linspace(0.0, 1.0, SAMPLES_PER_ARC + 1)
    t0, t1 = params[:-1, None], params[1:, None]
    q = evaluate_curve(vertices, beta2, t0 + (t1 - t0) * s)
    a, b = q[:, :1], q[:, -1:]
    ab = b - a
    den = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    lam = np.clip(np.sum((q - a) * ab, axis=-1) / den, 0.0, 1.0)
    return float(np.linalg.norm(q - (a + lam[..., None] * ab), axis=-1).max())


def uniform_error(vertices: np.ndarray, beta2: float, n: int) -> float:
    return polyline_error(vertices, beta2, np.linspace(0.0, len(vertices) - 3, n + 1))


def uniform_count(vertices: np.ndarray, beta2: float, target: float) -> int:
    """Smallest ``N`` (by doubling, then bisection) with ``uniform_error(N) <= target``."""
    hi = max(1, len(vertices) - 3)
    while uniform_error(vertices, beta2, hi) > target:
        hi *= 2
        if hi > 1 << 22:
            raise RuntimeError(f"uniform sampling did not reach {target:g}")
    lo = hi // 2  # error(lo) > target, or lo == 0
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if uniform_error(vertices, beta2, mid) <= target:
            hi = mid
        else:
            lo = mid
    return hi


def main() -> None:
    header = ("curve", "eps", "adaptive", "bound", "measured", "uniform@measured", "ratio", "uniform@eps", "ratio")
    rows = []
    for name, (vertices, beta2) in sample_curves().items():
        for eps in EPSILONS:
            poly = render_curve(vertices, beta2, eps, flatness="chord")
            measured = polyline_error(vertices, beta2, poly.params)
            same = uniform_count(vertices, beta2, measured)
            at_eps = uniform_count(vertices, beta2, eps)
            rows.append((name, f"{eps:g}", str(poly.segments), f"{poly.max_bound:.2e}", f"{measured:.2e}",
                         str(same), f"{same / poly.segments:.2f}", str(at_eps), f"{at_eps / poly.segments:.2f}"))
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(header)]
    line = lambda cells: "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths)) + " |"  # noqa: E731
    print(line(header))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        print(line(r))
    print("\nadaptive = segments of BD85 subdivision (chord flatness, Fig. 7 with the chord segment);")
    print("uniform@measured = uniform steps reaching the adaptive's measured error; uniform@eps = reaching eps.")
    print("ratio > 1: uniform sampling needs more segments than adaptive subdivision.")


if __name__ == "__main__":
    main()
