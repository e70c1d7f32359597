"""BB83 §5.6 (evaluation cost), §5.7 (continuously-shaped surfaces) and the degree
statements: verdicts on the real transcription, and transcription mutations that
must change them (one printed count, index or coefficient at a time)."""

from pathlib import Path

import pytest
import sympy

from betaverify.claims import Context, collect
from betaverify.claims.engine import run_one
from betaverify.claims.mutate import _wrong_parts

from .conftest import ROOT

CLAIMS = {c.id: c for c in collect(ROOT) if c.module.endswith(("bb83_evaluation_cost.py", "bb83_surfaces_continuous.py", "bb83_degrees.py"))}


def verdict(claim_id: str, papers: Path) -> str:
    result = run_one(CLAIMS[claim_id], Context(papers))
    assert result.outcome is not None, result.error
    return result.outcome.verdict.value


def fine(outcome) -> tuple[str, frozenset[str]]:
    """The verdict and the parts it names wrong or unresolved, as mutation testing compares them."""
    return outcome.verdict.value, _wrong_parts(outcome)


def fine_verdict(claim_id: str, papers: Path) -> tuple[str, frozenset[str]]:
    result = run_one(CLAIMS[claim_id], Context(papers))
    assert result.outcome is not None, result.error
    return fine(result.outcome)


def edit_entry(papers: Path, file: str, entry: str, old: str, new: str) -> None:
    """Replace exactly one occurrence of ``old`` inside the block of ``[entry.<entry>]``."""
    path = papers / file
    text = path.read_text()
    start = text.index(f"[entry.{entry}]\n")
    end = text.find("\n[entry.", start + 1)
    end = len(text) if end < 0 else end
    block = text[start:end]
    assert block.count(old) == 1, f"{old!r} occurs {block.count(old)} times in entry {entry}"
    path.write_text(text[:start] + block.replace(old, new) + text[end:])


S57, S56 = "bb83.s5_7.toml", "bb83.s5_6.toml"


# -- verdicts on the transcription as it stands ----------------------------------

EXPECTED = {
    "BB83:E28": "holds",
    "BB83:E28-construction": "holds",
    "BB83:E28-properties": "holds",
    "BB83:E28-boundary-name": "erratum",
    "BB83:5.6-hermite-calls": "erratum",
    "BB83:5.7-shared-edge-printed": "erratum",
    "BB83:5.7-shared-betas": "holds",
    "BB83:5.7-shared-edge-value": "erratum",
    "BB83:E29": "holds",
    "BB83:E30": "holds",
    "BB83:E31": "holds",
    "BB83:E32": "holds",
    "BB83:E33": "holds",
    "BB83:5.7-typical-term": "erratum",
    "BB83:5.7-boundary-derivatives": "holds",
    "BB83:5.7-position": "holds",
    "BB83:5.7-tangent": "holds",
    "BB83:5.7-G1-everywhere": "holds",
    "BB83:5.7-G2": "holds",
    "BB83:5.6-degrees": "holds",
    "BB83:5.6-degrees-beta1-fixed": "holds",
    "BB83:6-degrees": "holds",
    "BB83:5.6-basis-cost": "holds",
    "BB83:5.6-E9-cost": "holds",
    "BB83:5.6-point-totals": "holds",
    "BB83:5.6-hermite-cost": "holds",
    "BB83:5.6-overhead": "holds",
    "BB83:5.6-uniform-r": "holds",
    "BB83:5.6-continuous-r": "holds",
    "BB83:5.6-horner-uniform": "holds",
    "BB83:5.6-horner-continuous": "holds",
    "BB83:5.6-continuous-accounting": "open",
    "BB83:5.6-forward-differencing": "erratum",  # 103/6 = 17.17 is above 17: not "almost 17"
}


def test_every_claim_of_these_modules_has_an_expected_verdict():
    assert sorted(CLAIMS) == sorted(EXPECTED)


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


# -- §5.7 mutations ---------------------------------------------------------------


def test_an_index_changed_in_e28_is_an_erratum_and_breaks_the_properties(papers_copy):
    edit_entry(papers_copy, S57, "E28", "s*(1 - t)*alpha[0,-1]", "s*(1 - t)*alpha[0,0]")
    assert verdict("BB83:E28", papers_copy) == "erratum"
    assert verdict("BB83:E28-properties", papers_copy) == "refuted"
    assert verdict("BB83:5.7-shared-betas", papers_copy) == "refuted"


def test_a_coefficient_changed_in_the_e28_blend_breaks_continuity(papers_copy):
    edit_entry(papers_copy, S57, "E28", 'where.t = "10*v^3 - 15*v^4', 'where.t = "10*v^3 - 14*v^4')
    assert verdict("BB83:E28", papers_copy) == "erratum"
    assert verdict("BB83:5.7-position", papers_copy) == "refuted"


def test_a_blend_with_nonzero_second_derivative_keeps_g1_but_refutes_g2(papers_copy):
    # the cubic smoothstep has t(0) = 0, t(1) = 1 and zero slopes at both ends, but t'' != 0 there
    edit_entry(papers_copy, S57, "E28", 'where.t = "10*v^3 - 15*v^4 + 6*v^5"', 'where.t = "3*v^2 - 2*v^3"')
    assert verdict("BB83:5.7-position", papers_copy) == "holds"  # positions still meet
    assert verdict("BB83:5.7-tangent", papers_copy) == "holds"  # cubic smoothstep has zero slope at 0, 1
    assert verdict("BB83:5.7-G2", papers_copy) == "refuted"  # but not zero second derivative


def test_construction_blend_coefficient_is_checked(papers_copy):
    edit_entry(papers_copy, S57, "\"E28-construction\"", 'exprs.s = "10*u^3 - 15*u^4 + 6*u^5"', 'exprs.s = "10*u^3 - 15*u^4 + 5*u^5"')
    assert verdict("BB83:E28-construction", papers_copy) == "erratum"


def test_an_index_changed_in_e29_is_an_erratum(papers_copy):
    edit_entry(papers_copy, S57, "E29", "V[2,4]*bu[0]", "V[2,3]*bu[0]")
    assert verdict("BB83:E29", papers_copy) == "erratum"


def test_a_basis_index_changed_in_e30_is_an_erratum(papers_copy):
    edit_entry(papers_copy, S57, "E30", "V[3,0]*bu[1])*bv[-2]", "V[3,0]*bu[0])*bv[-2]")
    assert verdict("BB83:E30", papers_copy) == "erratum"


def test_shifted_w_in_e31_and_e32_are_errata(papers_copy):
    edit_entry(papers_copy, S57, "E31", "W[-2]*bv[-2]", "W[-1]*bv[-2]")
    edit_entry(papers_copy, S57, "E32", "W[2]*bv[1]", "W[1]*bv[1]")
    assert verdict("BB83:E31", papers_copy) == "erratum"
    assert verdict("BB83:E32", papers_copy) == "erratum"


def test_a_row_index_changed_in_e33_is_an_erratum(papers_copy):
    edit_entry(papers_copy, S57, "E33", 'exprs.W1 = "V[0,3]', 'exprs.W1 = "V[0,2]')
    assert verdict("BB83:E33", papers_copy) == "erratum"


def test_boundary_derivative_pattern_is_checked(papers_copy):
    # (W[2]*dbv[1] would not do: b_1'(0) = 0, so that term vanishes either way)
    edit_entry(papers_copy, S57, "\"5.7-boundary-derivatives\"", "W[-1]*dbv[-2] + W[0]*dbv[-1]", "W[-1]*dbv[-2] + W[1]*dbv[-1]")
    assert verdict("BB83:5.7-boundary-derivatives", papers_copy) == "erratum"


def test_the_corrected_common_border_value_holds(papers_copy):
    edit_entry(papers_copy, S57, "\"5.7-shared-edge-value\"", "(1 - s)*alpha[2,1]", "(1 - s)*alpha[1,2]")
    assert verdict("BB83:5.7-shared-edge-value", papers_copy) == "holds"


def test_printed_patches_that_share_no_border_are_refuted(papers_copy):
    edit_entry(papers_copy, S57, "\"5.7-shared-edge-value\"", 'given.j_bot = "2"', 'given.j_bot = "3"')
    assert verdict("BB83:5.7-shared-edge-value", papers_copy) == "refuted"


def test_the_squared_denominator_of_the_typical_term_holds(papers_copy):
    edit_entry(papers_copy, S57, "\"5.7-typical-term\"", '"beta2 + 2*beta1^3 + 4*beta1^2 + 4*beta1 + 2"',
               '"(beta2 + 2*beta1^3 + 4*beta1^2 + 4*beta1 + 2)^2"')
    assert verdict("BB83:5.7-typical-term", papers_copy) == "holds"


# -- degrees -----------------------------------------------------------------------


@pytest.mark.parametrize("key, old, new, claim_id", [
    ('"5.6-degrees"', 'given.numerator = "18"', 'given.numerator = "17"', "BB83:5.6-degrees"),
    ('"5.6-degrees"', 'given.denominator_beta1_fixed = "5"', 'given.denominator_beta1_fixed = "6"', "BB83:5.6-degrees-beta1-fixed"),
    ('"6-degrees"', 'given.denominator = "15"', 'given.denominator = "16"', "BB83:6-degrees"),
])
def test_a_wrong_degree_is_an_erratum(papers_copy, key, old, new, claim_id):
    edit_entry(papers_copy, S56, key, old, new)
    assert verdict(claim_id, papers_copy) == "erratum"


# -- §5.6 mutations ------------------------------------------------------------------


@pytest.mark.parametrize("key, old, new, claim_id, expected", [
    ('"5.6-basis-cost"', 'mult_div = "28"', 'mult_div = "20"', "BB83:5.6-basis-cost", "erratum"),
    ('"5.6-E9-cost"', 'mult_div = "4*d"', 'mult_div = "5*d"', "BB83:5.6-E9-cost", "erratum"),
    ('"5.6-point-totals"', 'mult_div_2d = "36"', 'mult_div_2d = "37"', "BB83:5.6-point-totals", "erratum"),
    ('"5.6-point-totals"', 'add_sub_3d = "30"', 'add_sub_3d = "29"', "BB83:5.6-point-totals", "erratum"),
    ('"5.6-hermite-cost"', 'single_mult_div = "6"', 'single_mult_div = "5"', "BB83:5.6-hermite-cost", "erratum"),
    ('"5.6-hermite-cost"', 'both_add_sub = "6"', 'both_add_sub = "5"', "BB83:5.6-hermite-cost", "erratum"),
    ('"5.6-hermite-cost"', '"p := (10 + (6*u - 15)*u)*u^3"', '"p := (10 + (5*u - 15)*u)*u^3"', "BB83:5.6-hermite-cost", "erratum"),
    ('"5.6-overhead"', 'percent = "20"', 'percent = "30"', "BB83:5.6-overhead", "erratum"),
    ('"5.6-uniform-r"', '"16 + 20*r"', '"16 + 21*r"', "BB83:5.6-uniform-r", "open"),
    ('"5.6-uniform-r"', '"14 + 13*r"', '"15 + 13*r"', "BB83:5.6-uniform-r", "open"),
    ('"5.6-horner-uniform"', '"49 + 6*r"', '"49 + 5*r"', "BB83:5.6-horner-uniform", "open"),
    ('"5.6-forward-differencing"', 'factor = "17"', 'factor = "17.2"', "BB83:5.6-forward-differencing", "holds"),
])
def test_a_changed_count_changes_the_verdict(papers_copy, key, old, new, claim_id, expected, checked):
    assert checked(claim_id).verdict.value != expected
    edit_entry(papers_copy, S56, key, old, new)
    assert verdict(claim_id, papers_copy) == expected


MULT_STEP = "mult_div 3D - 2D per point"


def test_printed_continuous_counts_keep_every_relation_with_one_division_per_coordinate(checked):
    # one more coordinate costs an E9 row (4 mult) or the E10 sum and Horner (16 + 3), and its division:
    # 5 and 20, as printed (41 - 36, 75 - 55); without the division the printed steps would be one too many
    repeated, horner = checked("BB83:5.6-continuous-r"), checked("BB83:5.6-horner-continuous")
    assert fine(repeated) == fine(horner) == ("holds", set())
    assert dict(repeated.evidence)[MULT_STEP] == (
        "printed 5, one more E9 coordinate (printed E9 cost) and its division by the common denominator: 5")
    assert dict(horner.evidence)[MULT_STEP].startswith("printed 20, ") and dict(horner.evidence)[MULT_STEP].endswith(": 20")
    cost = _load("bb83_evaluation_cost")
    assert cost.one_more_coordinate(cost.DIVIDE) == {"mult_div": 1, "add_sub": 0}
    assert [cost.scheme_cost("continuous-r", d) for d in (2, 3)] == [((0, 2), (30, 24)), ((0, 2), (35, 27))]
    assert [cost.scheme_cost("horner-continuous", d) for d in (2, 3)] == [((0, 2), (34, 35)), ((0, 2), (44, 47))]


@pytest.mark.parametrize("key, old, new, claim_id, expected", [
    # per-segment constant of the continuous counts: the two alpha differences of E26
    ('"5.6-continuous-r"', '"2 + 31*r"', '"3 + 31*r"', "BB83:5.6-continuous-r", ("open", {"add_sub_2d per segment"})),
    ('"5.6-continuous-r"', '"2 + 34*r"', '"3 + 34*r"', "BB83:5.6-continuous-r", ("open", {"add_sub_3d per segment"})),
    ('"5.6-horner-continuous"', '"2 + 48*r"', '"3 + 48*r"', "BB83:5.6-horner-continuous", ("open", {"add_sub_2d per segment"})),
    ('"5.6-horner-continuous"', '"2 + 63*r"', '"3 + 63*r"', "BB83:5.6-horner-continuous", ("open", {"add_sub_3d per segment"})),
    # per-point dimension step: an E9 row, or the E10 coordinate sum plus Horner, and the division
    ('"5.6-continuous-r"', '"2 + 31*r"', '"2 + 32*r"', "BB83:5.6-continuous-r", ("open", {"add_sub 3D - 2D per point"})),
    ('"5.6-continuous-r"', '"2 + 34*r"', '"2 + 35*r"', "BB83:5.6-continuous-r", ("open", {"add_sub 3D - 2D per point"})),
    ('"5.6-horner-continuous"', '"2 + 48*r"', '"2 + 49*r"', "BB83:5.6-horner-continuous", ("open", {"add_sub 3D - 2D per point"})),
    ('"5.6-horner-continuous"', '"2 + 63*r"', '"2 + 64*r"', "BB83:5.6-horner-continuous", ("open", {"add_sub 3D - 2D per point"})),
    # a 2D count one larger breaks the mult/div step (no division per coordinate would fit it)
    ('"5.6-continuous-r"', '"36*r"', '"37*r"', "BB83:5.6-continuous-r", ("open", {MULT_STEP})),
    ('"5.6-horner-continuous"', '"55*r"', '"56*r"', "BB83:5.6-horner-continuous", ("open", {MULT_STEP})),
    # uniform Horner setup: 3D - 2D is one coordinate of the dense E10 sum (16 mult, 12 add)
    ('"5.6-horner-uniform"', '"38 + 6*r"', '"39 + 6*r"', "BB83:5.6-horner-uniform", ("open", {"add_sub 3D - 2D per segment"})),
    ('"5.6-horner-uniform"', '"50 + 9*r"', '"51 + 9*r"', "BB83:5.6-horner-uniform", ("open", {"add_sub 3D - 2D per segment"})),
    ('"5.6-horner-uniform"', '"49 + 6*r"', '"50 + 6*r"', "BB83:5.6-horner-uniform", ("open", {"mult_div 3D - 2D per segment"})),
    ('"5.6-horner-uniform"', '"65 + 9*r"', '"66 + 9*r"', "BB83:5.6-horner-uniform", ("open", {"mult_div 3D - 2D per segment"})),
    # below the exhibited count (30r, 24r + 2; Horner 44r in 3D): not reached, as well as inconsistent
    ('"5.6-continuous-r"', '"36*r"', '"29*r"', "BB83:5.6-continuous-r", ("open", {MULT_STEP, "mult_div_2d not reached"})),
    ('"5.6-continuous-r"', '"2 + 31*r"', '"2 + 21*r"', "BB83:5.6-continuous-r",
     ("open", {"add_sub 3D - 2D per point", "add_sub_2d not reached"})),
    ('"5.6-horner-continuous"', '"75*r"', '"43*r"', "BB83:5.6-horner-continuous", ("open", {MULT_STEP, "mult_div_3d not reached"})),
    ('"5.6-horner-uniform"', '"49 + 6*r"', '"49 + 5*r"', "BB83:5.6-horner-uniform",
     ("open", {"mult_div_2d per point", "mult_div_2d not reached"})),
])
def test_a_larger_or_smaller_count_changes_the_fine_verdict(papers_copy, key, old, new, claim_id, expected, checked):
    assert fine(checked(claim_id)) != expected
    edit_entry(papers_copy, S56, key, old, new)
    assert fine_verdict(claim_id, papers_copy) == (expected[0], frozenset(expected[1]))


def test_a_u_dependent_alpha_difference_changes_the_per_segment_constant(papers_copy):
    # the per-segment constant is read off the transcribed E26 procedure, not typed into the check
    edit_entry(papers_copy, S56, '"5.6-hermite-cost"', '"H2 := alpha2_im1 + (alpha2_i - alpha2_im1)*p"',
               '"H2 := alpha2_im1 + (alpha2_i - alpha2_im1*u)*p"')
    for claim_id in ("BB83:5.6-continuous-r", "BB83:5.6-horner-continuous"):
        assert fine_verdict(claim_id, papers_copy) == ("open", {"add_sub_2d per segment", "add_sub_3d per segment"})


def test_continuous_accounting_holds_when_counts_follow_the_components(papers_copy):
    # The paper's components give 43r (2D) / 47r (3D) and 62r / 81r: with those the accounting holds.
    for old, new in (('"36*r"', '"43*r"'), ('"41*r"', '"47*r"')):
        edit_entry(papers_copy, S56, '"5.6-continuous-r"', old, new)
    for old, new in (('"55*r"', '"62*r"'), ('"75*r"', '"81*r"')):
        edit_entry(papers_copy, S56, '"5.6-horner-continuous"', old, new)
    assert verdict("BB83:5.6-continuous-accounting", papers_copy) == "holds"


# -- the checking side -----------------------------------------------------------------


def _load(name):
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"_t_{name}", ROOT / "proofs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_exhibited_procedures_are_verified_exactly_and_counted():
    cost = _load("bb83_evaluation_cost")
    assert cost.verify_basis() and cost.verify_interpolation() and cost.verify_e9_and_horner() and cost.verify_forward()
    (setup, per) = cost.scheme_cost("uniform-r", 2)
    assert setup == (12, 7) and per == (17, 13)
    # a wrong statement in an exhibited procedure is caught by the exact verification
    bad = tuple(s.replace("e3*u", "e2*u") for s in cost.BASIS_AT_U)
    out = cost.run(cost.BASIS_SETUP, cost.POWERS, bad, beta1=sympy.Symbol("beta1"), beta2=sympy.Symbol("beta2"),
                   u=sympy.Symbol("u"))
    from betaverify.symbolic import beta_spline_basis, is_zero

    assert not is_zero(out["b0"] - beta_spline_basis()[0])
    # the quotient procedures of continuous shape too (this module instance is the test's own)
    assert cost.verify_quotients()
    cost.NUMERATORS_AT_U = tuple(s.replace("(beta2 + s1 + 1)*u", "(beta2 + s1 + 2)*u") for s in cost.NUMERATORS_AT_U)
    assert not cost.verify_quotients()


def test_e10_coefficient_sum_is_verified_and_costs_16_mult_12_add_per_coordinate():
    cost = _load("bb83_evaluation_cost")
    assert cost.verify_e10_coefficients()
    assert cost.one_more_coordinate(cost.E10_COEFFICIENTS) == {"mult_div": 16, "add_sub": 12}
    # a swapped coefficient is caught by the exact verification (this module instance is the test's own)
    swapped = tuple(s.replace("V0*a1_0", "V0*a2_0") for s in cost.E10_COEFFICIENTS)
    assert swapped != cost.E10_COEFFICIENTS
    cost.E10_COEFFICIENTS = swapped
    assert not cost.verify_e10_coefficients()


def test_split_by_parameter_hoists_exactly_the_u_independent_operations():
    from betaverify.claims.transcription import Procedure

    cost = _load("bb83_evaluation_cost")
    both = Context(ROOT / "papers").paper("BB83").entry("5.6-hermite-cost").procedure("both")
    segment, point = cost.split_by_parameter(both, "u")
    assert (segment.mult_div, segment.adds) == (0, 2)  # alpha1_i - alpha1_im1, alpha2_i - alpha2_im1
    assert (point.mult_div, point.adds) == (7, 4)
    # a whole u-free statement, and a u-free factor inside a u-dependent product, are hoisted too
    proc = Procedure("t", ("u", "a", "b"), ("k := a*b + 1", "y := (a + b)*u*k"))
    segment, point = cost.split_by_parameter(proc, "u")
    assert (segment.mult_div, segment.adds) == (1, 2) and (point.mult_div, point.adds) == (2, 0)


def test_an_open_outcome_carries_its_unresolved_parts_into_the_lock_and_report(all_results):
    import json

    from betaverify.claims import holds, undecided
    from betaverify.claims.lock import compare, lock_json
    from betaverify.report.markdown import _claim_block

    claim_id, part = "BB83:5.6-continuous-accounting", "repeated basis 2D mult/div per point"
    result = all_results[claim_id]
    assert part in json.loads(lock_json([result]))["claims"][claim_id]["unresolved"]
    assert f"- {part}: " in "\n".join(_claim_block(result, None))
    locked = json.loads(lock_json([result]))["claims"]
    locked[claim_id]["unresolved"] = []
    (drift,) = compare([result], locked, partial=True)
    assert "unresolved parts" in drift.detail
    # outcomes without unresolved parts keep the JSON (and so the digests) they had before the field
    assert "unresolved" not in undecided("no reason").to_json()
    with pytest.raises(ValueError):
        type(result.outcome)(**{**holds("m", "s").__dict__, "unresolved": (("part", "why"),)})


def test_boundary_check_refutes_a_linearly_blended_beta():
    surf = _load("bb83_surfaces_continuous")
    u, v = sympy.symbols("u v")
    a = {(i, j): sympy.Symbol(f"alpha[{i},{j}]") for i in (-1, 0) for j in (-1, 0)}
    bilinear = (1 - u) * (1 - v) * a[-1, -1] + u * (1 - v) * a[0, -1] + (1 - u) * v * a[-1, 0] + u * v * a[0, 0]
    status, info = surf.check_boundary(bilinear, 2, 2, "v", (0, 1))
    assert status == "refuted"
    assert info[0].startswith("E14")
