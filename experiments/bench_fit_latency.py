"""Benchmark: whole-process latency of one small fit, ``betaverify fit`` against a scipy script.

Each row starts fresh processes, alternating the contenders round by round, and reports
the best wall time of ``--rounds`` rounds (the processes write nothing but a JSON file):

* ``betaverify fit SAMPLES --vertices 10`` with a warm cache (``$BETAVERIFY_JAX_CACHE``
  primed by one untimed run): the persistent compilation cache *and* the store of exported
  programs (:mod:`betaverify.fit.programs`);
* the same with the program store turned off (Python started with a one-line prelude that
  makes :func:`betaverify.fit.programs.enable` a no-op), i.e. the compilation cache alone:
  what the command did before the store;
* a user's scipy script: ``splprep(k=3, task=-1)`` with the same number of control
  points on uniform clamped knots (what ``experiments/fit_vs_splprep.py`` compares with).

Samples: ``examples/arc.txt`` (an open 3/4 arc, 200 points). The ratio column is the
row's time over the scipy script's.

    python experiments/bench_fit_latency.py [--rounds 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = ROOT / "examples" / "arc.txt"

OURS = "from betaverify.cli import main; raise SystemExit(main(sys.argv[1:]))"
NO_STORE = ("import betaverify.fit.programs as p; p.enable = lambda path: None; "
            "from betaverify.cli import main; raise SystemExit(main(sys.argv[1:]))")
SCIPY = """
import sys, json, numpy as np
from scipy.interpolate import splprep
p = np.loadtxt(sys.argv[1])
count = int(sys.argv[2])
knots = np.r_[[0.0] * 4, np.linspace(0, 1, count - 2)[1:-1], [1.0] * 4]
tck, u = splprep(p.T, k=3, task=-1, t=knots)
json.dump({"coefficients": np.asarray(tck[1]).tolist()}, open(sys.argv[3], "w"))
"""


def timed(command: list[str], env: dict) -> float:
    start = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command[:4])}...: exit {done.returncode}\n{done.stderr[-2000:]}")
    return elapsed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be >= 1")
    with tempfile.TemporaryDirectory() as scratch:
        env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(Path(scratch) / "cache"))
        out = str(Path(scratch) / "fit.json")
        fit_args = ["fit", str(SAMPLES), "--vertices", "10", "--out", out]
        contenders = {
            "betaverify fit, warm cache and program store": [sys.executable, "-c", "import sys; " + OURS, *fit_args],
            "betaverify fit, warm compilation cache only": [sys.executable, "-c", "import sys; " + NO_STORE, *fit_args],
            "scipy splprep script": [sys.executable, "-c", SCIPY, str(SAMPLES), "10", out],
        }
        for command in contenders.values():  # prime both caches (not timed)
            timed(command, env)
        best = {name: float("inf") for name in contenders}
        for _ in range(args.rounds):
            for name, command in contenders.items():
                best[name] = min(best[name], timed(command, env))
    baseline = best["scipy splprep script"]
    print(f"Whole process, best of {args.rounds} (fresh processes, alternating), samples {SAMPLES.name}, 10 vertices:\n")
    print("| contender | wall time | / scipy script |")
    print("|---|---:|---:|")
    for name, seconds in best.items():
        print(f"| {name} | {seconds:.2f} s | {seconds / baseline:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
