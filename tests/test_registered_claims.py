"""One test per registered claim: its recomputed verdict and evidence must match
``reports/claims.json``. Every ``holds`` must say how it was decided."""

import pytest

from betaverify.claims import Context, collect
from betaverify.claims.engine import run_one
from betaverify.claims.lock import read_lock
from betaverify.claims.model import Verdict

from .conftest import ROOT

CLAIMS = collect(ROOT)
LOCK = read_lock(ROOT / "reports" / "claims.json")
CONTEXT = Context(ROOT / "papers")


@pytest.mark.parametrize("item", CLAIMS, ids=[c.id for c in CLAIMS])
def test_claim_verdict_matches_lock(item):
    result = run_one(item, CONTEXT)
    assert result.outcome is not None, f"check failed: {result.error}"
    assert item.id in LOCK, f"{item.id} is not in reports/claims.json: run 'betaverify report'"
    locked = LOCK[item.id]
    assert result.outcome.verdict.value == locked["verdict"], result.outcome.summary
    assert result.outcome.digest == locked["digest"], "evidence changed: run 'betaverify report'"
    if result.outcome.verdict is Verdict.HOLDS:
        assert result.outcome.method.strip() and (result.outcome.derived or result.outcome.evidence), (
            "a holds verdict must record how it was decided and what was derived"
        )


def test_lock_has_no_stale_claims():
    assert sorted(LOCK) == sorted(c.id for c in CLAIMS)
