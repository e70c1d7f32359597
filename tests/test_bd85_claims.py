"""BD85 claims (all but E11-E13): verdicts on the real transcription, and mutation
tests (one changed coefficient, index, statement or count in a temporary copy of
papers/ changes that claim's verdict)."""

from pathlib import Path

import pytest

from .conftest import claims_of, mutated_papers, outcome_of, signature

MODULES = ["derivations/bd85_constraints.py", "derivations/bd85_procedures.py",
           "derivations/bd85_subdivision.py", "proofs/bd85_properties.py"]


CLAIMS = claims_of(*MODULES)


def verdict(claim_id: str, papers: Path) -> str:
    return outcome_of(CLAIMS[claim_id], papers).verdict.value


EXPECTED = {
    "BD85:E8-E10": "holds", "BD85:unity-redundant": "holds", "BD85:beta2-zero": "holds", "BD85:symmetry": "holds",
    "BD85:Map_Beta2_Surface_To_Bezier-gamma": "erratum",
    "BD85:compute_c": "holds", "BD85:compute_b": "holds", "BD85:evaluation-count": "holds",
    "BD85:cost-50-percent": "holds", "BD85:E18": "holds", "BD85:E20": "holds", "BD85:E21": "holds",
    "BD85:E22": "holds", "BD85:E23": "holds", "BD85:Map_Beta2_Curve_To_Bezier": "erratum",
    "BD85:Map_Beta2_Curve_To_Bezier-count": "holds", "BD85:Subdivide_Bezier": "holds",
    "BD85:Subdivide_Bezier-count": "holds", "BD85:curve-total-count": "holds", "BD85:E28": "holds",
    "BD85:Map_Beta2_Surface_To_Bezier": "erratum", "BD85:Map_Beta2_Surface_To_Bezier-count": "holds",
    "BD85:Subdivide_Bezier_Along_u": "holds", "BD85:Subdivide_Bezier_Along_v": "holds", "BD85:E29-E32": "erratum",
    "BD85:surface-total-count": "erratum", "BD85:Polygon_Approximate_Bezier": "holds",
    "BD85:Polygon_Approximate_Bezier-count": "erratum", "BD85:subdivision-step-count": "holds",
    "BD85:E10-curvature": "holds", "BD85:reversal": "holds", "BD85:asymmetry-beta1": "holds",
    "BD85:tension-curve": "holds", "BD85:tension-surface": "holds", "BD85:convex-hull": "holds",
}


def test_every_bd85_helper_claim_has_an_expected_verdict():
    assert set(EXPECTED) == set(CLAIMS)


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


def test_surface_map_errata_are_the_three_entries(checked):
    outcome = checked("BD85:Map_Beta2_Surface_To_Bezier")
    assert {name for name, _ in outcome.correction} == {"W[0,3]", "W[3,1]", "W[3,2]"}


def test_surface_count_errata(checked):
    corrected = dict(checked("BD85:surface-total-count").correction)
    # the map's counts are reached by the corrected procedure (issue 30): only the polygon calls' d is missing
    assert set(corrected) == {"poly_mults"}
    assert corrected["poly_mults"].replace(" ", "") == "dk+d"


MUTATIONS = [
    # (file, old, new, claim)
    ("bd85.derivation.toml", 'k2 = "b[-1,2,0] = b[0,2,1] + beta2*b[0,1,1]"', 'k2 = "b[-1,2,0] = b[0,2,1] + 2*beta2*b[0,1,1]"', "BD85:E8-E10"),
    ("bd85.derivation.toml", 'p2 = "b[-1,0,0] = b[0,0,1]"', 'p2 = "b[-1,0,0] = b[0,0,0]"', "BD85:E8-E10"),
    # mutation survivor: a constant on the printed side is not "equivalent modulo lower orders"
    ("bd85.derivation.toml", 'p0 = "0 = b[-2,0,1]"', 'p0 = "1 = b[-2,0,1]"', "BD85:E8-E10"),
    ("bd85.derivation.toml", 'given.dependent = "3"', 'given.dependent = "2"', "BD85:unity-redundant"),
    ("bd85.derivation.toml", 'remaining = "c[-2,0] + c[-1,0] + c[0,0] + c[1,0] = 1"', 'remaining = "c[-2,1] + c[-1,1] + c[0,1] + c[1,1] = 1"', "BD85:unity-redundant"),
    ("bd85.derivation.toml", 's2 = "b[-1] = brev[0]"', 's2 = "b[-1] = brev[1]"', "BD85:symmetry"),
    ("bd85.derivation.toml", 'exprs.end = "V2"', 'exprs.end = "V3"', "BD85:tension-curve"),
    ("bd85.derivation.toml", 'exprs.c01 = "V[1,2]"', 'exprs.c01 = "V[2,1]"', "BD85:tension-surface"),
    ("bd85.derivation.toml", 'given.beta2_min = "0"', 'given.beta2_min = "-10"', "BD85:convex-hull"),
    ("bd85.derivation.toml", 'equations.E10 = "Qn[2] = Q[2] + beta2*Q[1]"', 'equations.E10 = "Qn[2] = 2*Q[2] + beta2*Q[1]"', "BD85:E10-curvature"),
    ("bd85.procedures.toml", '"c[-1,2] := -3*gamma*(beta2 + 4)"', '"c[-1,2] := -3*gamma*(beta2 + 5)"', "BD85:compute_c"),
    ("bd85.procedures.toml", '"b[-1] := c[-1,0] + u_squared*(c[-1,2] + u*c[-1,3])"', '"b[-1] := c[-1,0] + u*(c[-1,2] + u*c[-1,3])"', "BD85:compute_b"),
    # mutation-run check failure: a statement reading a coefficient that is not an input raised; now an erratum
    ("bd85.procedures.toml", '"b[-1] := c[-1,0] + u_squared*(c[-1,2] + u*c[-1,3])"', '"b[-1] := c[-1,0] + u_squared*(c[-1,2] + u*c[-2,3])"', "BD85:compute_b"),
    ("bd85.procedures.toml", 'counts.mults = "5 + 8*(p + 1)"', 'counts.mults = "5 + 7*(p + 1)"', "BD85:evaluation-count"),
    ("bd85.procedures.toml", 'counts.basis_multdiv = "28"', 'counts.basis_multdiv = "14"', "BD85:cost-50-percent"),
    # issue #8 survivor: "roughly 51 percent" asks for 50.5-51.5% at p = 0, where add/sub is 10/21 = 47.6%
    ("bd85.procedures.toml", 'given.percent = "50"', 'given.percent = "51"', "BD85:cost-50-percent"),
    # mutation-run check failure: a figure giving a zero basis cost at r = 2 divided by zero; now open
    ("bd85.procedures.toml", 'counts.seg2d_multdiv = "16 + 20*r"', 'counts.seg2d_multdiv = "16"', "BD85:cost-50-percent"),
    ("bd85.subdivision.toml", '["3", "-6", "3", "0"]', '["3", "-6", "2", "0"]', "BD85:E18"),
    ("bd85.subdivision.toml", '["0", "tau2", "2*tau1", "0"]', '["0", "tau2", "tau1", "0"]', "BD85:E21"),
    ("bd85.subdivision.toml", '["1/4", "1/2", "1/4", "0"]', '["1/4", "1/4", "1/2", "0"]', "BD85:E22"),
    ("bd85.subdivision.toml", '["0", "1/4", "1/2", "1/4"]', '["0", "1/2", "1/4", "1/4"]', "BD85:E23"),
    ("bd85.subdivision.toml", 'given.second = "2"\ngiven.third = "3"', 'given.second = "3"\ngiven.third = "2"', "BD85:E20"),
    ("bd85.subdivision.toml", '"WL2 := 0.25*(W0 + W2) + 0.5*W1"', '"WL2 := 0.25*(W0 + W1) + 0.5*W2"', "BD85:Subdivide_Bezier"),
    ("bd85.subdivision.toml", 'counts.adds = "9*d"', 'counts.adds = "8*d"', "BD85:Subdivide_Bezier-count"),
    ("bd85.subdivision.toml", 'counts.mults = "1 + 5*d"', 'counts.mults = "1 + 6*d"', "BD85:Map_Beta2_Curve_To_Bezier-count"),
    ("bd85.subdivision.toml", 'counts.mults = "1 + 5*d + 8*d*k"', 'counts.mults = "1 + 5*d + 9*d*k"', "BD85:curve-total-count"),
    ("bd85.subdivision.toml", 'flags.right_transposed = "1"', 'flags.right_transposed = "0"', "BD85:E28"),
    ("bd85.subdivision.toml", '"W[1,1] := tau8*V[2,2] + T2112 + T11"', '"W[1,1] := tau8*V[2,1] + T2112 + T11"', "BD85:Map_Beta2_Surface_To_Bezier"),
    ("bd85.subdivision.toml", 'given.slice_axis = "0"', 'given.slice_axis = "1"', "BD85:Subdivide_Bezier_Along_u"),
    ("bd85.subdivision.toml", 'flags.LV_transposed = "1"\nflags.RV_transposed = "1"', 'flags.LV_transposed = "0"\nflags.RV_transposed = "0"', "BD85:E29-E32"),
    ("bd85.subdivision.toml", 'counts.sub_adds = "36*d*k"', 'counts.sub_adds = "32*d*k"', "BD85:subdivision-step-count"),
    ("bd85.subdivision.toml", '"Wa := 0.25*(W[0,0] + W[3,0] + W[0,3] + W[3,3])"', '"Wa := 0.5*(W[0,0] + W[3,0] + W[0,3] + W[3,3])"', "BD85:Polygon_Approximate_Bezier"),
]


@pytest.mark.parametrize("file,old,new,claim_id", MUTATIONS, ids=[f"{m[3]}: {m[2][:40]}" for m in MUTATIONS])
def test_mutated_transcription_changes_the_verdict(tmp_path, file, old, new, claim_id, checked):
    mutated = outcome_of(CLAIMS[claim_id], mutated_papers(tmp_path, file, old, new))
    assert signature(mutated) != signature(checked(claim_id))


def test_map_curve_repair_is_reported(checked):
    assert any(label == "repair check" for label, _ in checked("BD85:Map_Beta2_Curve_To_Bezier").evidence)


def test_surface_map_fixed_entries_hold(papers_copy):
    papers = papers_copy
    path = papers / "bd85.subdivision.toml"
    text = path.read_text()
    text = text.replace("tau3*(V[3,1] + 2*V[2,2] + V[3,3])", "tau3*(V[3,1] + 2*V[2,2] + V[1,1])")
    text = text.replace("tau3*(V[3,2] + V[1,3] + 2*V[2,1])", "tau3*(V[3,2] + V[1,2] + 2*V[2,1])")
    text = text.replace("tau3*(V[2,2] + V[1,3] + V[0,2])", "tau3*(V[2,2] + V[1,3] + V[1,1] + V[0,2])")
    path.write_text(text)
    assert verdict("BD85:Map_Beta2_Surface_To_Bezier", papers) == "holds"


@pytest.mark.parametrize("percent,expected", [("50", "holds"), ("51", "refuted"), ("50.0", "refuted"), ("60", "refuted")])
def test_roughly_reads_the_printed_precision(tmp_path, percent, expected):
    # The rule of betaverify.claims.approximate: "roughly 50" (unit 10) is [45, 55], which holds
    # 50.0% and 47.6% at p = 0; 50.0 (unit 0.1) and 51 (unit 1) need 47.6% to round to them;
    # 60 needs 55-65% at p = 0.
    papers = mutated_papers(tmp_path, "bd85.procedures.toml", 'given.percent = "50"', f'given.percent = "{percent}"')
    assert verdict("BD85:cost-50-percent", papers) == expected


def test_e31_e32_are_reported_as_transposes_with_the_products_that_are_the_subgraphs(tmp_path, checked):
    outcome = checked("BD85:E29-E32")
    assert "the printed products for W^LV, W^RV are the transposes of the subgraphs" in outcome.summary
    assert dict(outcome.correction)["W^LV"] == r"\bar{W}^{LV} = \bar{W} \bar{L}^{T}"
    assert dict(outcome.correction)["W^RV"] == r"\bar{W}^{RV} = \bar{W} \bar{R}^{T}"
    # with E31 printed as L W instead, only E32 is a transpose; both are still corrected as wholes
    mutated = outcome_of(CLAIMS["BD85:E29-E32"], mutated_papers(
        tmp_path, "bd85.subdivision.toml", 'flags.LV_transposed = "1"', 'flags.LV_transposed = "0"'))
    assert "the printed products for W^RV are the transposes" in mutated.summary
    assert {"W^LV", "W^RV"} <= set(dict(mutated.correction))
