"""The suite's own set-up: the tests that share :func:`all_results` run in one xdist
worker, so the claims are checked once per run, not once per worker (pytest 9.2 with
pytest-xdist 3.8 silently lost the groups: every worker checked every claim)."""

import os
import subprocess
import sys
import textwrap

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
