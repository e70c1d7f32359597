"""BB83 §5.4 (convex hull) and §6 (naive scheme): verdicts, exact evidence, and
mutation tests (a changed coefficient, index or sign in a copy of papers/ must
change the verdict; a tampered certificate must not verify)."""

from __future__ import annotations

import pytest
import sympy

from betaverify.claims import collect
from betaverify.symbolic.certificates import bernstein_certificate, bernstein_coefficients, check_certificate

from .conftest import ROOT, mutated_papers, outcome_of, replace_once

CLAIMS = {c.id: c for c in collect(ROOT)}


def verdict(claim_id, papers):
    return outcome_of(CLAIMS[claim_id], papers)


mutated = mutated_papers


# -- certificates -------------------------------------------------------------

def test_bernstein_coefficients_of_smoothstep_quintic():
    u = sympy.Symbol("u")
    assert bernstein_coefficients(10 * u**3 - 15 * u**4 + 6 * u**5, u) == [0, 0, 0, 1, 1, 1]


def test_certificate_rejects_negative_and_tampered():
    u, x = sympy.symbols("u x")
    p = (1 - u) ** 2 + x * u
    cert = bernstein_certificate(p, u, (x,))
    assert check_certificate(cert, p).valid
    assert not check_certificate(cert.negated(1), p).valid
    q = u**2 - u + sympy.Rational(1, 5)  # positive minimum but a negative Bernstein coefficient
    assert not check_certificate(bernstein_certificate(q, u, ()), q).valid


# -- §5.4 ---------------------------------------------------------------------

@pytest.mark.parametrize("claim_id", [
    "BB83:5.4-partition-of-unity", "BB83:5.4-segments-nonnegative", "BB83:5.4-b-1-terms-nonnegative",
    "BB83:5.4-hermite-nonnegative", "BB83:5.4-hull", "BB83:E27",
])
def test_hull_pieces_hold(claim_id, checked):
    assert checked(claim_id).verdict.value == "holds"


def test_segment_certificate_coefficients_are_printed_in_evidence(checked):
    evidence = dict(checked("BB83:5.4-segments-nonnegative").evidence)
    assert "Bernstein coefficients of delta*bm1 in u" in evidence
    assert r"2 \beta_{1}^{3}" in evidence["Bernstein coefficients of delta*bm1 in u"]


def test_b_minus1_derivative_erratum(checked):
    out = checked("BB83:5.4-b-1-derivatives")
    assert out.verdict.value == "erratum"
    assert dict(out.correction) == {"d2": r"3 \left(u - 1\right) \left(u + 1\right)"}
    assert "printed} = 3" in dict(out.witness)["d2"] and "derived} = -3" in dict(out.witness)["d2"]


def test_b_minus1_derivative_corrected_transcription_holds(tmp_path):
    papers = mutated(tmp_path, "bb83.s5_4.toml", 'exprs.d2 = "3*(u - 1)*(u - 1)"', 'exprs.d2 = "3*(u - 1)*(u + 1)"')
    assert verdict("BB83:5.4-b-1-derivatives", papers).verdict.value == "holds"


def test_tampered_segment_certificate_does_not_prove(tmp_path):
    module = CLAIMS["BB83:5.4-hull"].check.__globals__
    certs = module["segment_certificates"]()
    decide = module["decide_segments_nonnegative"]
    assert decide(certs).verdict.value == "holds"
    for r in certs:
        for k in range(4):
            if certs[r].coefficients[k] != 0:
                tampered = {**certs, r: certs[r].negated(k)}
                assert decide(tampered).verdict.value == "open"


def test_a_permuted_e27_is_an_erratum_though_its_hull_still_holds(tmp_path):
    # the vertices paired with the segments in reverse: still a convex combination, but not E10's sum
    papers = mutated(tmp_path, "bb83.s5_4.toml", 'exprs.Q = "V[-2]*seg[-2] + V[-1]*seg[-1] + V[0]*seg[0] + V[1]*seg[1]"',
                     'exprs.Q = "V[-2]*seg[1] + V[-1]*seg[0] + V[0]*seg[-1] + V[1]*seg[-2]"')
    assert verdict("BB83:E27", papers).verdict.value == "erratum"
    assert verdict("BB83:5.4-hull", papers).verdict.value == "holds"


@pytest.mark.parametrize("file,old,new,claim_id,expected", [
    ("bb83.s5_4.toml", 'given.u_max = "1"', 'given.u_max = "2"', "BB83:5.4-segments-nonnegative", "refuted"),
    ("bb83.s5_4.toml", 'given.beta1_min = "0"', 'given.beta1_min = "-1"', "BB83:5.4-segments-nonnegative", "refuted"),
    ("bb83.s5_4.toml", "V[1]*seg[1]", "V[1]*seg[0]", "BB83:5.4-hull", "refuted"),
    ("bb83.s5_4.toml", "V[1]*seg[1]", "V[1]*seg[0]", "BB83:E27", "erratum"),
    ("bb83.s5_4.toml", 'given.last_vertex = "1"', 'given.last_vertex = "0"', "BB83:5.4-hull", "erratum"),
    ("bb83.s5_4.toml", 'exprs.sum = "1"', 'exprs.sum = "2"', "BB83:5.4-partition-of-unity", "erratum"),
    ("bb83.s5_4.toml", 'exprs.p2 = "u^3 - 3*u + 2"', 'exprs.p2 = "u^3 - 3*u + 3"', "BB83:5.4-b-1-terms-nonnegative", "erratum"),
])
def test_hull_mutations(tmp_path, file, old, new, claim_id, expected):
    assert verdict(claim_id, mutated(tmp_path, file, old, new)).verdict.value == expected


@pytest.mark.parametrize("old,new,named", [
    # a larger range is a weaker hull, still true: the issue #8 survivor; it names V[-3], of weight 0
    ('given.first_vertex = "-2"', 'given.first_vertex = "-3"', "V[-3]"),
    # a smaller range misses V[1], which the segment depends on
    ('given.last_vertex = "1"', 'given.last_vertex = "0"', "V[1]"),
])
def test_hull_range_must_be_the_vertices_of_nonzero_weight(tmp_path, old, new, named):
    out = verdict("BB83:5.4-hull", mutated(tmp_path, "bb83.s5_4.toml", old, new))
    assert out.verdict.value == "erratum"
    assert dict(out.correction) == {"hull vertices": "V[-2]..V[1]"}
    assert set(dict(out.witness)) == {named}


# -- §6 -----------------------------------------------------------------------

@pytest.mark.parametrize("claim_id,expected", [
    ("BB83:E34", "holds"), ("BB83:E35", "erratum"), ("BB83:E36", "holds"), ("BB83:E37", "holds"),
    ("BB83:E37-delta", "holds"), ("BB83:6-dependencies", "erratum"), ("BB83:6-sum-not-one", "erratum"),
    ("BB83:6-translation", "holds"),
    ("BB83:6-independent-of-alpha2", "erratum"), ("BB83:6-sum-below-one", "refuted"),
    ("BB83:6-sum-below-one-corrected-premise", "holds"),
])
def test_naive_verdicts(claim_id, expected, checked):
    assert checked(claim_id).verdict.value == expected


def test_e35_names_the_term_that_is_not_at_the_knot(checked):
    out = checked("BB83:E35")
    assert dict(out.correction) == {"sum": "b_{i+1,0}(0) + b_{i,-1}(0) + b_{i-1,-2}(0) = 1"}
    assert dict(out.witness)["b_{i,-2}(0)"] == "is $B_{i}(u_{i+1})$"


def test_e35_holds_with_the_term_the_next_sentence_substitutes(tmp_path):
    papers = mutated(tmp_path, "bb83.s6.toml", 'given.term3_basis = "0"', 'given.term3_basis = "-1"')
    assert verdict("BB83:E35", papers).verdict.value == "holds"


def test_dependency_lists_are_e9s_shifted_by_two_and_sum_not_one_shares_the_shift(checked):
    lists, joints = checked("BB83:6-dependencies"), checked("BB83:6-sum-not-one")
    assert dict(lists.correction)["bm2"] == r"$\alpha$ at $u_{i-3}, \dots, u_{i-1}$"
    assert dict(joints.correction) == {"altered joints": "$u_{i-3}$ and $u_{i+2}$"}
    assert dict(lists.evidence)["index shift"] == dict(joints.evidence)["index shift"] == "printed minus derived joint index: $+2$"
    assert "BB83:6-dependencies" in joints.summary


def test_dependency_lists_and_altered_joints_under_e9_hold(tmp_path):
    papers = tmp_path / "papers"
    mutated(tmp_path, "bb83.s6.toml", 'given.bm2_first = "-1"', 'given.bm2_first = "-3"')
    for old, new in [('given.bm2_last = "1"', 'given.bm2_last = "-1"'),
                     ('given.bm1_first = "0"', 'given.bm1_first = "-2"'), ('given.bm1_last = "2"', 'given.bm1_last = "0"'),
                     ('given.b0_first = "1"', 'given.b0_first = "-1"'), ('given.b0_last = "3"', 'given.b0_last = "1"'),
                     ('given.b1_first = "2"', 'given.b1_first = "0"'), ('given.b1_last = "4"', 'given.b1_last = "2"'),
                     ('given.altered_left = "-1"', 'given.altered_left = "-3"'),
                     ('given.altered_right = "4"', 'given.altered_right = "2"')]:
        replace_once(papers / "bb83.s6.toml", old, new)
    assert verdict("BB83:6-dependencies", papers).verdict.value == "holds"
    assert verdict("BB83:6-sum-not-one", papers).verdict.value == "holds"


def test_altered_joints_on_one_side_are_refuted_not_a_crash(tmp_path):
    # u_{i-3} twice: each alters one segment, but they are not the two outer joints
    papers = mutated(tmp_path, "bb83.s6.toml", 'given.altered_left = "-1"', 'given.altered_left = "-3"')
    replace_once(papers / "bb83.s6.toml", 'given.altered_right = "4"', 'given.altered_right = "-3"')
    out = verdict("BB83:6-sum-not-one", papers)
    assert out.verdict.value == "refuted" and "outer joints" in dict(out.witness)


def test_translation_witness_is_exact(checked):
    evidence = dict(checked("BB83:6-translation").evidence)
    assert evidence["Q(V + t)"] != evidence["Q(V) + t"]
    assert evidence["sum of weights"] == r"$\frac{1297}{1296}$"


def test_sum_below_one_witness_exceeds_one(checked):
    out = checked("BB83:6-sum-below-one")
    value = dict(out.witness)["sum at u_i after raising"].split(r" \approx")[0]
    assert value == r"\frac{146900297790}{146807036629}"


@pytest.mark.parametrize("old,new,part", [
    ("8*alpha1[0] + 4) + alpha1[1]^3", "8*alpha1[0] + 5) + alpha1[1]^3", "t1"),
    ("(6*alpha1[-1]*t1)*u", "(6*alpha1[0]*t1)*u", "b0"),
    ("- (6*alpha1[1]^3*t2)*u", "+ (6*alpha1[1]^3*t2)*u", "bm2"),
    ("+ (4*alpha2[0] + 8*alpha1[0]^2 + 8*alpha1[0])\"", "+ (4*alpha2[0] + 8*alpha1[0]^2 + 9*alpha1[0])\"", "t2"),
    ("/(alpha1[0] + 1)\"", "/(alpha1[0] + 2)\"", "t3"),
    # a symbol of no joint of the segment (alpha2 at joint -2): the check once crashed converting it
    ('where.t2 = "alpha2[-1]*', 'where.t2 = "alpha2[-2]*', "t2"),
    ("- (alpha2[-1] + 2*(alpha1[-1] + 1)^2)*t1)", "- (alpha2[-2] + 2*(alpha1[-1] + 1)^2)*t1)", "t3"),
])
def test_e37_mutations_name_the_wrong_part(tmp_path, old, new, part):
    out = verdict("BB83:E37", mutated(tmp_path, "bb83.s6.toml", old, new))
    assert out.verdict.value == "erratum"
    assert part in dict(out.correction)


@pytest.mark.parametrize("old,new,claim_id,expected", [
    ('equations.s5 = "alpha1[2]^2*b[-2,2,1] + alpha2[2]*b[-2,1,1] = 0"',
     'equations.s5 = "alpha1[1]^2*b[-2,2,1] + alpha2[1]*b[-2,1,1] = 0"', "BB83:E34", "erratum"),
    ('equations.d3 = "alpha1[0]*b[0,1,1] = b[-1,1,0]"', 'equations.d3 = "alpha1[-1]*b[0,1,1] = b[-1,1,0]"', "BB83:E34", "erratum"),
    ('where.delta = "(2*t1) +', 'where.delta = "(3*t1) +', "BB83:E37-delta", "erratum"),
    ('given.bm1_last = "2"', 'given.bm1_last = "3"', "BB83:6-dependencies", "erratum"),
    ('given.altered_right = "4"', 'given.altered_right = "3"', "BB83:6-sum-not-one", "refuted"),
])
def test_naive_mutations(tmp_path, old, new, claim_id, expected):
    assert verdict(claim_id, mutated(tmp_path, "bb83.s6.toml", old, new)).verdict.value == expected


def test_independence_holds_under_the_exact_condition(tmp_path):
    old = 'given."alpha1[1]" = "alpha1[-1]"\ngiven."alpha2[1]" = "alpha2[-1]"\nexprs.varied'
    new = 'given."alpha1[-1]" = "1"\ngiven."alpha1[0]" = "1"\ngiven."alpha1[1]" = "1"\ngiven."alpha2[1]" = "alpha2[-1]"\nexprs.varied'
    out = verdict("BB83:6-independent-of-alpha2", mutated(tmp_path, "bb83.s6.toml", old, new))
    assert out.verdict.value == "holds"


def test_sum_below_one_holds_when_all_alpha1_are_one(tmp_path):
    old = 'given."alpha1[1]" = "alpha1[-1]"\ngiven."alpha2[1]" = "alpha2[-1]"\nexprs.raised'
    new = "\n".join(f'given."alpha1[{k}]" = "1"' for k in (-2, -1, 0, 1, 2)) + '\ngiven."alpha2[1]" = "alpha2[-1]"\nexprs.raised'
    out = verdict("BB83:6-sum-below-one", mutated(tmp_path, "bb83.s6.toml", old, new))
    assert out.verdict.value == "holds"


def test_a_wrong_printed_delta_makes_e37_an_erratum_too(tmp_path):
    # the segments are printed over delta: E37 may not hold while E37-delta finds delta wrong
    papers = mutated(tmp_path, "bb83.s6.toml", "+ (2*alpha1[1]^3*t2)\"", "+ (3*alpha1[1]^3*t2)\"")
    for claim_id in ("BB83:E37", "BB83:E37-delta"):
        outcome = verdict(claim_id, papers)
        assert outcome.verdict.value == "erratum" and "delta" in dict(outcome.correction), claim_id


def test_a_symbol_of_no_joint_of_the_segment_makes_that_segment_wrong(tmp_path):
    # alpha2 at u_{i-2} in b0, which depends on u_{i-1}..u_{i+1} only: b0 is wrong, not a failed check
    papers = mutated(tmp_path, "bb83.s6.toml", "(3*(alpha2[-1] + 2*alpha1[-1]^2)*t1)*u^2",
                     "(3*(alpha2[-2] + 2*alpha1[-1]^2)*t1)*u^2")
    outcome = verdict("BB83:E37", papers)
    assert outcome.verdict.value == "erratum" and set(dict(outcome.correction)) == {"b0"}
