"""Many-curve fits on Dask (betaverify.fit.distributed) against a LocalCluster on loopback: one
task per bucket-batch, the same results as the one-process fit_many, a bad problem kept or
raised, and ``betaverify fit --scheduler`` writing one result per file."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from distributed import Client, LocalCluster

from betaverify.fit import FitError, FitOptions, fit_many
from betaverify.fit import distributed as dist

CLOSED = FitOptions(closed=True)


def circle(count: int, radius: float = 1.0) -> np.ndarray:
    angle = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.c_[radius * np.cos(angle), 0.8 * np.sin(angle)]


#: Two size buckets (128: 100, 120 samples; 48: 40 samples) and a problem that cannot be fitted. The
#: cluster tests fit only bucket 128 (each bucket compiles in the worker and in this process).
PROBLEMS = [(10, circle(120)), (10, circle(40, 1.2)), (10, circle(100, 0.9)), (10, np.full((50, 2), np.nan))]
FITTED = [PROBLEMS[0], PROBLEMS[2], PROBLEMS[3]]


@pytest.fixture(scope="module")
def client():
    # One single-threaded worker process: a real worker (its own JAX, arguments and results
    # serialised over TCP); it inherits the test run's compilation cache from the environment.
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as c:
        yield c


def test_the_plan_is_one_task_per_bucket_batch():
    tasks = dist.plan(PROBLEMS, CLOSED, batch_size=64)
    assert [[i for i, _ in task] for task in tasks] == [[0, 2], [1], [3]]
    assert [[i for i, _ in task] for task in dist.plan(PROBLEMS, CLOSED, batch_size=1)] == [[0], [2], [1], [3]]
    # Another vertex count, other options or given parameters are other programs, so other tasks.
    assert len(dist.plan([(10, circle(120)), (11, circle(120))], CLOSED, 64)) == 2
    assert len(dist.plan([(10, circle(120)), (10, circle(120), None, FitOptions(closed=True, smooth=0.1))], CLOSED, 64)) == 2
    # Without a batch size a bucket is spread over the workers.
    assert [[i for i, _ in task] for task in dist.plan(PROBLEMS, CLOSED, None, workers=2)] == [[0], [2], [1], [3]]
    assert [len(t) for t in dist.plan([(10, circle(120))] * 300, CLOSED, None, workers=2)] == [64] * 4 + [44]
    assert [len(t) for t in dist.plan([(10, circle(120))] * 30, CLOSED, None, workers=4)] == [8, 8, 8, 6]
    with pytest.raises(ValueError, match="problem 0 must be"):
        dist.plan([circle(10)], CLOSED, 64)


def test_distributed_results_are_the_one_process_results(client):
    local = dict(fit_many(FITTED, options=CLOSED, errors="keep"))
    remote = dict(dist.fit_distributed(FITTED, scheduler=client, options=CLOSED, errors="keep", batch_size=1))
    assert sorted(remote) == [0, 1, 2]
    assert isinstance(remote[2], FitError) and "samples" in str(remote[2])
    for index in (0, 1):
        assert remote[index].converged
        for name in ("alpha1", "alpha2", "vertices", "params"):
            np.testing.assert_array_equal(getattr(remote[index], name), getattr(local[index], name))


def test_a_bad_problem_raises_by_default_naming_the_problem(client):
    with pytest.raises(FitError, match="samples"):
        list(dist.fit_distributed(PROBLEMS[3:], scheduler=client, options=CLOSED))


def test_a_scheduler_that_is_not_there_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(dist, "CONNECT_TIMEOUT", 1)
    with pytest.raises(FitError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        list(dist.fit_distributed(PROBLEMS[:1], scheduler="tcp://127.0.0.1:9"))
    for bad in ("", "local:0", "local:x", 5):
        with pytest.raises(FitError, match="scheduler"):
            list(dist.fit_distributed(PROBLEMS[:1], scheduler=bad))


def test_fit_command_on_a_scheduler_writes_one_result_per_file(client, tmp_path):
    folder = tmp_path / "curves"
    folder.mkdir()
    for index in (0, 1):
        np.savetxt(folder / f"c{index}.csv", FITTED[index][1], delimiter=",")
    (folder / "broken.csv").write_text("1,2\n3\n")
    out = tmp_path / "fits"
    done = subprocess.run([sys.executable, "-m", "betaverify", "fit", str(folder), "--vertices", "10", "--closed",
                           "--out-dir", str(out), "--keep-going", "--scheduler", client.scheduler.address],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, done.stderr  # a file skipped
    assert "broken.csv" in done.stderr and "Traceback" not in done.stderr
    assert "fitted 2 of 3 files" in done.stdout
    local = dict(fit_many(FITTED[:2], options=CLOSED))
    for index in (0, 1):
        written = json.loads((out / f"c{index}.csv.fit.json").read_text())
        np.testing.assert_allclose(written["alpha1"], local[index].alpha1, rtol=1e-12)
    assert sorted(p.name for p in out.iterdir()) == ["c0.csv.fit.json", "c1.csv.fit.json"]
