"""Shared fixtures: the project root and a scratch copy of the transcriptions."""

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def papers_copy(tmp_path) -> Path:
    """A temporary copy of papers/ that a test may mutate freely."""
    target = tmp_path / "papers"
    shutil.copytree(ROOT / "papers", target)
    return target


def replace_once(path: Path, old: str, new: str) -> None:
    """Replace exactly one occurrence of ``old`` in ``path`` (fails loudly otherwise)."""
    text = path.read_text()
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times in {path}"
    path.write_text(text.replace(old, new))


@pytest.fixture(scope="session")
def all_results():
    """Every registered claim checked once per test process, by id (shared by the
    lock and report tests so the suite does not recompute the claims)."""
    from betaverify.claims import Context, collect, run_claims

    results = run_claims(collect(ROOT), Context(ROOT / "papers"))
    return {r.claim.id: r for r in results}
