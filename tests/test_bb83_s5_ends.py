"""BB83 §5.1 (locality), §5.3 (tension), §5.5 (end conditions): verdicts on the
real transcription, and mutation tests: one changed coefficient, index, sign or
stated value in a temporary copy of papers/ changes the verdict."""

from pathlib import Path

import pytest
import sympy

from betaverify.claims.registry import _import

from .conftest import ROOT, claims_of, outcome_of, replace_once

MODULES = ["proofs/bb83_locality.py", "proofs/bb83_tension.py", "proofs/bb83_end_conditions.py"]


CLAIMS = claims_of(*MODULES)

EXPECTED = {
    "BB83:5.1-vertex-locality": "holds",
    "BB83:5.1-alpha-locality": "holds",
    "BB83:5.3-joint-offset": "erratum",
    "BB83:5.3-C-c": "holds",
    "BB83:5.3-alpha2-to-minus-c": "holds",
    "BB83:5.3-alpha2-large": "holds",
    "BB83:5.3-pointwise-uniform": "holds",
    "BB83:5.5-Q2-start": "holds",
    "BB83:5.5-joint-agreement": "holds",
    "BB83:5.5-double-vertex": "holds",
    "BB83:5.5-triple-vertex": "erratum",
    "BB83:5.5-triple-interior-cusp": "holds",
    "BB83:5.5-phantom-segment": "holds",
    "BB83:5.5-phantom-point": "holds",
    "BB83:5.5-phantom-V0": "holds",
    "BB83:5.5-phantom-first-derivative": "holds",
    "BB83:5.5-phantom-second-derivative": "holds",
    "BB83:5.5-phantom-zero-second-derivative": "holds",
    "BB83:5.5-extra-alphas": "erratum",
    "BB83:5.5-closed": "holds",
}


def run(claim_id: str, papers: Path):
    return outcome_of(CLAIMS[claim_id], papers)


def test_every_claim_of_the_modules_is_expected():
    assert set(CLAIMS) == set(EXPECTED)


@pytest.mark.parametrize("claim_id", sorted(EXPECTED))
def test_verdict_on_the_transcription(claim_id, checked):
    assert checked(claim_id).verdict.value == EXPECTED[claim_id]


S51, S53, S55 = "bb83.s5_1.toml", "bb83.s5_3.toml", "bb83.s5_5.toml"

MUTATIONS = [
    # (part file, claim, old text, new text, verdict after the change)
    (S51, "BB83:5.1-vertex-locality", 'counts.segments = "4"', 'counts.segments = "3"', "refuted"),
    (S51, "BB83:5.1-alpha-locality", 'counts.segments = "2"', 'counts.segments = "3"', "refuted"),
    # The printed offset with the vertex index of E10 (V_{i-1}, C shifted) holds for the joint Q_i(0).
    (S53, "BB83:5.3-joint-offset", 'given.vertex = "0"\nexprs.offset', 'given.vertex = "0"\nexprs.offset', "erratum"),
    (S53, "BB83:5.3-joint-offset", 'given.segment = "0"\ngiven.left = "-1"', 'given.segment = "1"\ngiven.left = "0"', "holds"),
    (S53, "BB83:5.3-C-c", 'where.C = "2*alpha1^3*V[-1] + 4*alpha1*(alpha1 + 1)*V[0] + 2*V[1]"',
     'where.C = "2*alpha1^3*V[-1] + 4*alpha1*(alpha1 + 2)*V[0] + 2*V[1]"', "erratum"),
    (S53, "BB83:5.3-C-c", 'where.C = "2*alpha1^3*V[-1] + 4*alpha1*(alpha1 + 1)*V[0] + 2*V[1]"',
     'where.C = "2*alpha1^3*V[-2] + 4*alpha1*(alpha1 + 1)*V[0] + 2*V[1]"', "erratum"),
    (S53, "BB83:5.3-C-c", 'where.c = "2*alpha1^3 + 4*alpha1^2 + 4*alpha1 + 2"\ngiven.segment',
     'where.c = "2*alpha1^3 + 4*alpha1^2 - 4*alpha1 + 2"\ngiven.segment', "erratum"),
    (S53, "BB83:5.3-alpha2-to-minus-c", 'exprs.pole = "-c"', 'exprs.pole = "c"', "refuted"),
    (S53, "BB83:5.3-alpha2-to-minus-c", 'where.c = "2*alpha1^3 + 4*alpha1^2 + 4*alpha1 + 2"\nexprs.pole',
     'where.c = "2*alpha1^3 + 4*alpha1^2 + 4*alpha1 + 3"\nexprs.pole', "refuted"),
    (S53, "BB83:5.3-alpha2-large", 'exprs.far = "0"', 'exprs.far = "1"', "refuted"),
    # beta1 and beta2 swapped: invisible where beta1(u) = beta2(u), so a witness there would show
    # Q = R, which Outcome rejects (test_engine), failing this row
    (S53, "BB83:5.3-pointwise-uniform", 'exprs.beta1 = "b1u"', 'exprs.beta1 = "b2u"', "refuted"),
    (S53, "BB83:5.3-pointwise-uniform", 'given.shift = "0"', 'given.shift = "1"', "refuted"),
    (S55, "BB83:5.5-Q2-start", 'exprs.start = "(2*alpha1^3*V[0] + (delta0 - 2*alpha1^3 - 2)*V[1] + 2*V[2])/delta0"',
     'exprs.start = "(2*alpha1^3*V[0] + (delta0 - 2*alpha1^3 + 2)*V[1] + 2*V[2])/delta0"', "erratum"),
    (S55, "BB83:5.5-Q2-start", 'exprs.start = "(2*alpha1^3*V[0] + (delta0 - 2*alpha1^3 - 2)*V[1] + 2*V[2])/delta0"',
     'exprs.start = "(2*alpha1^3*V[0] + (delta0 - 2*alpha1^3 - 2)*V[1] + 2*V[3])/delta0"', "erratum"),
    (S55, "BB83:5.5-Q2-start", 'where.delta0 = "alpha2 + 2*alpha1^3 + 4*alpha1^2 + 4*alpha1 + 2"',
     'where.delta0 = "alpha2 + 2*alpha1^3 + 4*alpha1^2 + 3*alpha1 + 2"', "erratum"),
    (S55, "BB83:5.5-Q2-start", 'counts.segments = "m - 2"', 'counts.segments = "m - 1"', "refuted"),
    (S55, "BB83:5.5-joint-agreement", 'given.orders = "2"', 'given.orders = "3"', "refuted"),
    (S55, "BB83:5.5-double-vertex", 'exprs.Q = "V[0]*(seg[-2] + seg[-1]) + V[1]*seg[0] + V[2]*seg[1]"\ngiven.segment',
     'exprs.Q = "V[0]*(seg[-2] + seg[-1]) + V[2]*seg[0] + V[1]*seg[1]"\ngiven.segment', "erratum"),
    (S55, "BB83:5.5-double-vertex", 'given.segment = "1"\ngiven.line_from', 'given.segment = "2"\ngiven.line_from', "erratum"),
    (S55, "BB83:5.5-double-vertex", 'given.line_to = "1"', 'given.line_to = "2"', "refuted"),
    (S55, "BB83:5.5-triple-vertex", 'exprs.Q0 = "V[0]*(seg[-2] + seg[-1] + seg[0]) + V[2]*seg[1]"',
     'exprs.Q0 = "V[0]*(seg[-2] + seg[-1] + seg[0]) + V[1]*seg[1]"', "holds"),
    (S55, "BB83:5.5-triple-vertex", 'exprs.start = "V[0]"', 'exprs.start = "V[1]"', "refuted"),
    (S55, "BB83:5.5-triple-interior-cusp", 'given.multiplicity = "3"', 'given.multiplicity = "2"', "refuted"),
    (S55, "BB83:5.5-triple-interior-cusp", 'exprs.derivative = "0"', 'exprs.derivative = "1"', "refuted"),
    (S55, "BB83:5.5-phantom-segment", 'exprs.Q = "V[-1]*seg[-2] + V[0]*seg[-1] + V[1]*seg[0] + V[2]*seg[1]"',
     'exprs.Q = "V[-1]*seg[-2] + V[0]*seg[-1] + V[1]*seg[0] - V[2]*seg[1]"', "erratum"),
    (S55, "BB83:5.5-phantom-point", 'exprs.target = "F"\ngiven.zero_curvature = "0"', 'exprs.target = "F"\ngiven.zero_curvature = "1"', "refuted"),
    # (Interpolating V_1 instead would also give zero curvature: any target on the line V_0 V_1 does.)
    (S55, "BB83:5.5-phantom-V0", 'exprs.target = "V[0]"\ngiven.zero_curvature = "1"', 'exprs.target = "V[0]"\ngiven.zero_curvature = "0"', "refuted"),
    (S55, "BB83:5.5-phantom-zero-second-derivative", 'given.order = "2"\nexprs.target = "0"', 'given.order = "1"\nexprs.target = "0"', "refuted"),
    (S55, "BB83:5.5-phantom-first-derivative", 'exprs.target = "D1"\ngiven.zero_curvature = "0"', 'exprs.target = "D1"\ngiven.zero_curvature = "1"', "refuted"),
    (S55, "BB83:5.5-closed", 'given.repeated = "3"', 'given.repeated = "2"', "refuted"),
    # alpha1 bounded away from 0: V_(-1) keeps its weight in every requirement
    (S55, "BB83:5.5-extra-alphas", 'given.alpha1_min = "0"', 'given.alpha1_min = "1/2"', "holds"),
]


def test_extra_alphas_correction_is_positive_alpha1_with_the_zero_weights_as_witness(checked):
    outcome = checked("BB83:5.5-extra-alphas")
    assert dict(outcome.correction) == {"range": r"\alpha_1 > 0,\ \alpha_2 \ge 0"}
    assert dict(outcome.witness)["at"].count(r"(0) = 0") == 3


@pytest.mark.parametrize("part,claim_id,old,new,expected", MUTATIONS,
                         ids=[f"{m[1]} becomes {m[4]} when {m[2][:28]!r} is edited" for m in MUTATIONS])
def test_one_change_in_the_transcription_changes_the_verdict(papers_copy, part, claim_id, old, new, expected):
    replace_once(papers_copy / part, old, new)
    if old == new:  # the real transcription, as a control for the table
        assert run(claim_id, papers_copy).verdict.value == expected
        return
    assert expected != EXPECTED[claim_id]
    assert run(claim_id, papers_copy).verdict.value == expected


def test_offset_erratum_names_the_joint_and_vertex_of_e10(checked):
    outcome = checked("BB83:5.3-joint-offset")
    correction = dict(outcome.correction)
    assert "Q_{i}(0) - V_{i-1}" in correction["statement"]
    assert "$Q_{i+1}(0) - V_{i}$" in correction["equivalently"]
    assert dict(outcome.witness)["printed"] != dict(outcome.witness)["derived"]


def test_triple_vertex_correction_weights_v1(checked):
    outcome = checked("BB83:5.5-triple-vertex")
    assert "Q0" in dict(outcome.correction) and "Q1" not in dict(outcome.correction)
    assert "Q_1(0)" in dict(outcome.witness)["printed Q_0(1) vs Q_1(0)"]


def test_phantom_v0_is_v0_plus_scaled_edge(checked):
    module = _import(ROOT / "proofs/bb83_end_conditions.py", ROOT)
    outcome = checked("BB83:5.5-phantom-V0")
    text = dict(outcome.derived)["V_(-1)"]
    assert "\\beta_{1}^{3}" in text
    # Independent check of the solved phantom vertex: V_-1 = V_0 + (V_0 - V_1)/beta1^3 interpolates V_0.
    beta1 = sympy.Symbol("beta1")
    v0, v1, v2 = sympy.symbols("v0 v1 v2")
    q = module.e10_segment(1, lambda k: {-1: v0 + (v0 - v1) / beta1**3, 0: v0, 1: v1, 2: v2}[k])
    assert sympy.cancel(q.subs(module.u, 0) - v0) == 0


def test_end_derivatives_match_direct_differentiation_at_a_rational_point():
    module = _import(ROOT / "proofs/bb83_end_conditions.py", ROOT)
    u = module.u
    h1, h2 = module.quintic_hermite(sympy.Integer(2), sympy.Integer(1)), module.quintic_hermite(sympy.Integer(0), sympy.Integer(3))
    b = module.beta_spline_basis()[-1]
    composite = b.subs({module.beta1: h1, module.beta2: h2}, simultaneous=True)
    series = module.end_derivatives(b, h1, h2, 1, 3)
    for k in range(4):
        assert sympy.cancel(sympy.diff(composite, u, k).subs(u, 1) - series[k]) == 0


def test_phantom_labels_keep_the_whole_key():
    labels = {c.id: c.label for c in CLAIMS.values() if c.id.startswith("BB83:5.5-phantom-") and c.id != "BB83:5.5-phantom-segment"}
    assert labels and all(label == f"§5.5 {cid.removeprefix('BB83:5.5-')}" for cid, label in labels.items())
    assert labels["BB83:5.5-phantom-first-derivative"] == "§5.5 phantom-first-derivative"
