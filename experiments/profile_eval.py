"""Where the time of one evaluation goes: each XLA kernel's share of a call's wall time.

The benchmark curve of ``experiments/bench_eval.py`` (a continuously-shaped 2-D curve, 1000
segments) is evaluated ``--calls`` times under ``jax.profiler`` at ``N`` points, and the
trace's kernel events (one per XLA operation executed, with its wall time) are summed per
call. Printed per kernel: the median time per call, its share of the median call, the
kernel's output shape and the JAX operation it comes from (from the compiled HLO), so that
the block kernels, the fix-up of mixed blocks and the small bookkeeping kernels of the
sorted path (``betaverify.numeric.curves._eval_runs``) can be told apart. Shares are of
one process on a shared machine: compare them within a run, as the benchmark does ratios.

    python experiments/profile_eval.py [--size 1e6] [--order 1] [--kind sorted] [--calls 10] [--retain]

In a process of its own every call's fresh outputs may be new pages (see ``reports/bench.md``),
faulted in by the first kernel writing each output; ``--retain`` calls
:func:`betaverify.numeric.retain_freed_memory` first, which leaves the kernels' own time.

A conditional (``cond``) is listed by its own time, without the kernels of its branch.
"""

from __future__ import annotations

import argparse
import gzip
import json
import re
import statistics
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import jax
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "experiments"))

import betaverify.numeric as bn  # noqa: E402
from bench_eval import _sizes, bench_points, curve_data  # noqa: E402
from betaverify.numeric import curves  # noqa: E402

_HLO_LINE = re.compile(r"^\s*(?:ROOT )?%(?P<name>[\w.\-]+) = (?P<shape>.+?) [\w\-]+\(")
_OP_NAME = re.compile(r'op_name="(?P<op>[^"]*)"')


def kernel_times(events: list[dict]) -> list[dict[str, float]]:
    """Per call (``run_id``), each kernel's wall time in microseconds; a ``cond``'s own time
    is its duration less that of the kernels inside it."""
    runs: dict[str, list[dict]] = defaultdict(list)
    for e in events:
        args = e.get("args", {})
        if e.get("ph") == "X" and "hlo_op" in args and "run_id" in args:
            runs[args["run_id"]].append(e)
    calls = []
    for run in runs.values():
        times: dict[str, float] = defaultdict(float)
        for e in run:
            inside = [o for o in run if _contains(e, o)]
            directly = [o for o in inside if not any(_contains(p, o) for p in inside)]
            times[e["args"]["hlo_op"]] += e["dur"] - sum(o["dur"] for o in directly)
        calls.append(dict(times))
    return calls


def _contains(outer: dict, inner: dict) -> bool:
    """Whether trace event ``inner`` lies within ``outer`` (and is another event)."""
    return inner is not outer and outer["ts"] <= inner["ts"] and inner["ts"] + inner["dur"] <= outer["ts"] + outer["dur"]


def describe(hlo_text: str) -> dict[str, str]:
    """``kernel name -> "shape  op_name"`` from compiled HLO text."""
    out = {}
    for line in hlo_text.splitlines():
        m = _HLO_LINE.match(line)
        if m:
            op = _OP_NAME.search(line)
            where = "/".join(op.group("op").split("/")[-3:]) if op else ""
            out[m.group("name")] = f"{m.group('shape')}  {where}".rstrip()
    return out


def table(calls: list[dict[str, float]], names: dict[str, str], top: int = 20) -> list[str]:
    """Lines of the per-kernel table, largest median first."""
    kernels = sorted({k for c in calls for k in c})
    median = {k: statistics.median(c.get(k, 0.0) for c in calls) for k in kernels}
    fastest = {k: min(c.get(k, 0.0) for c in calls) for k in kernels}
    total = statistics.median(sum(c.values()) for c in calls)
    lines = [f"median call: {total:.0f} us of kernels ({len(calls)} calls)",
             f"{'median us':>9} {'share':>6} {'min us':>7}  kernel  (shape  op)"]
    for k in sorted(kernels, key=lambda k: -median[k])[:top]:
        lines.append(f"{median[k]:9.0f} {median[k] / total:6.1%} {fastest[k]:7.0f}  {k}  ({names.get(k, '?')})")
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=_sizes, default=[10**6], help="number of points (one size)")
    parser.add_argument("--order", type=int, choices=(0, 1, 2), default=1, help="derivatives besides the values")
    parser.add_argument("--kind", choices=("random", "sorted"), default="sorted")
    parser.add_argument("--calls", type=int, default=10)
    parser.add_argument("--retain", action="store_true", help="call retain_freed_memory() first (no new pages per call)")
    args = parser.parse_args(argv)
    if len(args.size) != 1 or args.calls < 1:
        parser.error("give one --size and --calls >= 1")
    if args.retain and not bn.retain_freed_memory():
        print("retain_freed_memory() did not take effect (no glibc?)", file=sys.stderr)
        return 1
    rng = np.random.default_rng(0)
    curve = bn.ContinuousBetaSpline(*curve_data(rng))
    with jax.enable_x64(True):
        t = jax.numpy.asarray(bench_points(rng, args.size[0], args.kind))
        prepared = curves._prepared(curve)
        hlo = curves._eval_flat.lower(prepared.treedef, args.order, prepared.leaves, t, prepared.table).compile().as_text()
        for _ in range(3):
            jax.block_until_ready(curve.derivatives(t, args.order, check=False))
        with tempfile.TemporaryDirectory() as folder:
            with jax.profiler.trace(folder, create_perfetto_trace=True):
                for _ in range(args.calls):
                    jax.block_until_ready(curve.derivatives(t, args.order, check=False))
            traces = sorted(Path(folder).rglob("*.trace.json.gz"))
            if not traces:
                print("the profiler wrote no perfetto trace", file=sys.stderr)
                return 1
            events = json.loads(gzip.decompress(traces[-1].read_bytes()))["traceEvents"]
    calls = [c for c in kernel_times(events) if c]
    print(f"N = {args.size[0]}, order {args.order}, {args.kind} t" + (", freed memory retained" if args.retain else ""))
    print("\n".join(table(calls, describe(hlo))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
