"""BB83 §2-4.1 claims (E6, E16, E3-E5, E9, E10, E12, §4 limits and tension, §4.1
surfaces): verdicts on the real transcription, and mutation tests: one changed
coefficient, index or sign in a temporary copy of papers/ changes the verdict."""

from pathlib import Path

import pytest

from .conftest import claims_of, outcome_of, replace_once

MODULES = ["derivations/bb83_systems.py", "proofs/bb83_limits.py", "proofs/bb83_surfaces_uniform.py"]


CLAIMS = claims_of(*MODULES)
PART = "bb83.s2_4.toml"

EXPECTED = {
    "BB83:2-reparam": "holds",
    "BB83:E3-E5": "erratum",
    "BB83:E6": "holds",
    "BB83:E6-count": "holds",
    "BB83:E6-normalisation": "erratum",
    "BB83:E16": "holds",
    "BB83:3-peak": "holds",
    "BB83:E9": "holds",
    "BB83:E10": "holds",
    "BB83:E12": "holds",
    "BB83:4-limit-beta2-inf": "holds",
    "BB83:4-limit-beta1-inf": "holds",
    "BB83:4-limit-beta1-0-beta2-0": "holds",
    "BB83:4-limit-beta1-0": "holds",
    "BB83:4-bias": "holds",
    "BB83:4-tension-joint": "erratum",
    "BB83:4-beta2-basis": "holds",
    "BB83:E19-E20": "holds",
    "BB83:E21": "erratum",
    "BB83:4.1-W": "erratum",
    "BB83:4.1-next-patch": "holds",
    "BB83:4.1-G2": "holds",
}


def verdict(claim_id: str, papers: Path) -> str:
    return outcome_of(CLAIMS[claim_id], papers).verdict.value


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


MUTATIONS = [
    # (claim, old text, new text, verdict after the change)
    ("BB83:E6", 'equations.d3 = "b[0,1,1] = b[-1,1,0]"', 'equations.d3 = "b[0,1,1] = b[-1,1,1]"', "erratum"),
    ("BB83:E6", 'equations.norm = "b[0,0,0] + b[-1,0,0] + b[-2,0,0] = 1"\ncounts.constraints',
     'equations.norm = "b[0,0,0] + b[-1,0,0] + b[-2,0,0] = 2"\ncounts.constraints', "erratum"),
    ("BB83:E16", 'equations.s3 = "beta1^2*b[0,2,1] + beta2*b[0,1,1] = b[-1,2,0]"',
     'equations.s3 = "beta1^2*b[0,2,1] - beta2*b[0,1,1] = b[-1,2,0]"', "erratum"),
    ("BB83:E16", 'equations.d4 = "beta1*b[-1,1,1] = b[-2,1,0]"', 'equations.d4 = "beta1^2*b[-1,1,1] = b[-2,1,0]"', "erratum"),
    ("BB83:E6-normalisation", 'equations.first = "b[1,0,0] + b[0,0,0] + b[-1,0,0] + b[-2,0,0] = 0"',
     'equations.first = "b[1,0,0] + b[0,0,0] + b[-1,0,0] + b[-2,0,0] = 1"', "holds"),
    ("BB83:E6-count", 'counts.constraints = "15"', 'counts.constraints = "16"', "refuted"),
    ("BB83:E3-E5", 'given.knot = "0"', 'given.knot = "-1"', "holds"),
    ("BB83:E9", 'given.r_min = "-2"\ngiven.r_max = "1"\ngiven.interval_start', 'given.r_min = "-1"\ngiven.r_max = "1"\ngiven.interval_start', "erratum"),
    ("BB83:E10", 'exprs.Q = "V[-2]*seg[-2] + V[-1]*seg[-1] + V[0]*seg[0] + V[1]*seg[1]"',
     'exprs.Q = "V[-2]*seg[-2] + V[-1]*seg[0] + V[0]*seg[-1] + V[1]*seg[1]"', "erratum"),
    ("BB83:E12", 'exprs.K1 = "(n2*q1[3] - n3*q1[2])/len2^2"', 'exprs.K1 = "(n2*q1[3] - n3*q1[2])/len2^3"', "erratum"),
    ("BB83:E12", 'exprs.K2 = "(n3*q1[1] - n1*q1[3])/len2^2"', 'exprs.K2 = "(n3*q1[1] + n1*q1[3])/len2^2"', "erratum"),
    ("BB83:2-reparam", 'exprs.rhs = "u^2 - 2*ui*u + ui^2"', 'exprs.rhs = "u^2 + 2*ui*u + ui^2"', "erratum"),
    ("BB83:4-limit-beta2-inf", 'exprs.b0 = "3*u^2 - 2*u^3"', 'exprs.b0 = "3*u^2 - 3*u^3"', "erratum"),
    ("BB83:4-limit-beta2-inf", 'exprs.t = "3*u^2 - 2*u^3"', 'exprs.t = "3*u^2 - u^3"', "refuted"),
    ("BB83:4-limit-beta1-inf", 'exprs.bm1 = "3*u - 3*u^2 + u^3"', 'exprs.bm1 = "3*u - 3*u^2 + 2*u^3"', "erratum"),
    ("BB83:4-limit-beta1-inf", 'given.line_from = "-2"', 'given.line_from = "-1"', "refuted"),
    ("BB83:4-limit-beta1-0-beta2-0", 'given.line_to = "1"', 'given.line_to = "2"', "refuted"),
    ("BB83:4-limit-beta1-0", 'exprs.b0 = "(2 + 3*beta2*u^2 - (2*beta2 + 2)*u^3)/(beta2 + 2)"',
     'exprs.b0 = "(2 + 3*beta2*u^2 - (2*beta2 + 1)*u^3)/(beta2 + 2)"', "erratum"),
    ("BB83:4-bias", 'exprs.ratio = "beta1"', 'exprs.ratio = "beta1^2"', "refuted"),
    ("BB83:4-tension-joint", 'given.vertex = "0"', 'given.vertex = "-1"', "holds"),
    ("BB83:4-beta2-basis", 'given.peak = "1"', 'given.peak = "2/3"', "refuted"),
    ("BB83:E21", "su[2]", "su[1]", "holds"),
    ("BB83:4.1-next-patch", 'exprs.W2 = "VV[-2,2]*su[-2] + VV[-1,2]*su[-1] + VV[0,2]*su[0] + VV[1,2]*su[1]"',
     'exprs.W2 = "VV[-2,2]*su[-2] + VV[-1,2]*su[-1] + VV[0,2]*su[0] + VV[1,2]*su[0]"', "erratum"),
    ("BB83:E19-E20", 'given.s_min = "-2"', 'given.s_min = "-1"', "erratum"),
]


@pytest.mark.parametrize("claim_id,old,new,expected", MUTATIONS,
                         ids=[f"{m[0]} changes to {m[3]} when {m[1][:30]!r} is edited" for m in MUTATIONS])
def test_one_change_in_the_transcription_changes_the_verdict(papers_copy, claim_id, old, new, expected):
    path = papers_copy / PART
    text = path.read_text()
    if old in ("su[2]",):
        path.write_text(text.replace('*su[2])', '*su[1])'))
    else:
        replace_once(path, old, new)
    assert expected != EXPECTED[claim_id]
    assert verdict(claim_id, papers_copy) == expected


def test_all_w_corrected_holds(papers_copy):
    path = papers_copy / PART
    text = path.read_text()
    for s in ("1", "0", "-1", "-2"):
        text = text.replace(f"VV[1,{s}]*su[-2]\"", f"VV[1,{s}]*su[1]\"")
    path.write_text(text)
    assert verdict("BB83:4.1-W", papers_copy) == "holds"


def test_e16_scaled_equation_still_matches(papers_copy):
    # An equation multiplied through by -2 is the same constraint.
    replace_once(papers_copy / PART, 'equations.d2 = "beta1*b[1,1,1] = b[0,1,0]"', 'equations.d2 = "-2*beta1*b[1,1,1] = -2*b[0,1,0]"')
    assert verdict("BB83:E16", papers_copy) == "holds"


def test_tension_joint_erratum_names_the_right_vertex(checked):
    outcome = checked("BB83:4-tension-joint")
    assert "V_{i-1}" in dict(outcome.correction)["vertex"]


def test_e3_e5_correction_is_the_shared_knot(checked):
    outcome = checked("BB83:E3-E5")
    correction = dict(outcome.correction)
    assert correction["knot"] == "u_{i-1}" and correction["check"] == r"\text{all differences vanish there}"


def test_e16_factor_vanishing_on_the_domain_is_no_match(papers_copy):
    # beta2*b = 0 is not b = 0 at beta2 = 0, which the domain beta2 >= 0 admits (issue #8 survivor).
    replace_once(papers_copy / PART, 'equations.d5 = "beta1*b[-2,1,1] = 0"', 'equations.d5 = "beta2*b[-2,1,1] = 0"')
    outcome = outcome_of(CLAIMS["BB83:E16"], papers_copy)
    assert outcome.verdict.value == "refuted"
    witness = dict(outcome.witness)
    assert witness["unmatched printed"] == "d5"
    assert r"\beta_{2} = 0" in witness["d5"]


def test_e16_factor_positive_on_the_domain_still_matches(papers_copy):
    # (beta1 + beta2) > 0 for beta1 > 0, beta2 >= 0: the same constraint.
    replace_once(papers_copy / PART, 'equations.d5 = "beta1*b[-2,1,1] = 0"', 'equations.d5 = "beta1*(beta1 + beta2)*b[-2,1,1] = 0"')
    assert verdict("BB83:E16", papers_copy) == "holds"


def test_nonvanishing_factors():
    import sympy

    from betaverify.symbolic.equations import bsym, multiple_of, nonvanishing

    b1, b2 = sympy.symbols("beta1 beta2")
    x = bsym(-2, 1, 1)
    domains = {"beta1": "positive", "beta2": "nonnegative"}
    assert nonvanishing(-b2 - 2 * b1**3 - 1, domains) and nonvanishing(b1 / (b2 + 12), domains)
    assert not nonvanishing(b2, domains) and not nonvanishing(b1 - 1, domains) and not nonvanishing(b1 / b2, domains)
    # Without declared domains only constants are certified.
    assert not nonvanishing(b1) and nonvanishing(sympy.Rational(-3, 2))
    assert multiple_of(b2 * x, b1 * x, domains) is None
    assert multiple_of(-2 * b1 * x, b1 * x, domains) == -2
