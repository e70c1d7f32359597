"""Benchmark: betaverify.fit (optimistix LM + banded normal equations) against
scipy.optimize.least_squares on the same problems, side by side in one run.

Problem (joints J, samples M): n = J + 2 control vertices (a random walk drifting
along x), per-joint alphas drawn at random, M samples at sorted uniform random
parameters t (known), Gaussian noise sigma = 1e-3, continuous mode, start at
alpha1 = alpha2 = 1. Both solvers minimise the *same* residual: the jitted JAX
residual of :mod:`betaverify.fit.core` in the same unconstrained coordinates
(``a1 = exp(z1)``, ``a2 = softplus(z2)``), which scipy calls through NumPy. So the
comparison is of the solvers, not of residual implementations.

scipy columns:

* ``scipy dense``: ``least_squares(method="trf", jac="2-point")``, the finite-
  difference Jacobian a user would write first. It costs ``2J + 1`` residual
  evaluations per Jacobian and a dense ``M d x 2J`` matrix; not run when that
  matrix would exceed ``--dense-limit-gb``.
* ``scipy sparse``: the same with ``jac_sparsity`` (the banded pattern) and the
  ``lsmr`` trust-region solver, what a user who knows the structure would write.

Ours is timed warm (compile excluded; the first-call compile time is its own
column). "same cost" checks that each scipy run reached our final cost within
1e-6 relatively.

    python experiments/bench_fit.py [--quick] [--write] [--scipy-max-seconds S]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import scipy
from scipy.optimize import least_squares
from scipy.sparse import coo_matrix

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from betaverify.fit import FitOptions, fit_shape  # noqa: E402
from betaverify.fit import core as fit_core  # noqa: E402
from betaverify.fit.problem import Data, Problem  # noqa: E402
from betaverify.numeric import ContinuousBetaSpline  # noqa: E402
from experiments.bench_sections import write_section  # noqa: E402

SIZES = [(10, 1_000), (100, 10_000), (1000, 100_000)]
SIGMA = 1e-3


def problem(joints: int, samples: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    n = joints + 2
    v = np.cumsum(rng.normal(size=(n, 2)), axis=0) + np.stack([2.0 * np.arange(n), np.zeros(n)], axis=1)
    a1 = np.exp(rng.uniform(-0.5, 0.5, joints))
    a2 = rng.uniform(0.0, 3.0, joints)
    t = np.sort(rng.uniform(0.0, n - 3, samples))
    p = np.asarray(ContinuousBetaSpline(v, a1, a2)(t)) + rng.normal(scale=SIGMA, size=(samples, 2))
    return v, p, t


def ours(v, p, t):
    opts = FitOptions()
    t0 = time.perf_counter()
    fit_shape(v, p, t, options=opts)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = fit_shape(v, p, t, options=opts)
    warm = time.perf_counter() - t0
    return r, first, warm


def scipy_fit(v, p, t, sparse: bool, max_seconds: float):
    n, d = v.shape
    prob = Problem("continuous", False, n, d)
    seg, u = fit_core._locate(t, n - 3)
    with jax.enable_x64(True):
        args = Data(jnp.asarray(v), jnp.asarray(p), jnp.asarray(seg), jnp.asarray(u), jnp.ones(len(t)),
                    jnp.asarray(0.0), jnp.ones(len(t)), jnp.zeros(0), jnp.zeros(n - 2), jnp.asarray(0.0), jnp.asarray(0.0))
        res = jax.jit(lambda y: prob.residuals(y, args))
        y0 = np.asarray(fit_core._start(prob, FitOptions(), v))
        res(jnp.asarray(y0)).block_until_ready()
    deadline = [0.0]

    class Timeout(Exception):
        pass

    def fun(y):
        if time.perf_counter() > deadline[0]:
            raise Timeout
        with jax.enable_x64(True):
            return np.asarray(res(jnp.asarray(y)))

    kwargs = {}
    if sparse:
        m = len(t) * d + 2 * (n - 3) + (n - 2)  # samples, smoothness, the (unused) pins of tensions at 0
        lay = prob.layout()
        cols = np.stack([lay["z1"][seg], lay["z1"][seg + 1], lay["z2"][seg], lay["z2"][seg + 1]], axis=1)  # (M, 4)
        rows = np.arange(len(t) * d).reshape(len(t), d)
        r_idx = [np.repeat(rows, 4, axis=1).ravel()]
        c_idx = [np.repeat(cols[:, None, :], d, axis=1).ravel()]
        base = len(t) * d
        j = np.arange(n - 3)  # smoothness rows (weight 0 here, kept for the same residual)
        for off, key in ((0, "z2"), (n - 3, "z1")):
            r_idx += [base + off + j, base + off + j]
            c_idx += [lay[key][j], lay[key][j + 1]]
        r_idx.append(base + 2 * (n - 3) + np.arange(n - 2))
        c_idx.append(lay["z2"])
        pattern = coo_matrix((np.ones(sum(len(r) for r in r_idx)), (np.concatenate(r_idx), np.concatenate(c_idx))), shape=(m, y0.size))
        kwargs = {"jac_sparsity": pattern.tocsr(), "tr_solver": "lsmr"}
    t0 = time.perf_counter()
    deadline[0] = t0 + max_seconds
    try:
        sol = least_squares(fun, y0, method="trf", jac="2-point", xtol=1e-12, ftol=1e-12, gtol=1e-12, **kwargs)
    except Timeout:
        return None, time.perf_counter() - t0
    return sol, time.perf_counter() - t0


def fmt_time(seconds, timed_out=False):
    return f"> {seconds:.0f} s" if timed_out else f"{seconds:.2f} s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="skip the largest size")
    ap.add_argument("--write", action="store_true", help="replace the generated table of the Fitting section of reports/bench.md")
    ap.add_argument("--scipy-max-seconds", type=float, default=120.0)
    ap.add_argument("--dense-limit-gb", type=float, default=1.0)
    args = ap.parse_args(argv)
    sizes = SIZES[:2] if args.quick else SIZES
    rows = []
    for joints, samples in sizes:
        v, p, t = problem(joints, samples)
        r, first, warm = ours(v, p, t)
        row = {"J": joints, "M": samples, "first": first, "warm": warm, "iters": r.iterations, "cost": r.cost, "rms": r.rms}
        for name, sparse in (("dense", False), ("sparse", True)):
            bytes_needed = samples * 2 * 2 * joints * 8
            if not sparse and bytes_needed > args.dense_limit_gb * 1e9:
                row[name] = f"not run (dense J {bytes_needed / 1e9:.1f} GB)"
                continue
            sol, seconds = scipy_fit(v, p, t, sparse, args.scipy_max_seconds)
            if sol is None:
                row[name] = fmt_time(seconds, True) + ", stopped"
            else:
                same = abs(sol.cost - r.cost) <= 1e-6 * r.cost
                row[name] = f"{seconds:.2f} s ({seconds / warm:.0f}x), nfev {sol.nfev}, {'same cost' if same else f'cost {sol.cost:.6g}'}"
        rows.append(row)
        print(row, flush=True)
    base = rows[0]
    lines = [
        f"Problems: continuous alphas, known t, noise sigma = {SIGMA}; scipy {scipy.__version__}, "
        f"jax {jax.__version__}, on a shared 2-core machine (compare ratios). Residual for every solver: "
        "the jitted JAX residual of betaverify.fit (scipy calls it through NumPy).",
        "",
        "| joints | samples | ours warm | ours first call (compile) | LM iterations | ours per iteration | per iter / (J x M) vs smallest | final cost | scipy trf dense 2-point | scipy trf + jac_sparsity |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for row in rows:
        per = row["warm"] / max(row["iters"], 1)
        per0 = base["warm"] / max(base["iters"], 1)
        scale = (per / per0) / ((row["J"] * row["M"]) / (base["J"] * base["M"]))
        lines.append(
            f"| {row['J']} | {row['M']} | {row['warm']:.2f} s | {row['first']:.1f} s | {row['iters']} | {per * 1e3:.1f} ms | "
            f"{scale:.2g} | {row['cost']:.6g} | {row['dense']} | {row['sparse']} |"
        )
    table = "\n".join(lines)
    print(table)
    if args.write:
        write_section(ROOT / "reports" / "bench.md", table + "\n", title="Fitting", script="bench_fit.py", notes="fitting")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
