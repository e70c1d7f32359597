"""Throughput of curve evaluation: betaverify (JAX) vs scipy BSpline vs plain NumPy.

A continuously-shaped 2-D Beta-spline with 1000 segments (1003 vertices, random
alphas) is evaluated at N points, N = 10^3 .. 10^7 (``--quick`` stops at 10^6), for
random and for sorted ``t``, values only and values + first derivative:

- ``jax``: :class:`betaverify.numeric.ContinuousBetaSpline` (jit, float64,
  ``check=False``; ``jax+check`` includes the eager domain check of ``t``; ``jax out=``
  passes the previous result as ``out=``, so its buffers are reused);
- ``scipy``: ``scipy.interpolate.BSpline`` cubic (de Boor, C) on the same vertices
  (the uniform B-spline, i.e. less work per point than a continuous Beta-spline);
- ``numpy``: the same continuous Beta-spline in vectorised NumPy, with the basis
  numerators lambdified from :mod:`betaverify.symbolic` for NumPy.

Each timing is the best of at least :data:`MIN_REPS` calls, taken in interleaved rounds over
all the implementations (the machine is shared). The memory bound is ``bandwidth / bytes`` with
``bytes = 8`` (read ``t``) ``+ 8 d`` per output array written, and ``bandwidth`` from
``numpy.copyto`` of 80 MB in the same run.
``jax/copy`` compares with a jitted JAX kernel that only reads ``t`` and writes the same
output arrays (fresh buffers, as every evaluation without ``out=`` does): the floor for any
JAX kernel that allocates its outputs, in that process; ``out/copy`` compares ``jax out=``
with that kernel writing into donated buffers.
Besides the powers of ten, ``N = 10^6 + 1`` (101 x 9901) is a size the sorted path cuts into
blocks of another divisor than its 64 points, and ``N = 10^6 + 3``, a prime, one with no
such divisor, whose last points are joined to the blocks' outputs by a copy (sorted ``t``).
Afterwards 10^6 and 10^7 are measured again in two new processes with ``GLIBC_TUNABLES``
set (:data:`ALLOCATOR_SETTINGS`): so that glibc reuses freed memory
(:data:`betaverify.numeric.GLIBC_REUSE_TUNABLES`), which shows how much of each
implementation's time with fresh outputs is the operating system faulting in and zeroing
new pages; and so that glibc asks for huge pages for the blocks it maps
(:data:`betaverify.numeric.GLIBC_HUGEPAGE_TUNABLES`), which keeps fresh pages but faults
them in 2 MB at a time (without the NumPy twin). Last, each row of 10^6 and 10^7 is timed
again in one loop in a process of its own (``--loop``), as a script would call it, once with
glibc's defaults and once after :func:`betaverify.numeric.retain_freed_memory`, counting the
pages faulted in per call: the main run's other implementations change what glibc gives
back between calls, and so how often fresh outputs are new pages. Reruns and loops are
skipped with ``--quick``, ``--sizes`` or ``--no-reuse``.

    python experiments/bench_eval.py [--quick] [--sizes 1e6,1e7] [--no-reuse] [--json rows.json] [--out reports/bench.md]
    python experiments/bench_eval.py --loop 1e6,1,sorted [--retain] [--json row.json]

``--out`` rewrites only the generated part of the evaluation section of that file (from
``# Evaluation benchmark`` up to its ``## Reading the numbers``, which is written by hand,
or up to the next section); the other sections are kept as they are.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import sympy
from scipy.interpolate import BSpline

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import betaverify.numeric as bn  # noqa: E402
from betaverify.numeric import basis as nb  # noqa: E402

SEGMENTS = 1000
D = 2


def _thp_mode() -> str:
    """The kernel's transparent huge page mode (``always``, ``madvise`` or ``never``)."""
    try:
        text = Path("/sys/kernel/mm/transparent_hugepage/enabled").read_text()
    except OSError:
        return "unknown"
    return text[text.find("[") + 1 : text.find("]")] if "[" in text else text.strip()


THP_MODE = _thp_mode()


def best_time(fn, reps: int) -> float:
    fn()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


ROUNDS = 4

#: Timed calls per implementation and row, at least (the NumPy twin, at 10^6 points and
#: more, a quarter of that but 2 per round). The two-thread JAX calls spread widely here
#: (10^6 sorted values + Q': best 5.4 ms, median 6.7 ms in one process): the best of 8,
#: as before, can miss the fast ones.
MIN_REPS = 16


def timed_calls(reps: int) -> int:
    """Calls :func:`best_times` times for ``reps``: a share per round, at least 2."""
    return ROUNDS * max(2, -(-reps // ROUNDS))


def numpy_reps(reps: int, n: int) -> int:
    """The NumPy twin's ``reps`` (seconds per call at 10^7 points)."""
    return max(2, reps // 4) if n >= 10**6 else reps


def best_times(fns: dict, reps: dict) -> dict:
    """Best time of each of ``fns`` over :data:`ROUNDS` interleaved rounds (each a share of
    its ``reps`` calls), so that a burst of load from other jobs hits all of them alike.

    Each round starts with an untimed call: the previous implementation leaves cold caches
    and, after the NumPy twin's large temporaries, an allocator that returns fresh pages.
    """
    best = {k: float("inf") for k in fns}
    for _ in range(ROUNDS):
        for k, fn in fns.items():
            fn()
            for _ in range(timed_calls(reps[k]) // ROUNDS):
                t0 = time.perf_counter()
                fn()
                best[k] = min(best[k], time.perf_counter() - t0)
    return best


def bandwidth() -> float:
    """Bytes per second (read + write) of a large ``numpy.copyto``."""
    a = np.random.default_rng(0).normal(size=10**7)
    b = np.empty_like(a)
    dt = best_time(lambda: np.copyto(b, a), 7)
    return 2 * a.nbytes / dt


def scipy_cubic(vertices) -> BSpline:
    """The scipy baseline: the uniform cubic B-spline on ``vertices``, with integer knots
    placed so that its parameter is the Beta-spline's global ``t``."""
    return BSpline(np.arange(len(vertices) + 4, dtype=float) - 3.0, vertices, 3)


class NumpyContinuous:
    """Continuous Beta-spline in plain vectorised NumPy (same exact formulas, lambdified)."""

    def __init__(self, vertices, alpha1, alpha2):
        b1, b2 = sympy.symbols("beta1 beta2")
        common, numerators = nb._uniform_exact()
        flat = [x for row in numerators for x in row]
        self.num = sympy.lambdify((b1, b2), flat, modules="numpy", cse=True)
        self.den = sympy.lambdify((b1, b2), common, modules="numpy")
        dflat = [sympy.diff(x, b) for b in (b1, b2) for x in flat]
        self.dnum = sympy.lambdify((b1, b2), dflat, modules="numpy", cse=True)
        self.dden = sympy.lambdify((b1, b2), [sympy.diff(common, b) for b in (b1, b2)], modules="numpy")
        h = nb.E26
        self.wb = np.array(h.wb)  # E26: H(a, b; u) = a + (b - a) s(u) with s = sum wb_g u^g
        self.v, self.a1, self.a2 = vertices, alpha1, alpha2

    def __call__(self, t, derivative=False):
        ns = self.v.shape[0] - 3
        seg = np.clip(np.floor(t), 0, ns - 1).astype(np.int64)
        u = t - seg
        s = np.polynomial.polynomial.polyval(u, self.wb)
        a1s, a1e, a2s, a2e = self.a1[seg], self.a1[seg + 1], self.a2[seg], self.a2[seg + 1]
        be1, be2 = a1s + (a1e - a1s) * s, a2s + (a2e - a2s) * s
        num = [np.broadcast_to(x, u.shape) for x in self.num(be1, be2)]
        inv = 1.0 / self.den(be1, be2)
        w = [(((num[4 * r + 3] * u + num[4 * r + 2]) * u + num[4 * r + 1]) * u + num[4 * r]) for r in range(4)]
        verts = [self.v[seg + r] for r in range(4)]
        q = sum(w[r][:, None] * verts[r] for r in range(4)) * inv[:, None]
        if not derivative:
            return q
        ds = np.polynomial.polynomial.polyval(u, np.polynomial.polynomial.polyder(self.wb))
        db1, db2 = (a1e - a1s) * ds, (a2e - a2s) * ds
        dn = [np.broadcast_to(x, u.shape) for x in self.dnum(be1, be2)]
        dd1, dd2 = (np.broadcast_to(x, u.shape) for x in self.dden(be1, be2))
        dq = 0.0
        for r in range(4):
            c = [num[4 * r + g] for g in range(4)]
            dpu = (3 * c[3] * u + 2 * c[2]) * u + c[1]
            d1 = [dn[4 * r + g] for g in range(4)]
            d2 = [dn[16 + 4 * r + g] for g in range(4)]
            dp1 = ((d1[3] * u + d1[2]) * u + d1[1]) * u + d1[0]
            dp2 = ((d2[3] * u + d2[2]) * u + d2[1]) * u + d2[0]
            dnum = dpu + dp1 * db1 + dp2 * db2
            dw = (dnum - w[r] * inv * (dd1 * db1 + dd2 * db2)) * inv
            dq = dq + dw[:, None] * verts[r]
        return q, dq


def curve_data(rng):
    """``(vertices, alpha1, alpha2)`` of the benchmark curve: :data:`SEGMENTS` segments in
    ``D`` dimensions, random alphas."""
    n = SEGMENTS + 3
    vertices = rng.normal(size=(n, D)).cumsum(axis=0)
    return vertices, rng.uniform(0.5, 3.0, n - 2), rng.uniform(0.0, 5.0, n - 2)


def bench_points(rng, n: int, kind: str) -> np.ndarray:
    """``n`` uniform random parameters on the curve's domain, sorted for ``kind == "sorted"``."""
    t = rng.uniform(0, SEGMENTS, n)
    if kind == "sorted":
        t.sort()
    return t


def evaluation(curve, t, order: int, check: bool = False):
    """``call(out)``: the evaluation every ``jax`` column times, ``curve(t)`` (``order`` 0)
    or ``curve.derivatives(t, order)``, into ``out`` unless it is ``None``."""
    if order == 0:
        return lambda out: curve(t, check=check, out=out)
    return lambda out: curve.derivatives(t, order, check=check, out=out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="stop at 10^6 points")
    parser.add_argument("--out", type=Path, default=None, help="write a Markdown report here")
    parser.add_argument("--sizes", type=_sizes, default=None, help="comma-separated N (default: 10^3 .. 10^7, 10^6 + 1 and 10^6 + 3)")
    parser.add_argument("--json", type=Path, default=None, help="also write the rows as JSON here")
    parser.add_argument("--no-numpy", action="store_true", help="skip the NumPy twin (seconds per call at 10^7)")
    parser.add_argument(
        "--no-reuse",
        action="store_true",
        help="skip the reruns of the large sizes under other allocator settings (ALLOCATOR_SETTINGS) and the loops in new processes",
    )
    parser.add_argument(
        "--loop",
        type=_loop_spec,
        default=None,
        metavar="N,ORDER,KIND",
        help="only time one loop of that evaluation in this process (see fresh_process_loops)",
    )
    parser.add_argument("--retain", action="store_true", help="with --loop: call retain_freed_memory() first")
    parser.add_argument("--fresh-only", action="store_true",
                        help="with --loop: only the calls with fresh outputs, not the second loop with out=")
    args = parser.parse_args(argv)

    if args.loop is not None:
        return loop_main(args)
    if args.retain or args.fresh_only:
        parser.error("--retain and --fresh-only go with --loop")
    rng = np.random.default_rng(0)
    vertices, alpha1, alpha2 = curve_data(rng)
    n = len(vertices)
    curve = bn.ContinuousBetaSpline(vertices, alpha1, alpha2)
    ref = scipy_cubic(vertices)
    dref = ref.derivative()
    plain = NumpyContinuous(vertices, alpha1, alpha2)

    # agreement (not timed): numpy twin vs jax, B-spline vs jax with alphas (1, 0)
    tchk = rng.uniform(0, SEGMENTS, 1000)
    q_np, dq_np = plain(tchk, derivative=True)
    q_jx, dq_jx = (np.asarray(x) for x in curve.derivatives(tchk, 1))
    err_np = max(np.abs(q_np - q_jx).max(), np.abs(dq_np - dq_jx).max() / max(1, np.abs(dq_jx).max()))
    bspl = bn.ContinuousBetaSpline(vertices, np.ones(n - 2), np.zeros(n - 2))
    copy_jit = jax.jit(
        lambda t, order: tuple(jnp.stack([t * (o + 1.0) + k for k in range(D)], -1) for o in range(order + 1)),
        static_argnums=1,
    )

    def copy_kernel(t, order):
        with jax.enable_x64(True):
            return copy_jit(t, order)

    copy_into_jit = jax.jit(lambda t, out: copy_jit(t, len(out) - 1), donate_argnums=1, keep_unused=True)

    def copy_into(t, out):
        with jax.enable_x64(True):
            return copy_into_jit(t, out)

    def reusing(fn):
        """``fn(out)`` called with its own previous result, as a loop reusing buffers would."""
        state = [fn(None)]

        def step():
            state[0] = jax.block_until_ready(fn(state[0]))

        return step

    err_bs = float(np.abs(np.asarray(bspl(tchk)) - ref(tchk)).max())

    load_before = os.getloadavg()[0]
    bw = bandwidth()
    rows = []
    print(f"memory bandwidth (numpy copyto, read+write): {bw / 1e9:.2f} GB/s")
    print(f"max |numpy - jax| = {err_np:.1e}; max |B-spline(1,0) - scipy| = {err_bs:.1e}")
    header = (
        f"{'N':>9} {'order':>7} {'t':>6} | {'jax':>10} {'jax out=':>10} {'jax+check':>10} {'scipy':>10} {'numpy':>10} | "
        f"{'jax/scipy':>9} {'out/scipy':>9} {'jax/numpy':>9} {'jax/bound':>9} {'jax/copy':>9} {'out/copy':>9}"
    )
    print(header)
    sizes = args.sizes
    if sizes is None:
        sizes = [10**3, 10**4, 10**5, 10**6, 10**6 + 1, 10**6 + 3] + ([] if args.quick else [10**7])
    for N in sizes:
        reps = max(MIN_REPS, min(50, 10**7 // (N * 2)))
        for order in (0, 1):
            for kind in ("random", "sorted"):
                t = bench_points(rng, N, kind)
                with jax.enable_x64(True):
                    tj = jnp.asarray(t)

                call, checked = evaluation(curve, tj, order), evaluation(curve, tj, order, check=True)
                f_jax = lambda: jax.block_until_ready(call(None))  # noqa: E731
                f_out = reusing(call)
                f_chk = lambda: jax.block_until_ready(checked(None))  # noqa: E731
                if order == 0:
                    f_sp = lambda: ref(t)  # noqa: E731
                    f_np = lambda: plain(t)  # noqa: E731
                else:
                    f_sp = lambda: (ref(t), dref(t))  # noqa: E731
                    f_np = lambda: plain(t, derivative=True)  # noqa: E731
                f_copy = lambda: jax.block_until_ready(copy_kernel(tj, order))  # noqa: E731
                f_copy_out = reusing(lambda out: copy_kernel(tj, order) if out is None else copy_into(tj, out))
                np_reps = numpy_reps(reps, N)
                fns = {"copy": f_copy, "copy out=": f_copy_out, "jax": f_jax, "jax out=": f_out, "jax+check": f_chk, "scipy": f_sp, "numpy": f_np}
                if args.no_numpy:
                    del fns["numpy"]
                times = best_times(fns, {k: np_reps if k == "numpy" else reps for k in fns})
                pps = {k: N / v for k, v in times.items()}
                pps.setdefault("numpy", float("nan"))
                bytes_per_point = 8 + 8 * D * (order + 1)
                bound = bw / bytes_per_point
                row = dict(N=N, order=order, kind=kind, **pps, bound=bound)
                rows.append(row)
                print(
                    f"{N:>9} {('Q' if order == 0 else 'Q,Q1'):>7} {kind:>6} | "
                    + " ".join(f"{pps[k]:>10.3e}" for k in ("jax", "jax out=", "jax+check", "scipy", "numpy"))
                    + f" | {pps['jax'] / pps['scipy']:>9.2f} {pps['jax out='] / pps['scipy']:>9.2f} {pps['jax'] / pps['numpy']:>9.2f}"
                    + f" {pps['jax'] / bound:>9.3f} {pps['jax'] / pps['copy']:>9.3f} {pps['jax out='] / pps['copy out=']:>9.3f}"
                )
    reruns, loops = [], []
    if not (args.quick or args.no_reuse or args.sizes):
        reruns = [(setting, rerun_with_tunables(LARGE_SIZES, setting.tunables)) for setting in ALLOCATOR_SETTINGS]
        loops = fresh_process_loops(LARGE_SIZES)
    load = (load_before, os.getloadavg()[0])
    print(f"load average (1 min) before / after: {load[0]:.2f} / {load[1]:.2f}")
    if args.json:
        args.json.write_text(json.dumps(rows))
    if args.out:
        write_report(args.out, rows, bw, err_np, err_bs, args.quick, load, reruns, loops)
    return 0


def _sizes(text: str) -> list[int]:
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"sizes must be comma-separated numbers such as 1e6,1e7; got {text!r}") from None
    if not all(np.isfinite(v) and v >= 1 and v == int(v) for v in values):
        raise argparse.ArgumentTypeError(f"sizes must be whole numbers >= 1; got {text!r}")
    return [int(v) for v in values]


class AllocatorSetting(NamedTuple):
    """A ``GLIBC_TUNABLES`` value the large sizes are measured again under, and how the
    report presents it."""

    title: str
    tunables: str
    explanation: str


#: Sizes measured again in new processes: under :data:`ALLOCATOR_SETTINGS`, and one loop
#: per process (:func:`fresh_process_loops`).
LARGE_SIZES = (10**6, 10**7)

#: The reruns, each in a new process (glibc reads its tunables at start-up).
ALLOCATOR_SETTINGS = (
    AllocatorSetting(
        "Freed memory reused",
        bn.GLIBC_REUSE_TUNABLES,
        "glibc serves no block by `mmap`, never trims its heap and has one arena for all threads, so "
        "freed memory is reused (the settings of `retain_freed_memory()`, made at start-up). Without "
        "it, every fresh output over 32 MB is new pages that the operating system faults in and zeroes "
        "on first write.",
    ),
    AllocatorSetting(
        "Huge pages",
        bn.GLIBC_HUGEPAGE_TUNABLES,
        "glibc advises transparent huge pages for the blocks it maps (the kernel's THP setting here: "
        f"`{THP_MODE}`), so each fresh output is still new memory, but faulted in 2 MB at a time "
        "rather than 4 KB; the process does not keep freed memory.",
    ),
)


def in_new_process(args: list[str], tunables: str | None) -> list[dict]:
    """The rows this script writes with ``--json`` when run with ``args`` in a new process,
    ``GLIBC_TUNABLES=tunables`` (``None``: unset, glibc's defaults)."""
    env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
    if tunables is not None:
        env["GLIBC_TUNABLES"] = tunables
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rows.json"
        subprocess.run([sys.executable, __file__, *args, "--json", str(out)], env=env, check=True)
        return json.loads(out.read_text())


def rerun_with_tunables(sizes, tunables: str) -> list[dict]:
    """The rows of ``sizes``, measured by this script in a new process with
    ``GLIBC_TUNABLES=tunables``."""
    print(f"rerun with GLIBC_TUNABLES={tunables}:", flush=True)
    return in_new_process(["--sizes", ",".join(str(n) for n in sizes), "--no-numpy"], tunables)


#: Calls per loop of :func:`time_one_loop`.
LOOP_CALLS = 16


def _loop_spec(text: str) -> tuple[int, int, str]:
    try:
        n, order, kind = text.split(",")
        n, order = _sizes(n)[0], int(order)
    except (ValueError, argparse.ArgumentTypeError):
        raise argparse.ArgumentTypeError(f"--loop must be N,ORDER,KIND such as 1e6,1,sorted; got {text!r}") from None
    if order not in (0, 1) or kind not in ("random", "sorted"):
        raise argparse.ArgumentTypeError(f"--loop needs ORDER 0 or 1 and KIND random or sorted; got {text!r}")
    return n, order, kind


def time_one_loop(n: int, order: int, kind: str, with_out: bool = True) -> dict:
    """One evaluation of the benchmark curve called :data:`LOOP_CALLS` times in a row with
    fresh outputs, each result dropped before the next call (as in the main table), then
    (``with_out``) as many times with ``out=`` its previous result: points per second of the
    best call, and bytes per call (median) of the pages the operating system gave the
    process anew (minor page faults); ``None`` for the ``out=`` loop not run."""
    import resource

    rng = np.random.default_rng(0)
    curve = bn.ContinuousBetaSpline(*curve_data(rng))
    with jax.enable_x64(True):
        tj = jnp.asarray(bench_points(rng, n, kind))
    call = evaluation(curve, tj, order)

    def loop(reuse: bool) -> tuple[float, float]:
        result = jax.block_until_ready(call(None))
        times, faults = [], []
        for _ in range(LOOP_CALLS):
            before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            t0 = time.perf_counter()
            if reuse:
                result = jax.block_until_ready(call(result))
            else:
                jax.block_until_ready(call(None))
            times.append(time.perf_counter() - t0)
            faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
        return n / min(times), float(np.median(faults)) * resource.getpagesize()

    (jax_pps, jax_faulted), (out_pps, out_faulted) = loop(False), loop(True) if with_out else (None, None)
    return {"N": n, "order": order, "kind": kind, "jax": jax_pps, "faulted": jax_faulted, "jax out=": out_pps, "faulted out=": out_faulted}


def loop_main(args) -> int:
    """``--loop``: :func:`time_one_loop` in this process, after :func:`retain_freed_memory`
    with ``--retain``."""
    if args.retain and not bn.retain_freed_memory():
        print("retain_freed_memory() did not take effect (no glibc?)", file=sys.stderr)
        return 1
    row = dict(time_one_loop(*args.loop, with_out=not args.fresh_only), retain=args.retain)
    print(json.dumps(row))
    if args.json:
        args.json.write_text(json.dumps([row]))
    return 0


def fresh_process_loops(sizes) -> list[dict]:
    """:func:`time_one_loop` for every row of ``sizes``, each in a new process with glibc's
    defaults (``GLIBC_TUNABLES`` unset), then each in a new process that first calls
    :func:`betaverify.numeric.retain_freed_memory`: what a script evaluating in a loop gets,
    with no other allocations of this benchmark between its calls."""
    rows = []
    for retain in (False, True):
        print(f"one loop per new process{', retain_freed_memory()' if retain else ''}:", flush=True)
        for n in sizes:
            for order in (0, 1):
                for kind in ("random", "sorted"):
                    rows += in_new_process(["--loop", f"{n},{order},{kind}"] + (["--retain"] if retain else []), None)
    return rows


def _loop_table(loops, rows) -> list[str]:
    scipy = {(r["N"], r["order"], r["kind"]): r["scipy"] for r in rows}
    lines = [
        "| N | outputs | t | malloc | jax pts/s | new pages per call | jax out= | new pages per call | jax/scipy | out/scipy |",
        "|---:|---|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in loops:
        sp = scipy.get((r["N"], r["order"], r["kind"]), float("nan"))
        lines.append(
            f"| {_size_label(r['N'])} | {_outputs(r)} | {r['kind']} | {'retained' if r['retain'] else 'defaults'} | "
            f"{r['jax']:.3e} | {r['faulted'] / 2**20:.1f} MiB | {r['jax out=']:.3e} | {r['faulted out='] / 2**20:.1f} MiB | "
            f"{_cell(r['jax'] / sp, '.2f')} | {_cell(r['jax out='] / sp, '.2f')} |"
        )
    return lines


def _cell(x: float, fmt: str) -> str:
    return format(x, fmt) if np.isfinite(x) else "-"


def _table(rows) -> list[str]:
    lines = [
        "| N | outputs | t | jax pts/s | jax out= | jax+check | scipy | numpy | jax/scipy | out/scipy | jax/numpy | jax/bound | jax/copy | out/copy |",
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {_size_label(r['N'])} | {_outputs(r)} | {r['kind']} | {r['jax']:.3e} | {r['jax out=']:.3e} | {r['jax+check']:.3e} | "
            f"{r['scipy']:.3e} | {_cell(r['numpy'], '.3e')} | {r['jax'] / r['scipy']:.2f} | {r['jax out='] / r['scipy']:.2f} | "
            f"{_cell(r['jax'] / r['numpy'], '.2f')} | {r['jax'] / r['bound']:.3f} | {r['jax'] / r['copy']:.3f} | {r['jax out='] / r['copy out=']:.3f} |"
        )
    return lines


#: Issue #5's goal: at least ``GOAL_RATIO`` times scipy's throughput at ``GOAL_FROM`` points
#: and more, with throughput flat, read as the largest size keeping at least ``FLAT_SHARE`` of
#: the throughput at the smallest (runs an hour apart have moved single rows by half; a tenth
#: is read as noise).
GOAL_RATIO = 10.0
GOAL_FROM = 10**6
FLAT_SHARE = 0.9


def goal_verdict(fresh: float, reused: float, floor: float, retained: float = float("nan")) -> str:
    """The goal for one row, from its ratios to scipy: ``fresh`` (fresh outputs under glibc's
    defaults, the worst measurement), ``reused`` (``out=``), ``floor`` (the copy kernel writing
    fresh outputs, which no evaluation that allocates its outputs can beat in that process)
    and ``retained`` (fresh outputs after ``retain_freed_memory()``; NaN: not measured)."""
    if fresh >= GOAL_RATIO:
        return "met"
    if reused < GOAL_RATIO:
        return "not met"
    if retained >= GOAL_RATIO:
        return "met with `out=` or `retain_freed_memory()`"
    if floor < GOAL_RATIO:
        return f"met with `out=`; fresh outputs cannot be (copy kernel {floor:.1f}x)"
    return "met with `out=` only"


def flatness_verdict(low: float, high: float, low_copy: float, high_copy: float) -> str:
    """Flatness of one row from ``low`` to ``high`` throughput (smallest to largest size
    from :data:`GOAL_FROM`), beside the copy kernel's ``low_copy`` and ``high_copy``."""
    if high >= FLAT_SHARE * low:
        return "flat"
    if high / low > high_copy / low_copy:
        return "falls, less than the copy kernel"
    return "falls"


def _goal_tables(rows, loops=()) -> list[str]:
    """The goal per row at :data:`GOAL_FROM` points and more, and flatness with ``out=``
    from the smallest such size to the largest; nothing without such rows. ``loops``
    (:func:`fresh_process_loops`) add each row's loop in a new process, with glibc's
    defaults (its fresh outputs count, when slower) and with freed memory retained."""
    loop = {(r["N"], r["order"], r["kind"], r["retain"]): r["jax"] for r in loops}
    big = [r for r in rows if r["N"] >= GOAL_FROM]
    if not big:
        return []
    lines = [
        "",
        f"### Goal: {GOAL_RATIO:.0f}x scipy at {GOAL_FROM:.0e} points and more, flat",
        "",
        "Computed from the tables above, ratios to scipy: `jax/scipy` with fresh outputs in this run, `new process`",
        "and `retained` the same in one loop per new process (glibc's defaults, then after `retain_freed_memory()`;",
        "`-`: not measured); fresh outputs count with the slower of `jax/scipy` and `new process`. `copy kernel` is",
        "that kernel's ratio with fresh outputs, the most any evaluation allocating its outputs could reach in",
        f"this run. Flat: the largest size keeps {FLAT_SHARE:.0%} of the smallest size's throughput with `out=`; the",
        "copy kernel is shown beside (into donated buffers).",
        "",
        "| N | outputs | t | jax/scipy | new process | retained | out/scipy | copy kernel | goal |",
        "|---:|---|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in big:
        key = (r["N"], r["order"], r["kind"])
        fresh, reused, floor = r["jax"] / r["scipy"], r["jax out="] / r["scipy"], r["copy"] / r["scipy"]
        new, retained = (loop.get(key + (retain,), float("nan")) / r["scipy"] for retain in (False, True))
        verdict = goal_verdict(float(np.fmin(fresh, new)), reused, floor, retained)
        lines.append(
            f"| {_size_label(r['N'])} | {_outputs(r)} | {r['kind']} | {fresh:.2f} | {_cell(new, '.2f')} | {_cell(retained, '.2f')} | "
            f"{reused:.2f} | {floor:.2f} | {verdict} |"
        )
    low_n, high_n = min(r["N"] for r in big), max(r["N"] for r in big)
    if low_n == high_n:
        return lines
    lines += [
        "",
        f"| outputs | t | out= pts/s at {_size_label(low_n)} | at {_size_label(high_n)} | ratio | copy kernel ratio | flatness |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    at_high = {(r["order"], r["kind"]): r for r in big if r["N"] == high_n}
    for lo in (r for r in big if r["N"] == low_n and (r["order"], r["kind"]) in at_high):
        hi = at_high[lo["order"], lo["kind"]]
        a, b, ca, cb = lo["jax out="], hi["jax out="], lo["copy out="], hi["copy out="]
        lines.append(
            f"| {_outputs(lo)} | {lo['kind']} | {a:.3e} | {b:.3e} | {b / a:.2f} | {cb / ca:.2f} | {flatness_verdict(a, b, ca, cb)} |"
        )
    return lines


def _size_label(n: int) -> str:
    return f"{n:.0e}" if float(f"{n:.0e}") == n else str(n)


def _outputs(row) -> str:
    return "Q" if row["order"] == 0 else "Q, Q1"


def cpu_description(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name and the vector extensions that NumPy and XLA choose code by
    (results move between CPUs of one machine kind), from ``cpuinfo`` where there is one."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return f"{platform.processor() or platform.machine()}, {os.cpu_count()} logical cores"
    fields = dict(line.split(":", 1) for line in text.splitlines() if ":" in line)
    fields = {k.strip(): v.strip() for k, v in fields.items()}
    flags = set(fields.get("flags", "").split())
    simd = [f for f in ("sse4_2", "avx", "avx2", "fma", "avx512f") if f in flags]
    return f"{fields.get('model name', platform.machine())}, {os.cpu_count()} logical cores, {' '.join(simd) or 'no listed SIMD flags'}"


def write_report(path: Path, rows, bw, err_np, err_bs, quick, load, reruns=(), loops=()):
    lines = [
        "# Evaluation benchmark",
        "",
        f"Generated by `experiments/bench_eval.py{' --quick' if quick else ''}`: a continuously-shaped 2-D Beta-spline",
        f"with {SEGMENTS} segments (E26 shape interpolation, random alphas), points per second, best of at least",
        f"{timed_calls(MIN_REPS)} calls (the NumPy twin {timed_calls(numpy_reps(MIN_REPS, 10**6))} at 10^6 points and more) in {ROUNDS} interleaved rounds. The machine has",
        "2 cores and may be shared with other jobs, so absolute numbers are noisy; ratios measured in the",
        "same run are what matters.",
        "",
        f"- Load average (1 min) before / after the run: {load[0]:.2f} / {load[1]:.2f}.",
        f"- Platform: {platform.platform()}, Python {platform.python_version()}, JAX {jax.__version__}, NumPy {np.__version__}.",
        f"- CPU: {cpu_description()}.",
        f"- Memory bandwidth (numpy `copyto` of 80 MB, read + write): {bw / 1e9:.2f} GB/s. The bound is",
        "  bandwidth / (8 bytes of `t` read + 16 bytes per output array written).",
        f"- Agreement: NumPy twin vs JAX max difference {err_np:.1e}; JAX continuous curve with alphas (1, 0)",
        f"  vs scipy's cubic B-spline {err_bs:.1e}.",
        "- `jax` = `curve(t, check=False)` / `curve.derivatives(t, 1, check=False)` (jit, float64); `jax+check`",
        "  includes the eager domain check of `t`; `scipy` = `BSpline(t)` (and its derivative spline), a uniform",
        "  cubic B-spline, which is less arithmetic per point than the continuous Beta-spline; `numpy` = the same",
        "  continuous Beta-spline vectorised in NumPy.",
        "- `jax out=` = the same calls with `out=` the previous result, whose buffers are then reused (donated)",
        "  instead of fresh ones per call.",
        "- `jax/copy` = betaverify against a jitted JAX kernel that only reads `t` and writes the same",
        "  output arrays into fresh buffers: what any JAX evaluation allocating its outputs could reach at best in that process;",
        "  `out/copy` = `jax out=` against that kernel writing into donated buffers.",
        "",
        *_table(rows),
    ]
    for setting, rerun in reruns:
        lines += [
            "",
            f"### {setting.title}",
            "",
            f"The same measurements for N = {', '.join(f'{n:.0e}' for n in sorted({r['N'] for r in rerun}))} in a process started with",
            f"`GLIBC_TUNABLES={setting.tunables}`.",
            setting.explanation,
            "A process-wide setting of the allocator, read at start-up: the library does not set it.",
            "The NumPy twin is not run again (`-`).",
            "",
            *_table(rerun),
        ]
    if loops:
        lines += [
            "",
            "### One loop in a new process",
            "",
            f"Each row of N = {', '.join(f'{n:.0e}' for n in sorted({r['N'] for r in loops}))} timed again in a process of its own, as a script evaluating in a",
            f"loop would: {LOOP_CALLS} calls in a row with fresh outputs (each result dropped before the next call),",
            f"then {LOOP_CALLS} with `out=`; best call, and the median per call of the memory the operating system",
            "faulted in anew (minor page faults times the page size). `defaults`: glibc as configured; `retained`:",
            "the process first called `betaverify.numeric.retain_freed_memory()`. Ratios against scipy in the main table.",
            "",
            *_loop_table(loops, rows),
        ]
    lines += _goal_tables(rows, loops)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(replace_section(path.read_text() if path.exists() else "", "\n".join(lines) + "\n"))


def replace_section(text: str, generated: str) -> str:
    """``text`` with the generated part of its evaluation section replaced by ``generated``.

    The part runs from ``# Evaluation benchmark`` to the next ``#`` or ``##`` heading: the
    section's ``## Reading the numbers``, written by hand and kept, or the next section
    (the generated part has only ``###`` headings). Without an evaluation section,
    ``generated`` goes first.
    """
    head = "# Evaluation benchmark"
    start = text.find(head)
    if start < 0:
        return generated + ("\n" + text if text else "")
    rest = text[start + len(head) :]
    ends = [i for i in (rest.find("\n## "), rest.find("\n# ")) if i >= 0]
    end = start + len(head) + min(ends) + 1 if ends else len(text)
    return text[:start] + generated + "\n" + text[end:]


if __name__ == "__main__":
    raise SystemExit(main())
