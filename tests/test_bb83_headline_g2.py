"""BB83 headline claims: E26 (quintic Hermite), G2 under E26 (P4), and the P5 counter-example.

Each claim is run on the real transcription, then on a temporary copy of
``papers/`` with one coefficient, index/sign or printed digit changed: the
verdict must change. Checking-side mutations swap the interpolant or the joint
rule in the proof functions.
"""

from __future__ import annotations

import importlib.util
import sys

import pytest
import sympy

from betaverify.claims import collect
from betaverify.symbolic.continuous import hermite_interpolant, quintic_hermite
from betaverify.symbolic.geometry import (
    composite_jet,
    cross,
    curvature_vector,
    g2_rule,
    interpolant_from,
    jet,
    joint_residuals,
    same_direction,
)

from .conftest import ROOT, mutated_papers, outcome_of

PART = "bb83.s5.toml"
u, beta1, beta2 = sympy.symbols("u beta1 beta2")
p1, p2 = sympy.symbols("p1 p2")


@pytest.fixture(scope="module")
def claims():
    return {c.id: c for c in collect(ROOT)}


def verdict(claims, claim_id, papers):
    return outcome_of(claims[claim_id], papers)


def mutated(tmp_path, entry, old, new):
    return mutated_papers(tmp_path, PART, old, new, entry=entry)


def _module(name):
    path = ROOT / "proofs" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"_test_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


# ----------------------------------------------------------------------------- verdicts as transcribed

EXPECTED = {
    "BB83:E26": "holds",
    "BB83:E26-constraints": "holds",
    "BB83:E26-factored": "holds",
    "BB83:E26-range": "holds",
    "BB83:5.4-hermite-derivative": "holds",
    "BB83:5.4-hermite-midpoint": "erratum",
    "BB83:P4": "holds",
    "BB83:P4-sum": "holds",
    "BB83:5-E26-G2": "holds",
    "BB83:E11-E12-sufficiency": "erratum",
    "BB83:P5-hermite": "holds",
    "BB83:P5-d1lft": "holds",
    "BB83:P5-d1rgh": "holds",
    "BB83:P5-tangents": "holds",
    "BB83:P5-control": "holds",
    "BB83:P5-control-tangents": "holds",
    "BB83:5-linear-fails": "holds",
    "BB83:5-cubic-hermite-fails": "holds",
    "BB83:5-quintic-constant-derivative-fails": "holds",
}


@pytest.mark.parametrize("claim_id", sorted(EXPECTED), ids=lambda c: f"{c} has its expected verdict")
def test_verdict(checked, claim_id):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


def test_midpoint_erratum_names_the_corrected_index(checked):
    outcome = checked("BB83:5.4-hermite-midpoint")
    correction = dict(outcome.correction)["midpoint"]
    assert "alpha_{im1}" in correction and "ip1" not in correction
    assert "printed} = \\frac{1}{2}" in dict(outcome.witness)["midpoint"]


def test_range_certificate_lists_bernstein_coefficients(checked):
    evidence = dict(checked("BB83:E26-range").evidence)
    assert evidence["Bernstein coefficients of s on [0,1]"].startswith("0, 0, 0, 1, 1, 1")


def test_p5_far_data_do_not_matter(checked):
    evidence = dict(checked("BB83:P5-d1lft").evidence)
    assert evidence["symbols left in d1lft (v0, v4, far alphas, d2u absent)"] == "v1, v2, v3"


def test_p5_tangents_differ_exactly(checked):
    evidence = dict(checked("BB83:P5-tangents").evidence)
    assert evidence["cross product z (exact)"] == r"$\frac{324000}{6539203}$"


def test_cubic_hermite_fails_first_at_g2(checked):
    evidence = dict(checked("BB83:5-cubic-hermite-fails").evidence)
    assert evidence["first failing order"] == "G2"
    assert evidence["cross product z of the tangents"] == "$0$"


@pytest.mark.parametrize("claim_id", ["BB83:5-linear-fails", "BB83:5-quintic-constant-derivative-fails"])
def test_other_schemes_fail_already_at_g1(checked, claim_id):
    assert dict(checked(claim_id).evidence)["first failing order"] == "G1"


# ----------------------------------------------------------------------------- transcription mutations

MUTATIONS = [
    # (claim, entry, old, new, verdict after the change)
    ("BB83:E26", "E26", "10*(alpha_i - alpha_im1)*u^3", "11*(alpha_i - alpha_im1)*u^3", "erratum"),
    ("BB83:E26", "E26", '"alpha_im1 + (alpha_i', '"alpha_i + (alpha_i', "erratum"),
    ("BB83:E26", "E26", "- 15*(alpha_i", "+ 15*(alpha_i", "erratum"),
    ("BB83:E26-constraints", "E26-constraints", '"0 = 2*Hc"', '"0 = 3*Hc"', "erratum"),
    ("BB83:E26-constraints", "E26-constraints", '"alpha_i = Ha', '"alpha_im1 = Ha', "erratum"),
    ("BB83:E26-factored", "E26-factored", "(6*u - 15)", "(6*u - 16)", "erratum"),
    ("BB83:E26-factored", "E26-factored", "(alpha_i - alpha_im1)", "(alpha_ip1 - alpha_im1)", "erratum"),
    ("BB83:E26-range", "E26", "10*(alpha_i - alpha_im1)*u^3", "11*(alpha_i - alpha_im1)*u^3", "refuted"),
    ("BB83:E26-range", "E26", "+ 6*(alpha_i", "- 6*(alpha_i", "refuted"),
    ("BB83:5.4-hermite-derivative", "\"5.4-hermite\"", "30*(alpha_i", "31*(alpha_i", "erratum"),
    ("BB83:5.4-hermite-derivative", "\"5.4-hermite\"", "u^2*(1 - u)^2", "u^2*(1 + u)^2", "erratum"),
    ("BB83:5.4-hermite-midpoint", "\"5.4-hermite\"", "(alpha_i + alpha_ip1)/2", "(alpha_im1 + alpha_i)/2", "holds"),
    # ("BB83:P4", "P4", "10*(p2 - p1)*u^3", "11*(p2 - p1)*u^3"): test_refutation_of_p4_carries_an_exact_witness
    ("BB83:P4", "P4", '"V3", "alml", "alcc"', '"V3", "alml", "alpl"', "refuted"),
    ("BB83:P4", "P4", "+ a2cc*CL[1]", "- a2cc*CL[1]", "refuted"),
    ("BB83:P4", "E13-E15", "+ beta2*QL[1]", "- beta2*QL[1]", "refuted"),
    ("BB83:5-E26-G2", "E26", "- 15*(alpha_i", "- 14*(alpha_i", "refuted"),
    ("BB83:5-E26-G2", "E13-E15", '"beta1*QL[1]', '"beta1^2*QL[1]', "refuted"),
    ("BB83:E11-E12-sufficiency", "E13-E15", '"beta1^2*QL[2]', '"beta1*QL[2]', "refuted"),
    # the paper restricting beta1 to beta1 > 0 instead of 'for any beta1'
    ("BB83:E11-E12-sufficiency", "E13-E15", 'flags.beta1_any = "1"', 'flags.beta1_any = "0"', "holds"),
    ("BB83:E11-E12-sufficiency", "E11-E12", '"nQ1^4"', '"nQ1^3"', "refuted"),
    ("BB83:P5-hermite", "P5-hermite", "30*d1u", "31*d1u", "erratum"),
    ("BB83:P5-hermite", "P5-hermite", "- (6*(p1 - p2)", "+ (6*(p1 - p2)", "erratum"),
    ("BB83:P5-d1lft", "P5-run1", "9528*v2", "9529*v2", "erratum"),
    ("BB83:P5-d1lft", "P5-run1", "(147*v3 + 9528*v2 - 9675*v1)", "(147*v1 + 9528*v2 - 9675*v3)", "erratum"),
    ("BB83:P5-d1lft", "P5-run1", 'given.d1u = "5"', 'given.d1u = "4"', "erratum"),
    ("BB83:P5-d1rgh", "P5-run1", "- 121875*v1", "+ 121875*v1", "erratum"),
    ("BB83:P5-d1rgh", "P5-run1", "117240*v2", "117241*v2", "erratum"),
    ("BB83:P5-tangents", "P5-run1", '"0.3075669231657496"', '"0.3075669231657497"', "erratum"),
    ("BB83:P5-tangents", "P5-run1", '"-0.9232862886798293"', '"-0.9232862886798292"', "erratum"),
    ("BB83:P5-tangents", "P5-run1", '[["-2", "4"]', '[["-1", "4"]', "erratum"),
    ("BB83:P5-control", "P5-run0", "72*v2", "73*v2", "erratum"),
    ("BB83:P5-control", "P5-run0", "(15*v3 + 360*v2 - 375*v1)", "(15*v1 + 360*v2 - 375*v3)", "erratum"),
    ("BB83:P5-control-tangents", "P5-run0", '"4.424144032022784"', '"4.424144032022785"', "erratum"),
    ("BB83:P5-control-tangents", "P5-run0", 'rd1 = "-0.3807498052542948"', 'rd1 = "0.3807498052542948"', "erratum"),
    ("BB83:5-cubic-hermite-fails", "5-other-schemes", 'cubic_degree = "3"', 'cubic_degree = "5"', "refuted"),
    # an even degree names no two-point Hermite scheme: open, not a crash (a mutation-run check failure)
    ("BB83:5-cubic-hermite-fails", "5-other-schemes", 'cubic_degree = "3"', 'cubic_degree = "4"', "open"),
]


@pytest.mark.parametrize(
    "claim_id,entry,old,new,after",
    MUTATIONS,
    ids=[f"{m[0]}: {m[2]!r} -> {m[3]!r} gives {m[4]}" for m in MUTATIONS],
)
def test_mutation_changes_verdict(claims, tmp_path, claim_id, entry, old, new, after):
    before = EXPECTED[claim_id]
    assert after != before
    papers = mutated(tmp_path, entry, old, new)
    assert verdict(claims, claim_id, papers).verdict.value == after


def test_corrected_midpoint_is_digit_sensitive(claims, tmp_path):
    # The printed midpoint is an erratum; on the corrected index a changed digit of u must break it again.
    old = '(alpha_i + alpha_ip1)/2"\ngiven.u_mid = "0.5"'
    fixed = mutated(tmp_path / "a", "\"5.4-hermite\"", old, '(alpha_im1 + alpha_i)/2"\ngiven.u_mid = "0.5"')
    assert verdict(claims, "BB83:5.4-hermite-midpoint", fixed).verdict.value == "holds"
    shifted = mutated(tmp_path / "b", "\"5.4-hermite\"", old, '(alpha_im1 + alpha_i)/2"\ngiven.u_mid = "0.4"')
    assert verdict(claims, "BB83:5.4-hermite-midpoint", shifted).verdict.value == "erratum"


def test_refutation_of_p4_carries_an_exact_witness(claims, tmp_path):
    papers = mutated(tmp_path, "P4", "10*(p2 - p1)*u^3", "11*(p2 - p1)*u^3")
    outcome = verdict(claims, "BB83:P4", papers)
    assert outcome.verdict.value == "refuted" != EXPECTED["BB83:P4"]
    assert outcome.witness and all("residual" in text for _, text in outcome.witness)


# ----------------------------------------------------------------------------- checking-side mutations

VL, V1, V2, V3, VR = sympy.symbols("VL V1 V2 V3 VR")
ALPHAS = sympy.symbols("alml alcc alpl a2ml a2cc a2pl")
LEFT = [VL, V1, V2, V3, ALPHAS[0], ALPHAS[1], ALPHAS[3], ALPHAS[4]]
RIGHT = [V1, V2, V3, VR, ALPHAS[1], ALPHAS[2], ALPHAS[4], ALPHAS[5]]


def test_proof_with_e26_and_g2_rule_has_zero_residuals():
    result = joint_residuals(lambda a, b: quintic_hermite(a, b), g2_rule, LEFT, RIGHT)
    assert result["residuals"] == [0, 0, 0]


def test_nonzero_end_derivatives_break_e14():
    h = hermite_interpolant([(0, 0, p1), (0, 1, p2), (1, 0, 1), (1, 1, 1), (2, 0, 0), (2, 1, 0)])
    residuals = joint_residuals(interpolant_from(h, p1, p2), g2_rule, LEFT, RIGHT)["residuals"]
    assert residuals[0] == 0 and residuals[1] != 0


def test_rule_without_beta2_breaks_e15():
    def no_beta2(b1, b2, left, right):
        return g2_rule(b1, 0, left, right)

    residuals = joint_residuals(lambda a, b: quintic_hermite(a, b), no_beta2, LEFT, RIGHT)["residuals"]
    assert residuals[:2] == [0, 0] and residuals[2] != 0


def test_quintic_with_zero_derivatives_is_not_a_counter_example():
    p5 = _module("bb83_p5")
    outcome = p5.scheme_fails(quintic_hermite(p1, p2), "E26", "zero end derivatives")
    assert outcome.verdict.value == "refuted"


def test_sufficiency_fails_for_a_wrong_rule():
    p4 = _module("bb83_p4")
    nq1 = sympy.Symbol("nQ1")
    jumps = p4.sufficiency(lambda b1, b2, a, c: ([b1 * x for x in a], [b1 * y + b2 * x for x, y in zip(a, c)]),
                           nq1, nq1**4)
    assert all(x == 0 for x in jumps["T"])
    assert any(x != 0 for x in jumps["K (left grouping)"])


def test_range_certificate_rejects_an_overshooting_weight():
    hermite = _module("bb83_hermite")
    a, b = sympy.symbols("alpha_im1 alpha_i")
    status, point = hermite.range_certificate(a + (b - a) * (3 * u**2 - 2 * u**3) * 2 - (b - a) * u**3 * 0)
    assert status == "fails"


# ----------------------------------------------------------------------------- geometry helpers


def test_composite_jet_matches_direct_differentiation():
    b = beta1**2 * u**3 / (beta2 + 1) + beta1 * u
    f1, f2 = 2 + u**2, 1 + 3 * u**3
    direct = b.subs({beta1: f1, beta2: f2}, simultaneous=True)
    for at in (sympy.Integer(0), sympy.Integer(1), sympy.Rational(1, 3)):
        got = composite_jet(b, jet(f1, at), jet(f2, at), at)
        want = jet(direct, at)
        assert all(sympy.simplify(g - w) == 0 for g, w in zip(got, want))


def test_curvature_vector_of_a_circle_points_to_the_centre():
    # Q(u) = r (cos u, sin u) at u = 0: Q' = (0, r), Q'' = (-r, 0); K = (-1/r, 0).
    r = sympy.Integer(3)
    assert curvature_vector((0, r), (-r, 0)) == (sympy.Rational(-1, 3), 0)


def test_same_direction_is_exact():
    assert same_direction((1, 2), (3, 6))
    assert not same_direction((1, 2), (-1, -2))
    assert not same_direction((1, 2), (1, sympy.Rational(2000001, 1000000)))
    assert cross((1, 0), (0, 1)) == (0, 0, 1)


def test_curvature_vector_rejects_a_singular_point():
    with pytest.raises(ValueError, match="singular"):
        curvature_vector((0, 0), (1, 0))
