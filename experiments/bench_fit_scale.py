"""Benchmark: ``betaverify fit`` at scale (#29 goal 3): time per iteration, peak memory, Ctrl-C.

Rows: samples M and joints J up to 10^6 samples and 1000 joints, a continuously-shaped
curve with known alphas, Gaussian noise sigma = 1e-3, parameters known (``--params``) or
not. Each row runs ``betaverify fit`` in a fresh process (warm cache: one untimed run of the
same size first) and reports the wall time, the iterations, the time per iteration divided
by (M + J) relative to the smallest row (1.0 is linear in samples + joints), and the peak
resident memory of the process (``ru_maxrss`` of the child).

The interrupt row starts the largest fit, sends SIGINT after ``--interrupt-after`` seconds
(while the solver runs) and reports how long the process took to exit, its exit code
(130 expected) and whether it left any output file behind (it must not).

    python experiments/bench_fit_scale.py [--quick] [--write]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from experiments.bench_sections import write_section  # noqa: E402

SIZES = [(100, 10_000), (1000, 100_000), (1000, 1_000_000)]
OURS = "import sys; from betaverify.cli import main; raise SystemExit(main(sys.argv[1:]))"


def write_problem(folder: Path, joints: int, samples: int, seed: int = 0) -> dict[str, Path]:
    import jax

    from betaverify.numeric import ContinuousBetaSpline

    rng = np.random.default_rng(seed)
    n = joints + 2
    v = np.stack([2.0 * np.arange(n), np.sin(0.7 * np.arange(n))], axis=1) + rng.normal(scale=0.2, size=(n, 2))
    a1 = np.exp(rng.uniform(-0.3, 0.3, joints))
    a2 = rng.uniform(0.2, 2.0, joints)
    t = np.sort(rng.uniform(0.0, n - 3, samples))
    with jax.enable_x64(True):
        p = np.asarray(ContinuousBetaSpline(v, a1, a2)(t)) + rng.normal(scale=1e-3, size=(samples, 2))
    files = {"samples": folder / f"samples-{joints}-{samples}.npy", "vertices": folder / f"vertices-{joints}.csv",
             "params": folder / f"params-{joints}-{samples}.npy"}
    np.save(files["samples"], p)
    np.savetxt(files["vertices"], v, delimiter=",", fmt="%.17g")
    np.save(files["params"], t)
    return files


def run(command: list[str], env: dict) -> tuple[float, float, subprocess.CompletedProcess]:
    """Wall seconds, the child's peak RSS in MB, and the finished process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    # ru_maxrss of the children is the largest child so far: run the sizes in increasing order.
    return wall, max(peak, before) / 1024.0, done


def interrupt(command: list[str], env: dict, after: float, out: Path) -> tuple[float, int, bool]:
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(after)
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    process.wait()
    return time.perf_counter() - sent, process.returncode, out.exists()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="skip the 10^6-sample row")
    ap.add_argument("--write", action="store_true", help="replace the Fit at scale section of reports/bench.md")
    ap.add_argument("--interrupt-after", type=float, default=20.0)
    args = ap.parse_args(argv)
    sizes = SIZES[:-1] if args.quick else SIZES
    rows = []
    with tempfile.TemporaryDirectory() as scratch_dir:
        scratch = Path(scratch_dir)
        env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(scratch / "cache"))
        for joints, samples in sizes:
            f = write_problem(scratch, joints, samples)
            out = scratch / "fit.json"
            command = [sys.executable, "-c", OURS, "fit", str(f["samples"]), "--vertices", str(f["vertices"]),
                       "--params", str(f["params"]), "--out", str(out)]
            first, _, done = run(command, env)  # compiles (and fills the cache)
            if done.returncode not in (0, 1):
                raise SystemExit(f"fit failed: {done.stderr[-2000:]}")
            wall, peak, done = run(command, env)
            result = json.loads(out.read_text())
            rows.append({"J": joints, "M": samples, "first": first, "wall": wall, "peak": peak,
                         "iterations": result["iterations"], "termination": result["termination"], "rms": result["rms"]})
            print(rows[-1], flush=True)
        out.unlink(missing_ok=True)
        seconds, code, left = interrupt(command, env, args.interrupt_after, out)
    base = rows[0]
    per0 = base["wall"] / max(base["iterations"], 1) / (base["M"] + base["J"])
    lines = [
        "Continuous alphas, known t, noise sigma = 1e-3; whole `betaverify fit` processes, warm cache (one untimed run "
        "first); peak memory is the process's maximum resident set. On a shared 2-core machine (compare ratios).",
        "",
        "| joints | samples | first run (compiles) | warm run | iterations | per iteration | per iteration / (M + J) vs first row | peak memory (either run) | termination | rms |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    for row in rows:
        per = row["wall"] / max(row["iterations"], 1)
        lines.append(f"| {row['J']} | {row['M']} | {row['first']:.1f} s | {row['wall']:.1f} s | {row['iterations']} | "
                     f"{per:.2f} s | {per / (row['M'] + row['J']) / per0:.2f} | {row['peak']:.0f} MB | "
                     f"{row['termination']} | {row['rms']:.3g} |")
    lines += ["", f"Ctrl-C after {args.interrupt_after:g} s of the largest fit: exited in {seconds:.2f} s with code {code}; "
                  f"output file left behind: {'yes' if left else 'no'}."]
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_section(ROOT / "reports" / "bench.md", table + "\n", title="Fit at scale", script="bench_fit_scale.py",
                      notes="fit at scale")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
