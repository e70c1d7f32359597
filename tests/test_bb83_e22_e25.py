"""BB83 §5 E22-E25: the derivatives of a term of E17 with u-dependent betas, on the real
transcription and on copies with one printed item changed."""

import pytest

from .conftest import claims_of, mutated_papers, outcome_of, signature

CLAIMS = claims_of("proofs/bb83_e22_e25.py")
PART = "bb83.s5_e22.toml"

EXPECTED = {"BB83:E23": "holds", "BB83:E24": "holds", "BB83:E25": "erratum", "BB83:5-E23-E25-argument": "holds"}


def test_every_claim_of_the_module_has_an_expected_verdict():
    assert sorted(CLAIMS) == sorted(EXPECTED)


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


def test_e25_names_the_one_wrong_term_and_its_correction(checked):
    outcome = checked("BB83:E25")
    assert "t2 printed wrong" in outcome.summary
    assert dict(outcome.correction) == {"t2": r"- \frac{b^{m} c_{0} dl_{2} u^{n}}{dl^{2}}"}


@pytest.mark.parametrize("claim_id, old, new, expected", [
    # delta'' in the second term, where the printed beta'' belongs to no term of the derivative
    ("BB83:E25", '"-c0*b^m*b2*u^n/dl^2"', '"-c0*b^m*dl2*u^n/dl^2"', ("holds", ())),
    # a second wrong term: no single term corrects the sum, so the whole derivative is the correction
    ("BB83:E25", '"-2*c0*n*b^m*dl1*u^(n - 1)/dl^2"', '"-2*c0*n*b^m*dl1*u^(n - 2)/dl^2"', ("erratum", ("E25",))),
    ("BB83:E23", '"-c0*b^p*dl1*u^q/dl^2"', '"-c0*b^p*dl1*u^q/dl"', ("erratum", ("t3",))),
    ("BB83:E23", '"c0*b^p*u^q/dl"', '"c0*b^p*u^q/dl^2"', ("refuted", ())),
    # beta'' for beta': the witness must be a point where the sums differ (a fixed point with b1 = b2 did not)
    ("BB83:E23", '"c0*p*b^(p - 1)*b1*u^q/dl"', '"c0*p*b^(p - 1)*b2*u^q/dl"', ("erratum", ("t2",))),
    ("BB83:E24", '"beta2d + 6*beta1^2*beta1d + 8*beta1*beta1d + 4*beta1d"',
     '"beta2d + 6*beta1^2*beta1d + 4*beta1*beta1d + 4*beta1d"', ("erratum", ("delta1",))),
    ("BB83:E24", '+ 8*beta1d^2"', '+ 4*beta1d^2"', ("erratum", ("delta2",))),
    # a term without a derivative of the betas besides the first: the argument fails
    ("BB83:5-E23-E25-argument", '"c0*m*b^(m - 1)*b2*u^n/dl"', '"c0*m*b^(m - 1)*b*u^n/dl"', ("refuted", ())),
    ("BB83:5-E23-E25-argument", '"c0*q*b^p*u^(q - 1)/dl"', '"c0*q*b^p*u^q/dl"', ("refuted", ())),
])
def test_one_changed_item_changes_the_verdict(tmp_path, claim_id, old, new, expected, checked):
    assert signature(checked(claim_id)) != expected
    outcome = outcome_of(CLAIMS[claim_id], mutated_papers(tmp_path, PART, old, new))
    assert signature(outcome) == expected
