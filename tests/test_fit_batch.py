"""betaverify.fit.fit_batch: many same-shaped curves solved side by side in vmapped slots,
sharded over 4 forced CPU devices (in a subprocess, since the device count is fixed at JAX
start-up), with the results of fit_shape one by one."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from betaverify.fit import FitError, fit_batch, fit_shape
from betaverify.numeric import ContinuousBetaSpline

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = r"""
import json, numpy as np, jax
from betaverify.fit import fit_batch, fit_shape
from betaverify.numeric import ContinuousBetaSpline
rng = np.random.default_rng(0)
B, n, N = 6, 7, 50
vs, ps, ts, a1s, a2s = [], [], [], [], []
for i in range(B):
    v = np.cumsum(rng.normal(size=(n, 2)), axis=0) + np.stack([2.0 * np.arange(n), np.zeros(n)], 1)
    a1 = np.exp(rng.uniform(-0.5, 0.5, n - 2)); a2 = rng.uniform(0, 3, n - 2)
    t = np.sort(rng.uniform(0, n - 3, N))
    vs.append(v); ps.append(np.asarray(ContinuousBetaSpline(v, a1, a2)(t))); ts.append(t); a1s.append(a1); a2s.append(a2)
r = fit_batch(np.stack(vs), np.stack(ps), np.stack(ts))
alone = [fit_shape(v, p, t) for v, p, t in zip(vs, ps, ts)]
print(json.dumps({"devices": r.devices, "jax_devices": len(jax.devices()),
                  "vs_alone": float(max(np.abs(r.alpha1[i] - f.alpha1).max() + np.abs(r.alpha2[i] - f.alpha2).max()
                                        for i, f in enumerate(alone))),
                  "err1": float(np.abs(r.alpha1 - np.stack(a1s)).max()), "err2": float(np.abs(r.alpha2 - np.stack(a2s)).max()),
                  "converged": r.converged.tolist(), "rms": r.rms.tolist()}))
"""


def test_batch_is_sharded_over_four_cpu_devices_and_recovers_every_curve():
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=4", JAX_PLATFORMS="cpu")
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    data = json.loads(out.stdout.strip().splitlines()[-1])
    assert data["jax_devices"] == 4 and data["devices"] == 4  # 6 problems in 8 slots over 4 devices
    assert all(data["converged"]) and len(data["converged"]) == 6
    assert data["vs_alone"] < 1e-9  # what fit_shape finds for each problem alone
    assert data["err1"] < 1e-7 and data["err2"] < 1e-7 and max(data["rms"]) < 1e-10


def test_batch_input_errors_name_the_problem():
    v = np.zeros((2, 6, 2))
    with pytest.raises(FitError, match="fit_batch needs"):
        fit_batch(v, np.zeros((2, 10)), np.zeros((2, 10)))
    p = np.zeros((2, 10, 2))
    p[1, 3, 0] = np.nan
    with pytest.raises(FitError, match="batch problem 1: samples must be finite"):
        fit_batch(v + np.arange(6)[None, :, None], p, np.tile(np.linspace(0, 3, 10), (2, 1)))


def test_a_batch_of_closed_curves_recovers_every_alpha_including_the_seam():
    import jax

    from betaverify.fit import FitOptions
    from betaverify.numeric import closed_curve

    rng = np.random.default_rng(3)
    batch, n, count = 4, 6, 60
    angle = 2 * np.pi * np.arange(n) / n
    vs, ps, ts, a1s, a2s = [], [], [], [], []
    for _ in range(batch):
        v = np.stack([np.cos(angle), 0.8 * np.sin(angle)], axis=1) + rng.normal(scale=0.05, size=(n, 2))
        a1, a2 = np.exp(rng.uniform(-0.3, 0.3, n)), rng.uniform(0.3, 2.0, n)
        t = np.sort(rng.uniform(0, n, count))
        with jax.enable_x64(True):
            ps.append(np.asarray(closed_curve(v, alpha1=a1, alpha2=a2)(t)))
        vs.append(v), ts.append(t), a1s.append(a1), a2s.append(a2)
    r = fit_batch(np.stack(vs), np.stack(ps), np.stack(ts), options=FitOptions(closed=True))
    assert r.alpha1.shape == (batch, n)  # n joints: the seam is one of them
    np.testing.assert_allclose(r.alpha1, np.stack(a1s), atol=1e-7)
    np.testing.assert_allclose(r.alpha2, np.stack(a2s), atol=1e-7)
    assert np.all(r.rms < 1e-9)


def test_a_batch_fits_each_problem_as_fit_shape_alone_with_its_tensions_on_the_bound():
    # Three problems through two slots (the third waits for a slot to free): each gets fit_shape's
    # termination, its joints fixed at alpha2 = 0 and its alphas; the joints at 0 differ by problem.
    from betaverify.fit import FitOptions
    from tests.test_fit import synthetic

    zero = [[1, 3], [4], []]
    problems = []
    for seed, joints in enumerate(zero):
        v, _, t, a1, a2 = synthetic(seed + 20)
        a2[joints] = 0.0
        problems.append((v, np.asarray(ContinuousBetaSpline(v, a1, a2)(t)), t))
    options = FitOptions(bucket=False)  # fit_batch does not pad, so neither does fit_shape here
    r = fit_batch(*(np.stack(x) for x in zip(*problems)), options=options, width=2)
    for i, (v, p, t) in enumerate(problems):
        alone = fit_shape(v, p, t, options=options)
        assert r.at_bound[i] == alone.at_bound == zero[i]
        assert r.termination[i] == alone.termination and r.converged[i] and alone.converged
        assert r.iterations[i] == alone.iterations
        np.testing.assert_allclose(r.alpha1[i], alone.alpha1, atol=1e-10)
        np.testing.assert_allclose(r.alpha2[i], alone.alpha2, atol=1e-10)
        np.testing.assert_allclose(r.rms[i], alone.rms, rtol=1e-8, atol=1e-15)


def test_batch_width_must_be_a_positive_integer():
    v, p, t = np.zeros((1, 6, 2)), np.zeros((1, 10, 2)), np.zeros((1, 10))
    with pytest.raises(FitError, match="width must be an integer >= 1"):
        fit_batch(v, p, t, width=0)
