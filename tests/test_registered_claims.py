"""One test per registered claim: its recomputed verdict and evidence must match
``reports/claims.json``. Every ``holds`` must say how it was decided."""

import pytest

from betaverify.claims import collect
from betaverify.claims.lock import read_lock
from betaverify.claims.model import Verdict

from .conftest import ROOT

CLAIMS = collect(ROOT)
LOCK = read_lock(ROOT / "reports" / "claims.json")


@pytest.mark.parametrize("claim_id", [c.id for c in CLAIMS])
def test_claim_verdict_matches_lock(claim_id, all_results):
    result = all_results[claim_id]
    assert result.outcome is not None, f"check failed: {result.error}"
    assert claim_id in LOCK, f"{claim_id} is not in reports/claims.json: run 'betaverify report'"
    locked = LOCK[claim_id]
    assert result.outcome.verdict.value == locked["verdict"], result.outcome.summary
    assert result.outcome.digest == locked["digest"], "evidence changed: run 'betaverify report'"
    if result.outcome.verdict is Verdict.HOLDS:
        assert result.outcome.method.strip() and (result.outcome.derived or result.outcome.evidence), (
            "a holds verdict must record how it was decided and what was derived"
        )
    if result.outcome.verdict is Verdict.OPEN:
        assert result.outcome.reason.strip(), "an open claim must say why"


def test_lock_has_no_stale_claims():
    assert sorted(LOCK) == sorted(c.id for c in CLAIMS)
