"""The suite's own set-up: the tests that share :func:`all_results` run in one xdist
worker, so the claims are checked once per run, not once per worker (pytest 9.2 with
pytest-xdist 3.8 silently lost the groups: every worker checked every claim); and the
run's JAX caches stay out of the user's home folder."""

import os
import subprocess
import sys
import textwrap

from . import conftest
from .conftest import ROOT


def test_an_xdist_group_runs_in_one_worker(tmp_path):
    (tmp_path / "conftest.py").write_text(textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(ROOT)!r})
        from tests.conftest import pytest_collection_modifyitems  # the hook under test
        import pytest

        @pytest.fixture(scope="session")
        def all_results():
            return {{}}
    """))
    tests = "\n".join(
        f"def test_{k}(all_results):\n    open({str(tmp_path)!r} + '/ran.{k}', 'w').write(__import__('os').environ['PYTEST_XDIST_WORKER'])\n"
        for k in range(8)
    )
    (tmp_path / "test_grouped.py").write_text(tests)
    # Other tests, so the scheduler has work to spread over both workers.
    (tmp_path / "test_free.py").write_text("\n".join(f"def test_free_{k}():\n    pass\n" for k in range(16)))
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-n", "2", "--dist", "loadgroup", "-p", "no:cacheprovider", str(tmp_path)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    workers = {(tmp_path / f"ran.{k}").read_text() for k in range(8)}
    assert len(workers) == 1, f"the group ran in {sorted(workers)}"


class _Config:
    def __init__(self):
        self.stash = {}


def test_the_run_keeps_betaverify_s_cache_out_of_the_home_folder(monkeypatch, tmp_path):
    """conftest.pytest_configure points ``betaverify fit``'s cache (BETAVERIFY_JAX_CACHE,
    default ~/.cache/betaverify/jax) at the run's folder: its own, or the caller's
    JAX_COMPILATION_CACHE_DIR (before, that case left the default, and the fit tests wrote
    into the real home cache); a caller's BETAVERIFY_JAX_CACHE wins."""
    assert not os.environ["BETAVERIFY_JAX_CACHE"].startswith(os.path.expanduser("~/.cache"))
    monkeypatch.delenv("PYTEST_XDIST_WORKER", raising=False)
    for caller in ({}, {"JAX_COMPILATION_CACHE_DIR": str(tmp_path / "jax")},
                   {"JAX_COMPILATION_CACHE_DIR": str(tmp_path / "jax"), "BETAVERIFY_JAX_CACHE": str(tmp_path / "mine")}):
        for name in ("JAX_COMPILATION_CACHE_DIR", "BETAVERIFY_JAX_CACHE"):
            monkeypatch.delenv(name, raising=False)
        for name, value in caller.items():
            monkeypatch.setenv(name, value)
        config = _Config()
        conftest.pytest_configure(config)
        try:
            expected = caller.get("BETAVERIFY_JAX_CACHE", caller.get("JAX_COMPILATION_CACHE_DIR"))
            assert os.environ["BETAVERIFY_JAX_CACHE"] == (expected or os.environ["JAX_COMPILATION_CACHE_DIR"])
        finally:
            conftest.pytest_unconfigure(config)
