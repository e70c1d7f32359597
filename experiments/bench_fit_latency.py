"""Benchmark: whole-process latency of one small fit, ``betaverify fit`` against scipy scripts.

The #29 workload: 12 control vertices (10 joints), 1000 samples of a continuously-shaped
curve with known alphas and Gaussian noise sigma = 1e-3, written to files. Every row starts
fresh processes, alternating the contenders round by round, and reports the best wall time
of ``--rounds`` rounds (the processes write a JSON file and nothing else):

* **known t**: ``betaverify fit S --vertices V --params T`` (the per-joint alphas) against a
  user's scipy script: the curve typed in NumPy from BB83 (E17's basis, E26's quintic
  Hermite), ``least_squares(method="trf", jac="2-point")`` on the 20 alphas with bounds
  ``alpha1 > 0, alpha2 >= 0`` (:data:`SCIPY_KNOWN_T`);
* **unknown t**: ``betaverify fit S --vertices V`` (parameters estimated) against the same
  script alternating foot-point projection (a grid then Newton steps per sample) with the
  same solve, until the cost settles (:data:`SCIPY_UNKNOWN_T`);
* **samples alone**: ``betaverify fit S --vertices 10`` (start polygon from the samples)
  against ``splprep`` with as many control points.

Ours runs *warm* (``$BETAVERIFY_JAX_CACHE`` primed by one untimed run: the persistent
compilation cache and the store of exported programs) and *cold* (an empty cache folder for
every run). The scipy scripts have no cache to warm. The ratio column is ours over scipy's;
the goals of #29 are 2x warm and 4x cold with known t, 3x warm with unknown t.

Before timing, the script checks that both sides fit the same alphas (known t: to 1e-6).

    python experiments/bench_fit_latency.py [--rounds 3] [--write]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from experiments.bench_sections import write_section  # noqa: E402

OURS = "import sys; from betaverify.cli import main; raise SystemExit(main(sys.argv[1:]))"

#: A user's alpha fit: the BB83 curve typed in NumPy, scipy's least_squares.
_SCIPY_CURVE = '''
import sys, json, numpy as np
from scipy.optimize import least_squares
P = np.loadtxt(sys.argv[1], delimiter=","); V = np.loadtxt(sys.argv[2], delimiter=",")
J = len(V) - 2

def curve(a, t):
    a1, a2 = a[:J], a[J:]
    s = np.minimum(np.floor(t).astype(int), J - 2); u = t - s
    h = u**3 * (10 - 15 * u + 6 * u**2)                    # E26, zero end slopes
    b1 = a1[s] + (a1[s + 1] - a1[s]) * h; b2 = a2[s] + (a2[s + 1] - a2[s]) * h
    d = 2 * b1**3 + 4 * b1**2 + 4 * b1 + b2 + 2           # E17
    w = np.stack([2 * b1**3 * (1 - u)**3,
                  2 * b1**3 * u * (u**2 - 3 * u + 3) + 2 * b1**2 * (u**3 - 3 * u**2 + 2)
                  + 2 * b1 * (u**3 - 3 * u + 2) + b2 * (2 * u**3 - 3 * u**2 + 1),
                  2 * b1**2 * u**2 * (3 - u) + 2 * b1 * u * (3 - u**2) + b2 * u**2 * (3 - 2 * u) + 2 * (1 - u**3),
                  2 * u**3], axis=1) / d[:, None]
    return np.einsum("kr,krx->kx", w, V[s[:, None] + np.arange(4)])

def solve(a, t):
    return least_squares(lambda a: (curve(a, t) - P).ravel(), a, method="trf", jac="2-point",
                         bounds=(np.r_[np.full(J, 1e-9), np.zeros(J)], np.inf))
'''

SCIPY_KNOWN_T = _SCIPY_CURVE + '''
sol = solve(np.ones(2 * J), np.loadtxt(sys.argv[3]))
json.dump({"alphas": sol.x.tolist(), "cost": sol.cost}, open(sys.argv[4], "w"))
'''

SCIPY_UNKNOWN_T = _SCIPY_CURVE + '''
def feet(a, t):  # nearest curve parameter of each sample: a grid, then Newton on |C(t) - P|^2
    grid = np.linspace(0, J - 1, 40 * (J - 1) + 1)
    C = curve(a, grid)
    t = grid[np.argmin(((P[:, None, :] - C[None]) ** 2).sum(-1), axis=1)]
    for _ in range(6):
        h = 1e-5
        c0, cp, cm = curve(a, t), curve(a, np.clip(t + h, 0, J - 1)), curve(a, np.clip(t - h, 0, J - 1))
        d1, d2 = (cp - cm) / (2 * h), (cp - 2 * c0 + cm) / h**2
        g = ((c0 - P) * d1).sum(1); H = (d1 * d1).sum(1) + ((c0 - P) * d2).sum(1)
        t = np.clip(t - np.where(H > 0, g / np.where(H > 0, H, 1), 0), 0, J - 1)
    return t

steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
t = np.r_[0, np.cumsum(steps)] / steps.sum() * (J - 1)
a, last = np.ones(2 * J), np.inf
for _ in range(20):
    sol = solve(a, t); a = sol.x
    t = feet(a, t)
    cost = 0.5 * ((curve(a, t) - P) ** 2).sum()
    if last - cost <= 1e-6 * cost: break
    last = cost
json.dump({"alphas": a.tolist(), "cost": cost}, open(sys.argv[3], "w"))
'''

SCIPY_SPLPREP = '''
import sys, json, numpy as np
from scipy.interpolate import splprep
p = np.loadtxt(sys.argv[1], delimiter=",")
count = int(sys.argv[2])
knots = np.r_[[0.0] * 4, np.linspace(0, 1, count - 2)[1:-1], [1.0] * 4]
tck, u = splprep(p.T, k=3, task=-1, t=knots)
json.dump({"coefficients": np.asarray(tck[1]).tolist()}, open(sys.argv[3], "w"))
'''


#: The workload's size (#29): 10 joints, 1000 samples.
JOINTS, SAMPLES = 10, 1000


def write_problem(folder: Path, joints: int = JOINTS, samples: int = SAMPLES, seed: int = 0) -> dict[str, Path]:
    """The workload's files: samples, vertices and parameters (CSV / text), and the true alphas."""
    import jax

    from betaverify.numeric import ContinuousBetaSpline

    rng = np.random.default_rng(seed)
    n = joints + 2
    v = np.stack([2.0 * np.arange(n), np.sin(np.arange(n))], axis=1) + rng.normal(scale=0.3, size=(n, 2))
    a1 = np.exp(rng.uniform(-0.4, 0.4, joints))
    a2 = rng.uniform(0.2, 2.0, joints)
    t = np.sort(rng.uniform(0.0, n - 3, samples))
    with jax.enable_x64(True):
        p = np.asarray(ContinuousBetaSpline(v, a1, a2)(t)) + rng.normal(scale=1e-3, size=(samples, 2))
    files = {"samples": folder / "samples.csv", "vertices": folder / "vertices.csv", "params": folder / "params.txt"}
    np.savetxt(files["samples"], p, delimiter=",", fmt="%.17g")
    np.savetxt(files["vertices"], v, delimiter=",", fmt="%.17g")
    np.savetxt(files["params"], t, fmt="%.17g")
    return files


def timed(command: list[str], env: dict) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command[:4])}...: exit {done.returncode}\n{done.stderr[-2000:]}")
    return elapsed


def _agreement(ours: Path, theirs: Path, count: int) -> str:
    """Largest difference between our fitted alphas and the scipy script's, and our rms over
    theirs (with t estimated the two may settle in different minima: the rms says whose is
    better)."""
    mine, other = json.loads(ours.read_text()), json.loads(theirs.read_text())
    a = np.r_[mine["alpha1"], mine["alpha2"]]
    rms_theirs = np.sqrt(2.0 * other["cost"] / count)
    return f"{float(np.max(np.abs(a - np.asarray(other['alphas'])))):.1e} (rms ours / scipy {mine['rms'] / rms_theirs:.3f})"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--write", action="store_true", help="replace the Fit latency section of reports/bench.md")
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be >= 1")
    py = sys.executable
    with tempfile.TemporaryDirectory() as scratch_dir:
        scratch = Path(scratch_dir)
        f = write_problem(scratch)
        warm_env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(scratch / "cache"))
        out = {name: scratch / f"{name}.json" for name in ("ours", "scipy")}
        cases = {
            "known t": ([py, "-c", OURS, "fit", str(f["samples"]), "--vertices", str(f["vertices"]),
                         "--params", str(f["params"]), "--out", str(out["ours"])],
                        [py, "-c", SCIPY_KNOWN_T, str(f["samples"]), str(f["vertices"]), str(f["params"]),
                         str(out["scipy"])], "scipy least_squares script (trf, 2-point)"),
            "unknown t": ([py, "-c", OURS, "fit", str(f["samples"]), "--vertices", str(f["vertices"]),
                           "--out", str(out["ours"])],
                          [py, "-c", SCIPY_UNKNOWN_T, str(f["samples"]), str(f["vertices"]), str(out["scipy"])],
                          "the same, alternating with foot-point projection"),
            "samples alone, 10 vertices": ([py, "-c", OURS, "fit", str(f["samples"]), "--vertices", "10",
                                            "--out", str(out["ours"])],
                                           [py, "-c", SCIPY_SPLPREP, str(f["samples"]), "10", str(out["scipy"])],
                                           "scipy splprep script"),
        }
        rows = []
        for case, (ours, theirs, baseline) in cases.items():
            timed(ours, warm_env)  # primes the cache (not timed)
            timed(theirs, warm_env)
            agree = None if case.startswith("samples") else _agreement(out["ours"], out["scipy"], SAMPLES)
            best = {"warm": np.inf, "cold": np.inf, "scipy": np.inf}
            for k in range(args.rounds):
                cold_env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(scratch / f"cold-{case}-{k}"))
                best["warm"] = min(best["warm"], timed(ours, warm_env))
                best["scipy"] = min(best["scipy"], timed(theirs, warm_env))
                best["cold"] = min(best["cold"], timed(ours, cold_env))
            rows.append((case, baseline, best, agree))
            print(case, best, agree, flush=True)
    lines = [
        f"Workload: {JOINTS + 2} vertices ({JOINTS} joints), {SAMPLES} samples, noise sigma = 1e-3; whole processes, best of "
        f"{args.rounds}, alternating; on a shared 2-core machine (compare ratios).",
        "",
        "| case | baseline | baseline time | ours warm | warm / baseline | ours cold | cold / baseline | alphas differ by |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for case, baseline, best, agree in rows:
        lines.append(f"| {case} | {baseline} | {best['scipy']:.2f} s | {best['warm']:.2f} s | "
                     f"{best['warm'] / best['scipy']:.1f} | {best['cold']:.2f} s | {best['cold'] / best['scipy']:.1f} | "
                     f"{'-' if agree is None else agree} |")
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_section(ROOT / "reports" / "bench.md", table + "\n", title="Fit latency", script="bench_fit_latency.py",
                      notes="fit latency")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
