"""BB83 §5: zero first derivatives of the interpolated betas at the joints preserve G1
(E13, E14), on the real transcription and on copies with the printed orders changed."""

import pytest

from .conftest import claims_of, mutated_papers, outcome_of

CLAIMS = claims_of("proofs/bb83_zero_slopes.py")
PART = "bb83.s5.toml"
ENTRY = '"5-zero-slopes-G1"'

EXPECTED = {"BB83:5-zero-slopes-G1": "holds"}


def test_every_claim_of_the_module_has_an_expected_verdict():
    assert sorted(CLAIMS) == sorted(EXPECTED)


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


def test_the_evidence_shows_e15_fails_and_the_condition_is_needed(checked):
    evidence = dict(checked("BB83:5-zero-slopes-G1").evidence)
    assert set(evidence) == {"E15 is not implied", "E14 with beta1's order-1 derivative 1 on the right, alphas (2, 1)"}
    for text in evidence.values():  # "$<point>:\ \text{residual} = <value>$", the value exact and nonzero
        value = text.rpartition(r"\text{residual} = ")[2].rstrip("$").strip()
        assert value and value != "0", text


@pytest.mark.parametrize("old, new, refuted_equation", [
    ('given.holds_to = "1"', 'given.holds_to = "2"', "E15"),          # zero slopes do not give G2
    ('given.vanishing_order = "1"', 'given.vanishing_order = "2"', "E14"),  # zero curvatures of the betas do not give G1
])
def test_a_wrong_order_is_refuted_at_the_equation_that_fails(tmp_path, old, new, refuted_equation):
    papers = mutated_papers(tmp_path, PART, old, new, entry=ENTRY)
    outcome = outcome_of(CLAIMS["BB83:5-zero-slopes-G1"], papers)
    assert outcome.verdict.value == "refuted"
    assert set(dict(outcome.witness)) == {refuted_equation}
