"""Throughput of surface evaluation: betaverify (JAX) vs scipy NdBSpline.

A 103 x 103 control mesh (100 x 100 patches, random heights), as a uniformly-shaped
surface with ``(beta1, beta2) = (1, 0)`` (the uniform bicubic B-spline) and as a
continuously-shaped one (random corner alphas, E28), evaluated at N random points
``(tu, tv)``, N = 10^4 .. 10^6 (``--sizes``): values, the partial ``Qu``, the unit normal and
the Gaussian curvature (``--quantities``).

- ``jax``: the public methods (jit, float64, ``check=False``);
- ``scipy``: ``scipy.interpolate.NdBSpline`` on the same mesh with integer knots, so that its
  parameters are the surface's ``(tu, tv)``: the uniform bicubic B-spline, values and ``Qu``
  only (``nu = (1, 0)``); for the continuous surface it is the same B-spline, i.e. less work.

Each rate is the best of ``--repeat`` calls taken in interleaved rounds (the machine is
shared), after a first call per N and implementation that compiles (its time is printed as
"first call"). Ratios measured in the same run are what matters.

    python experiments/bench_surface.py [--sizes 1e4,1e5,1e6] [--quantities values,qu,normal,gaussian]
                                        [--repeat 5] [--write]

``--write`` puts the table into the "Surface evaluation" section of ``reports/bench.md``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
from scipy.interpolate import NdBSpline

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import betaverify.numeric as bn  # noqa: E402
from experiments.bench_eval import _sizes  # noqa: E402
from experiments.bench_sections import section_head, write_section  # noqa: E402

MESH = 103
QUANTITIES = {
    "values": lambda s, tu, tv: s(tu, tv, check=False),
    "qu": lambda s, tu, tv: s.partial(tu, tv, 1, 0, check=False),
    "normal": lambda s, tu, tv: s.normal(tu, tv, check=False),
    "gaussian": lambda s, tu, tv: s.gaussian_curvature(tu, tv, check=False),
}
SCIPY_ORDERS = {"values": (0, 0), "qu": (1, 0)}


def surfaces(rng):
    """``{name: surface}`` and the mesh."""
    mesh = np.stack(np.meshgrid(np.arange(MESH, dtype=float), np.arange(MESH, dtype=float), indexing="ij"), axis=-1)
    mesh = np.concatenate([mesh, rng.normal(size=(MESH, MESH, 1))], axis=-1)
    a1 = np.exp(rng.uniform(-0.4, 0.4, (MESH - 2, MESH - 2)))
    a2 = rng.uniform(0.0, 2.0, (MESH - 2, MESH - 2))
    return {
        "uniform (1, 0)": bn.UniformBetaSplineSurface(mesh, 1.0, 0.0),
        "continuous": bn.ContinuousBetaSplineSurface(mesh, a1, a2),
    }, mesh


def scipy_surface(mesh) -> NdBSpline:
    """The uniform bicubic B-spline on ``mesh``, integer knots: its parameters are ``(tu, tv)``."""
    knots = tuple(np.arange(n + 4, dtype=float) - 3.0 for n in mesh.shape[:2])
    return NdBSpline(knots, mesh, 3)


def _timed(fn) -> float:
    start = time.perf_counter()
    jax.block_until_ready(fn())
    return time.perf_counter() - start


def run(sizes, quantities, repeat: int, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    named, mesh = surfaces(rng)
    spline = scipy_surface(mesh)
    rows = []
    for n in sizes:
        tu, tv = rng.uniform(0, MESH - 3, n), rng.uniform(0, MESH - 3, n)
        xi = np.stack([tu, tv], axis=-1)
        for name, ours in named.items():
            for quantity in quantities:
                calls = {"jax": lambda s=ours, f=QUANTITIES[quantity]: f(s, tu, tv)}
                if quantity in SCIPY_ORDERS:
                    calls["scipy"] = lambda nu=SCIPY_ORDERS[quantity]: spline(xi, nu=nu)
                first = {k: _timed(f) for k, f in calls.items()}
                best = dict.fromkeys(calls, np.inf)
                for _ in range(repeat):
                    for k, f in calls.items():
                        best[k] = min(best[k], _timed(f))
                got = np.asarray(calls["jax"]())
                row = {"N": n, "surface": name, "quantity": quantity,
                       **{f"{k} pts/s": n / t for k, t in best.items()}, "jax first s": first["jax"]}
                if "scipy" in calls and name.startswith("uniform"):
                    row["jax vs scipy"] = float(np.max(np.abs(got - np.asarray(calls["scipy"]()))))
                rows.append(row)
                print(_line(row), flush=True)
    return rows


def _line(row: dict) -> str:
    scipy = row.get("scipy pts/s")
    return (f"N={row['N']:.0e} {row['surface']:>14} {row['quantity']:>8}: jax {row['jax pts/s']:.3e} pts/s, "
            + (f"scipy {scipy:.3e} ({row['jax pts/s'] / scipy:.1f}x), " if scipy else "")
            + f"first call {row['jax first s']:.2f} s")


def markdown(rows: list[dict], repeat: int) -> str:
    lines = [
        f"A {MESH} x {MESH} control mesh ({MESH - 3} x {MESH - 3} patches), random points, best of {repeat} calls in interleaved rounds.",
        f"Platform: {platform.platform()}, JAX {jax.__version__}, NumPy {np.__version__}.",
        "`scipy` = `NdBSpline` on the same mesh (the uniform bicubic B-spline; values and `Qu` only).",
        "`first call` = the first call at that N, which compiles (JAX) or warms up (scipy).",
        "",
        "| N | surface | quantity | jax pts/s | scipy pts/s | jax/scipy | first call jax | max diff vs scipy |",
        "|---:|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        scipy = r.get("scipy pts/s")
        lines.append(
            f"| {r['N']:.0e} | {r['surface']} | {r['quantity']} | {r['jax pts/s']:.3e} | "
            + (f"{scipy:.3e} | {r['jax pts/s'] / scipy:.2f}" if scipy else "- | -")
            + f" | {r['jax first s']:.2f} s | " + (f"{r['jax vs scipy']:.1e}" if "jax vs scipy" in r else "-") + " |")
    return "\n".join(lines) + "\n"


TITLE, SCRIPT, NOTES = "Surface evaluation", Path(__file__).name, "surfaces"
HEAD = section_head(TITLE, SCRIPT)


def _quantities(text: str) -> list[str]:
    names = text.split(",")
    unknown = [q for q in names if q not in QUANTITIES]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown quantities {unknown}; choose from {', '.join(QUANTITIES)}")
    return names


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=_sizes, default=[10**4, 10**5, 10**6])
    parser.add_argument("--quantities", type=_quantities, default=list(QUANTITIES))
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--write", action="store_true", help="replace the Surface evaluation section of reports/bench.md")
    parser.add_argument("--out", type=Path, default=ROOT / "reports" / "bench.md", help="with --write: the file")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be >= 1")
    with jax.enable_x64(True):
        rows = run(args.sizes, args.quantities, args.repeat)
    table = markdown(rows, args.repeat)
    if args.write:
        write_section(args.out, table, title=TITLE, script=SCRIPT, notes=NOTES)
    else:
        print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
