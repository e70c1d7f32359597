"""Benchmark: the exact E16 -> E17 pipeline (BB83 programs P1-P3), side by side.

Runs in one process, one after the other on the same machine:

1. betaverify: the 16 constraint equations generated from the G2 rule and solved
   by fraction-field LU over QQ(beta1, beta2) (``betaverify.symbolic``);
2. the generic SymPy route a user would write first: ``sympy.solve`` on the
   same equations (then ``cancel`` of every coefficient);
3. where the Debian package ``maxima`` is installed: programs P1-P3 (CreateSegs,
   CreateEQ for constant betas, SolveEQ with ``linsolve``) in Maxima, the
   successor of the Vaxima the paper used, timed as a subprocess minus the time
   Maxima takes to start and exit on an empty batch.

Prints the median times and the ratios to betaverify; ``--markdown`` prints a
table for ``reports/bench.md``. Absolute times on a shared machine are noise:
read the ratios.

    python experiments/bench_symbolic.py [--repeat 5] [--markdown]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import sympy

from betaverify.symbolic import JointRule, basis_system, solve_basis

beta1, beta2 = sympy.symbols("beta1 beta2")

P1_P3 = r"""
poly(a,b,c,d) := a + b*u + c*u^2 + d*u^3;
seg0d0(u) := ''( poly(k00,k10,k20,k30) );
seg0d1(u) := ''( diff( seg0d0(u), u ) );
seg0d2(u) := ''( diff( seg0d1(u), u ) );
seg1d0(u) := ''( poly(k01,k11,k21,k31) );
seg1d1(u) := ''( diff( seg1d0(u), u ) );
seg1d2(u) := ''( diff( seg1d1(u), u ) );
seg2d0(u) := ''( poly(k02,k12,k22,k32) );
seg2d1(u) := ''( diff( seg2d0(u), u ) );
seg2d2(u) := ''( diff( seg2d1(u), u ) );
seg3d0(u) := ''( poly(k03,k13,k23,k33) );
seg3d1(u) := ''( diff( seg3d0(u), u ) );
seg3d2(u) := ''( diff( seg3d1(u), u ) );
eq[1] : seg0d0(1) = 0;
eq[2] : seg1d0(1) = seg0d0(0);
eq[3] : seg2d0(1) = seg1d0(0);
eq[4] : seg3d0(1) = seg2d0(0);
eq[5] : seg3d0(0) = 0;
eq[6] : beta1 * seg0d1(1) = 0;
eq[7] : beta1 * seg1d1(1) = seg0d1(0);
eq[8] : beta1 * seg2d1(1) = seg1d1(0);
eq[9] : beta1 * seg3d1(1) = seg2d1(0);
eq[10] : beta1 * 0 = seg3d1(0);
eq[11] : beta1^2 * seg0d2(1) + beta2 * seg0d1(1) = 0;
eq[12] : beta1^2 * seg1d2(1) + beta2 * seg1d1(1) = seg0d2(0);
eq[13] : beta1^2 * seg2d2(1) + beta2 * seg2d1(1) = seg1d2(0);
eq[14] : beta1^2 * seg3d2(1) + beta2 * seg3d1(1) = seg2d2(0);
eq[15] : beta1^2 * 0 + beta2 * 0 = seg3d2(0);
eq[16] : seg0d0(0) + seg1d0(0) + seg2d0(0) + seg3d0(0) = 1;
for i:1 step 1 thru 16 do eq[i] : ratsimp( lhs(eq[i]) - rhs(eq[i]) = 0 );
eqlist : makelist(eq[i], i, 1, 16);
xlist : [k00,k10,k20,k30, k01,k11,k21,k31, k02,k12,k22,k32, k03,k13,k23,k33];
answer : linsolve(eqlist, xlist);
print(length(answer));
"""


def time_betaverify() -> float:
    start = time.perf_counter()
    solve_basis(basis_system([JointRule(beta1, beta2)] * 5))
    return time.perf_counter() - start


def time_sympy_solve() -> float:
    system = basis_system([JointRule(beta1, beta2)] * 5)
    start = time.perf_counter()
    solution = sympy.solve(list(system.equations), list(system.unknowns.values()), dict=True)
    for value in solution[0].values():
        sympy.cancel(value)
    return time.perf_counter() - start


def _run_maxima(program: str) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "p.mac"
        path.write_text(program)
        start = time.perf_counter()
        out = subprocess.run(
            ["maxima", "--very-quiet", "--batch", str(path)], capture_output=True, text=True, timeout=600
        )
        elapsed = time.perf_counter() - start
    if out.returncode != 0:
        raise RuntimeError(f"maxima failed: {out.stderr.strip()[:200]}")
    return elapsed


def time_maxima() -> float | None:
    if shutil.which("maxima") is None:
        return None
    startup = min(_run_maxima("1;\n") for _ in range(2))
    return max(_run_maxima(P1_P3) - startup, 0.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()

    ours = statistics.median(time_betaverify() for _ in range(args.repeat))
    generic = statistics.median(time_sympy_solve() for _ in range(max(1, args.repeat // 2)))
    maxima_times = [t for t in (time_maxima() for _ in range(max(1, args.repeat // 2))) if t is not None]
    maxima = statistics.median(maxima_times) if maxima_times else None

    rows = [("betaverify (sparse Gauss-Jordan over QQ(beta1, beta2))", ours, 1.0),
            ("sympy.solve + cancel", generic, generic / ours)]
    if maxima is not None:
        rows.append(("Maxima P1-P3 (linsolve), minus start-up", maxima, maxima / ours))
    if args.markdown:
        print("| E16 -> E17 | median time | ratio to betaverify |")
        print("|---|---|---|")
        for name, t, ratio in rows:
            print(f"| {name} | {t * 1e3:.1f} ms | {ratio:.1f}x |")
        if maxima is None:
            print("| Maxima | not installed (apt-get install maxima) | |")
    else:
        for name, t, ratio in rows:
            print(f"{name:<55} {t * 1e3:10.1f} ms   {ratio:6.1f}x")
        if maxima is None:
            print("maxima not installed: apt-get install maxima to compare with P1-P3")


if __name__ == "__main__":
    main()
