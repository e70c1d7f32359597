"""Benchmark (#29 goal 4): every closed contour of the printable ASCII glyphs of DejaVu Sans.

Workload: the glyphs ``!`` .. ``~`` of DejaVu Sans (shipped with matplotlib) through
``matplotlib.textpath.TextPath``; every contour (``to_polygons``) resampled at ``--samples``
points of equal arc length, fitted as a *closed* continuously-shaped Beta-spline with
``--vertices`` cyclic control vertices: the start polygon is the least-squares closed cubic
B-spline (:func:`betaverify.fit.initial_polygon`) at chord-length parameters, and both
sides then fit the per-joint alphas on those vertices and parameters (known t), so they
solve the same problem:

* ours, one by one: :func:`betaverify.fit.fit_many` over all contours in one process (one
  compile per size bucket, then a solve each, with the active set and standard errors),
  timed with the compilation included ("first") and again warm;
* ours, batched: :func:`betaverify.fit.fit_batch`, the same solver loop as ``fit_many``
  (convergence tests, active set) on the contours side by side in vmapped slots;
* ours, on Dask: :func:`betaverify.fit.distributed.fit_distributed` on a ``LocalCluster`` of two
  single-threaded worker processes (this machine has two cores), the contours in two tasks;
  "first" includes each worker compiling into an empty cache, "warm" is a second call;
* scipy: a loop of ``least_squares(method="trf", jac="2-point")`` on the closed curve typed
  in NumPy from BB83 (E17, E26; the vertices wrap), with bounds ``alpha1 > 0, alpha2 >= 0``,
  one contour after another in one process.

* ours, batched in new processes: ``fit_batch`` in one process that compiles into an empty cache
  folder (the JAX compilation cache and the store of exported programs, as ``betaverify fit``
  keeps them), then in a second that finds them there.

Reported: contours, total time each (warm: the best of :data:`WARM_RUNS` calls, and so the
scipy loop), the ratio, and how far the two sides' rms differ.

    python experiments/bench_fit_glyphs.py [--samples 120] [--vertices 10] [--write]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from distributed import Client, LocalCluster
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.fit import FitOptions, fit_batch, initial_polygon  # noqa: E402
from betaverify.fit.distributed import fit_distributed  # noqa: E402
from betaverify.fit.many import fit_many  # noqa: E402
from experiments.bench_sections import write_section  # noqa: E402
from experiments.figures_fit import PRINTABLE, glyph_contours  # noqa: E402

def scipy_closed_alpha_fit(v: np.ndarray, p: np.ndarray, t: np.ndarray):
    """A user's closed-curve alpha fit: BB83's basis typed in NumPy, vertices wrapping."""
    n = len(v)

    def curve(a):
        a1, a2 = a[:n], a[n:]
        s = np.minimum(np.floor(t).astype(int), n - 1)
        u = t - s
        e = (s + 1) % n
        h = u**3 * (10 - 15 * u + 6 * u**2)
        b1 = a1[s] + (a1[e] - a1[s]) * h
        b2 = a2[s] + (a2[e] - a2[s]) * h
        d = 2 * b1**3 + 4 * b1**2 + 4 * b1 + b2 + 2
        w = np.stack([2 * b1**3 * (1 - u)**3,
                      2 * b1**3 * u * (u**2 - 3 * u + 3) + 2 * b1**2 * (u**3 - 3 * u**2 + 2)
                      + 2 * b1 * (u**3 - 3 * u + 2) + b2 * (2 * u**3 - 3 * u**2 + 1),
                      2 * b1**2 * u**2 * (3 - u) + 2 * b1 * u * (3 - u**2) + b2 * u**2 * (3 - 2 * u) + 2 * (1 - u**3),
                      2 * u**3], axis=1) / d[:, None]
        return np.einsum("kr,krx->kx", w, v[(s[:, None] + np.arange(4)) % n])

    sol = least_squares(lambda a: (curve(a) - p).ravel(), np.ones(2 * n), method="trf", jac="2-point",
                        bounds=(np.r_[np.full(n, 1e-9), np.zeros(n)], np.inf))
    return float(np.sqrt(np.mean(np.sum((curve(sol.x) - p) ** 2, axis=1))))


#: Warm runs of each side, of which the fastest is reported.
WARM_RUNS = 3


def glyph_problems(samples: int, vertices: int):
    """The contours with their start polygons and chord-length parameters, as both sides fit them."""
    shapes = glyph_contours(PRINTABLE, samples)
    starts = [initial_polygon(p, vertices, closed=True) for _, p in shapes]
    return shapes, [(v, p, t) for (_, p), (v, t) in zip(shapes, starts)]


def new_process_batch(samples: int, vertices: int, cache: str) -> tuple[float, int, np.ndarray]:
    """In a new process: seconds of one ``fit_batch`` of every contour (and the fits converged,
    and each rms), with the caches a
    ``betaverify fit`` uses (JAX's compilation cache and the store of exported programs) in
    ``cache``, as a later run on the same machine finds them."""
    child = (f"import sys, time, json; sys.path.insert(0, {str(ROOT)!r}); import numpy as np; "
             "from experiments.bench_fit_glyphs import glyph_problems; "
             "from betaverify.fit import FitOptions, fit_batch; "
             "from betaverify.fit.command import enable_compilation_cache; "
             f"enable_compilation_cache({cache!r}); _, problems = glyph_problems({samples}, {vertices}); "
             "stacked = [np.stack(x) for x in zip(*problems)]; start = time.perf_counter(); "
             "r = fit_batch(*stacked, options=FitOptions(closed=True)); "
             "print(json.dumps([time.perf_counter() - start, int(r.converged.sum()), r.rms.tolist()]))")
    done = subprocess.run([sys.executable, "-c", child], capture_output=True, text=True, check=True)
    seconds, converged, rms = json.loads(done.stdout.splitlines()[-1])
    return seconds, converged, np.array(rms)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=120)
    ap.add_argument("--vertices", type=int, default=10)
    ap.add_argument("--write", action="store_true", help="replace the Fit many curves section of reports/bench.md")
    args = ap.parse_args(argv)
    shapes, problems = glyph_problems(args.samples, args.vertices)
    options = FitOptions(closed=True)

    # "warm" is the best of WARM_RUNS calls after the first (this shared machine's load varies
    # from one second to the next), and so is the scipy loop's time.
    timings, results = {}, None
    for run in ("first", *["warm"] * WARM_RUNS):
        start = time.perf_counter()
        results = [r for _, r in fit_many(problems, options=options, errors="keep")]
        timings[run] = min(timings.get(run, np.inf), time.perf_counter() - start)
    stacked = [np.stack(x) for x in zip(*problems)]
    for run in ("batch first", *["batch warm"] * WARM_RUNS):
        start = time.perf_counter()
        batch = fit_batch(*stacked, options=options)
        timings[run] = min(timings.get(run, np.inf), time.perf_counter() - start)
    # New processes sharing a cache folder: the first compiles into it, the second finds every
    # program there (a later `betaverify fit` on the machine).
    with tempfile.TemporaryDirectory() as cache:
        timings["process empty cache"], _, _ = new_process_batch(args.samples, args.vertices, cache)
        timings["process warm cache"], process_converged, process_rms = new_process_batch(args.samples, args.vertices, cache)
    # Dask: two single-threaded worker processes on loopback, the contours split into two tasks of
    # their one bucket; "first" compiles in each worker (a fresh compilation cache), "warm" reuses them.
    with tempfile.TemporaryDirectory() as cache, LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster, \
            Client(cluster) as client:
        for run in ("dask first", "dask warm"):
            start = time.perf_counter()
            spread = dict(fit_distributed(problems, scheduler=client, options=options, errors="keep",
                                          batch_size=-(-len(problems) // 2), cache=cache))
            timings[run] = time.perf_counter() - start
    distributed_results = [spread[i] for i in range(len(problems))]
    for _ in range(WARM_RUNS):
        start = time.perf_counter()
        theirs = [scipy_closed_alpha_fit(v, p, t) for v, p, t in problems]
        timings["scipy"] = min(timings.get("scipy", np.inf), time.perf_counter() - start)
    ours = [r.rms if not isinstance(r, Exception) else np.nan for r in results]
    failed = sum(isinstance(r, Exception) for r in results)
    ratio = np.array(ours) / np.array(theirs)
    batch_ratio = batch.rms / np.array(theirs)
    spread_ratio = np.array([r.rms if not isinstance(r, Exception) else np.nan for r in distributed_results]) / np.array(theirs)
    lines = [
        f"Workload: every contour of the {len(PRINTABLE)} printable ASCII glyphs of DejaVu Sans ({len(shapes)} contours), "
        f"{args.samples} samples each, closed, {args.vertices} vertices from the least-squares closed B-spline, "
        "chord-length t; both sides fit the alphas on the same vertices and t. One process each, on a shared 2-core "
        f"machine (compare ratios). Warm: the best of {WARM_RUNS} calls on each side.",
        "",
        "| ours | contours | first (with compiles) | warm | scipy loop (trf, 2-point) | scipy / ours first | scipy / ours warm | rms ours / scipy (median, max) | converged |",
        "|---|---:|---:|---:|---:|---:|---:|---|---|",
        f"| one by one (fit_many) | {len(shapes)} | {timings['first']:.1f} s | {timings['warm']:.1f} s | {timings['scipy']:.1f} s | "
        f"{timings['scipy'] / timings['first']:.1f} | {timings['scipy'] / timings['warm']:.1f} | "
        f"{np.nanmedian(ratio):.3f}, {np.nanmax(ratio):.3f} | "
        f"{sum(not isinstance(r, Exception) and r.converged for r in results)} ({failed} not fitted) |",
        f"| batched (fit_batch, vmap) | {len(shapes)} | {timings['batch first']:.1f} s | {timings['batch warm']:.1f} s | "
        f"{timings['scipy']:.1f} s | {timings['scipy'] / timings['batch first']:.1f} | "
        f"{timings['scipy'] / timings['batch warm']:.1f} | {np.median(batch_ratio):.3f}, {np.max(batch_ratio):.3f} | "
        f"{int(batch.converged.sum())} |",
        f"| batched, in a new process with the caches on disk (empty, then warm) | {len(shapes)} | "
        f"{timings['process empty cache']:.1f} s | {timings['process warm cache']:.1f} s | {timings['scipy']:.1f} s | "
        f"{timings['scipy'] / timings['process empty cache']:.1f} | {timings['scipy'] / timings['process warm cache']:.1f} | "
        f"{np.median(process_rms / np.array(theirs)):.3f}, {np.max(process_rms / np.array(theirs)):.3f} | {process_converged} |",
        f"| Dask, 2 local workers (fit_distributed, 2 tasks) | {len(shapes)} | {timings['dask first']:.1f} s | "
        f"{timings['dask warm']:.1f} s | {timings['scipy']:.1f} s | {timings['scipy'] / timings['dask first']:.1f} | "
        f"{timings['scipy'] / timings['dask warm']:.1f} | {np.nanmedian(spread_ratio):.3f}, {np.nanmax(spread_ratio):.3f} | "
        f"{sum(not isinstance(r, Exception) and r.converged for r in distributed_results)} |",
    ]
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_section(ROOT / "reports" / "bench.md", table + "\n", title="Fit many curves", script="bench_fit_glyphs.py",
                      notes="fit many curves")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
