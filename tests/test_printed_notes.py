"""Printed forms that transcription notes used to read instead of transcribing (#30): each is
now data (``printed_*`` items, ``flags.v_border_vertical``, the procedure's printed parameters)
and judged by a claim. On the transcription the claim gives the verdict the paper's print
deserves; a transcription changed to the reading, or to another wrong form, changes it; the
claim that checks the reading keeps its verdict."""

import re
from pathlib import Path

import pytest

from betaverify.claims import Context
from betaverify.claims.engine import load_qualifiers, qualifier_problem, run_one, with_qualifiers

from .conftest import ROOT, claims_of, mutated_papers, outcome_of, replace_in_entry

CLAIMS = claims_of("proofs/bb83_evaluation_cost.py", "derivations/bb83_naive.py",
                   "proofs/bb83_surfaces_continuous.py", "derivations/bd85_subdivision.py")


def edit(papers: Path, file: str, entry: str, old: str, new: str, *, count: int | None = 1) -> None:
    """Replace ``old`` by ``new`` inside the table ``[entry.<entry>]`` of ``papers/<file>``."""
    replace_in_entry(papers / file, entry, old, new, count=count)


def declare(papers: Path, file: str, after: str, line: str) -> None:
    """Declare one more symbol in ``papers/<file>`` (after the declaration ``after``)."""
    path = papers / file
    text = path.read_text()
    assert text.count(after) == 1
    path.write_text(text.replace(after, after + line + "\n"))


def names(items) -> set[str]:
    return {label for label, _ in items}


# --- the new claims and their qualifiers ---------------------------------------------

NEW = {
    "BB83:5.6-hermite-calls": "likely scan",
    "BB83:E34-subscripts": "likely scan",
    "BB83:E37-subscripts": "likely scan",
    "BB83:5.7-shared-edge-printed": "notation",
    "BB83:E28-boundary-name": "notation",
    "BD85:Map_Beta2_Surface_To_Bezier-gamma": "paper",
}


@pytest.fixture(scope="module")
def on_the_transcription():
    """The new claims checked once on the repository's papers, with their qualifiers."""
    context = Context(ROOT / "papers")
    results = [run_one(CLAIMS[i], context) for i in sorted(NEW)]
    return {r.claim.id: r for r in with_qualifiers(results, load_qualifiers(ROOT / "papers"))}


@pytest.mark.parametrize("claim_id", sorted(NEW))
def test_the_print_is_an_erratum_with_a_fitting_qualifier(on_the_transcription, claim_id):
    result = on_the_transcription[claim_id]
    assert result.outcome is not None, result.error
    assert result.outcome.verdict.value == "erratum", result.outcome.summary
    assert result.qualifier is not None and result.qualifier.value == NEW[claim_id]
    assert qualifier_problem(result) == ""
    assert result.outcome.correction and result.outcome.witness


# --- 1. BB83 §5.6: H(alpha_{i-1}, alpha_{i+1}, u) ------------------------------------

S56 = "bb83.s5_6.toml"
HERMITE = '"5.6-hermite-cost"'


def test_the_second_call_as_printed_ends_at_alpha_i_plus_1(on_the_transcription):
    outcome = on_the_transcription["BB83:5.6-hermite-calls"].outcome
    assert names(outcome.correction) == {"printed_second"}
    witness = dict(outcome.witness)["printed_second"]
    assert "u = 1" in witness and r"\alpha_{ip1}" in witness and r"\text{derived} = \alpha_{i}" in witness
    assert r"\alpha_{ip1}" not in dict(outcome.correction)["printed_second"]


def test_the_second_call_read_as_ending_at_alpha_i_holds(tmp_path):
    papers = mutated_papers(tmp_path, S56, "(alpha_ip1 - alpha_im1)", "(alpha_i - alpha_im1)", entry=HERMITE)
    assert outcome_of(CLAIMS["BB83:5.6-hermite-calls"], papers).verdict.value == "holds"


def test_a_wrong_first_call_is_named_too(tmp_path):
    papers = mutated_papers(tmp_path, S56, 'printed_first = "alpha_im1 + (alpha_i - alpha_im1)',
                            'printed_first = "alpha_im1 + (alpha_ip1 - alpha_im1)', entry=HERMITE)
    outcome = outcome_of(CLAIMS["BB83:5.6-hermite-calls"], papers)
    assert outcome.verdict.value == "erratum"
    assert names(outcome.correction) == {"printed_first", "printed_second"}


def test_the_hermite_cost_reading_ignores_the_printed_calls(tmp_path):
    papers = mutated_papers(tmp_path, S56, "(alpha_ip1 - alpha_im1)", "(alpha_i - alpha_im1)", entry=HERMITE)
    for folder in (ROOT / "papers", papers):
        assert outcome_of(CLAIMS["BB83:5.6-hermite-cost"], folder).verdict.value == "holds"


# --- 2. BB83 E34: garbled alpha subscripts and b_i -----------------------------------

S6 = "bb83.s6.toml"
E34_READING = [
    ('printed_d5 = "alpha_1pi*b[-2,1,1] = 0"', 'printed_d5 = "alpha1[2]*b[-2,1,1] = 0"'),
    ('printed_s5 = "alpha_1pi^2*b[-2,2,1] + alpha_2pi*b[-2,1,1] = 0"',
     'printed_s5 = "alpha1[2]^2*b[-2,2,1] + alpha2[2]*b[-2,1,1] = 0"'),
]
B_I = [(f"b_i[{k},{x}]", f"b[1,{k},{x}]") for k in (1, 2) for x in (0, 1)]


def test_e34_as_printed_names_two_joints_alike_and_b_1_as_b_i(on_the_transcription):
    outcome = on_the_transcription["BB83:E34-subscripts"].outcome
    # s5 is the rule at u_{i+2} only with alphas other than the ones d4, s4 need; b_i must be b_1
    assert names(outcome.correction) == {"d1", "d2", "s1", "s2", "s5"}
    witness = dict(outcome.witness)
    assert set(witness) == {"s5", "b_i"}
    assert "alpha1[2]" in witness["s5"] and "p1, p2" in witness["b_i"]
    evidence = dict(outcome.evidence)
    assert evidence["alpha_1mi read as"] == "$alpha1[-1]$" and evidence["alpha_1pi read as"] == "$alpha1[1]$"
    assert evidence["printed rows so read: same solutions as the generated ones"] == "yes"


def test_e34_with_the_readings_names_holds(tmp_path):
    papers = mutated_papers(tmp_path, S6, *E34_READING[0], entry="E34")
    edit(papers, S6, "E34", *E34_READING[1])
    for old, new in B_I:
        edit(papers, S6, "E34", old, new, count=None)
    assert outcome_of(CLAIMS["BB83:E34-subscripts"], papers).verdict.value == "holds"


def test_e34_with_its_own_alphas_at_u_i_plus_2_still_prints_b_i(tmp_path):
    papers = mutated_papers(tmp_path, S6, *E34_READING[0], entry="E34")
    edit(papers, S6, "E34", *E34_READING[1])
    outcome = outcome_of(CLAIMS["BB83:E34-subscripts"], papers)
    assert outcome.verdict.value == "erratum"
    assert names(outcome.correction) == {"d1", "d2", "s1", "s2"} and names(outcome.witness) == {"b_i"}


def test_e34_with_one_more_garbled_name_is_caught_in_its_row(tmp_path):
    papers = mutated_papers(tmp_path, S6, '"alpha_1*b[0,1,1] = b[-1,1,0]"', '"alpha_1mi*b[0,1,1] = b[-1,1,0]"', entry="E34")
    outcome = outcome_of(CLAIMS["BB83:E34-subscripts"], papers)
    assert outcome.verdict.value == "erratum" and "d3" in names(outcome.correction) and "d3" in names(outcome.witness)


def test_the_e34_reading_ignores_the_printed_rows(tmp_path):
    papers = mutated_papers(tmp_path, S6, '"alpha_1*b[0,1,1] = b[-1,1,0]"', '"alpha_1mi*b[0,1,1] = b[-1,1,0]"', entry="E34")
    for folder in (ROOT / "papers", papers):
        assert outcome_of(CLAIMS["BB83:E34"], folder).verdict.value == "holds"


# --- 3. BB83 E37: garbled alpha subscripts in the segments ----------------------------

E37_READING = {"alpha_im1": "alpha1[-1]", "alpha_2im1": "alpha2[-1]", "alpha_1im1": "alpha1[-1]",
               "alpha_2ip1": "alpha2[1]", "alpha_1ip1": "alpha1[1]", "alpha_1": "alpha1[0]"}


def _rewrite_e37(papers: Path, renames: dict[str, str], keys=("printed_",)) -> None:
    """Rename placeholders in E37's ``printed_*`` lines (whole names only)."""
    path = papers / S6
    lines = path.read_text().split("\n")
    start = lines.index("[entry.E37]")
    pattern = re.compile(r"\b(" + "|".join(map(re.escape, renames)) + r")\b")
    for k in range(start, len(lines)):
        if k > start and lines[k].startswith("[entry."):
            break
        if any(lines[k].startswith(f"{table}.{key}") for table in ("exprs", "where") for key in keys):
            lines[k] = pattern.sub(lambda m: renames[m.group(1)], lines[k])
    path.write_text("\n".join(lines))


def test_e37_as_printed_names_joint_values_twice(on_the_transcription):
    outcome = on_the_transcription["BB83:E37-subscripts"].outcome
    assert names(outcome.correction) == {"printed_b0", "printed_bm1", "printed_bm2", "printed_delta"}
    evidence = dict(outcome.evidence)
    for name, value in E37_READING.items():
        assert evidence[f"{name} read as"].startswith(f"${value}$")
    assert "alpha_1im1 and alpha_im1 read as alpha1[-1]" in outcome.summary
    assert "also read for" in dict(outcome.witness)["alpha_im1"]


def test_e37_with_the_readings_names_holds(papers_copy):
    papers = papers_copy
    _rewrite_e37(papers, E37_READING)
    assert outcome_of(CLAIMS["BB83:E37-subscripts"], papers).verdict.value == "holds"


def test_e37_with_a_name_no_reading_fits_names_the_segment(papers_copy):
    papers = papers_copy
    path = papers / S6
    text = path.read_text()
    line = next(x for x in text.split("\n") if x.startswith("exprs.printed_bm2"))
    path.write_text(text.replace(line, line.replace("alpha_1ip1", "alpha_1im1")))
    outcome = outcome_of(CLAIMS["BB83:E37-subscripts"], papers)
    assert outcome.verdict.value == "erratum"
    assert "not the solved segment" in outcome.summary
    assert {"printed_bm2", "printed_b0"} & names(outcome.witness)


def test_the_e37_reading_ignores_the_printed_segments(papers_copy):
    papers = papers_copy
    _rewrite_e37(papers, {"alpha_1ip1": "alpha_1im1"})
    for folder in (ROOT / "papers", papers):
        assert outcome_of(CLAIMS["BB83:E37"], folder).verdict.value == "holds"


# --- 4. BB83 §5.7: H(beta_{2,1}, beta_{2,2}; u) ------------------------------------------

S57 = "bb83.s5_7.toml"
EDGE = '"5.7-shared-edge-value"'
PRINTED_EDGE = 'exprs.printed_edge = "(1 - s)*beta[2,1] + s*beta[2,2]"'


def test_the_printed_betas_are_read_at_their_corners_and_the_subscripts_are_transposed(on_the_transcription):
    outcome = on_the_transcription["BB83:5.7-shared-edge-printed"].outcome
    assert dict(outcome.correction)["printed_edge"] == r"beta[1,2] \left(1 - s\right) + beta[2,2] s"
    assert dict(outcome.evidence) == {"beta_{2,1} at its corner": "$alpha[2,1]$", "beta_{2,2} at its corner": "$alpha[2,2]$"}


def test_the_transposed_beta_holds(tmp_path):
    papers = mutated_papers(tmp_path, S57, PRINTED_EDGE, PRINTED_EDGE.replace("beta[2,1]", "beta[1,2]"), entry=EDGE)
    declare(papers, S57, '"beta[2,2]" = "real"\n', '"beta[1,2]" = "real"')
    assert outcome_of(CLAIMS["BB83:5.7-shared-edge-printed"], papers).verdict.value == "holds"


@pytest.mark.parametrize(("new", "corrected"), [
    ("(1 - s)*alpha[2,1] + s*alpha[2,2]", "alpha[1,2]"),  # the note's reading: still the transposed corner
    ("(1 - s)*beta[2,2] + s*beta[2,1]", "beta[1,2]"),      # the corners swapped: both ends wrong
])
def test_other_printed_forms_are_errata_with_their_own_correction(tmp_path, new, corrected):
    papers = mutated_papers(tmp_path, S57, PRINTED_EDGE, f'exprs.printed_edge = "{new}"', entry=EDGE)
    outcome = outcome_of(CLAIMS["BB83:5.7-shared-edge-printed"], papers)
    assert outcome.verdict.value == "erratum"
    assert corrected in dict(outcome.correction)["printed_edge"]
    assert dict(outcome.correction)["printed_edge"] != dict(outcome.printed)["printed_edge"]


def test_the_shared_edge_reading_ignores_the_printed_form(tmp_path):
    papers = mutated_papers(tmp_path, S57, PRINTED_EDGE, PRINTED_EDGE.replace("beta[2,1]", "beta[2,2]"), entry=EDGE)
    for folder in (ROOT / "papers", papers):
        assert outcome_of(CLAIMS["BB83:5.7-shared-edge-value"], folder).verdict.value == "erratum"
    edit(papers, S57, EDGE, "(1 - s)*alpha[2,1]", "(1 - s)*alpha[1,2]")
    assert outcome_of(CLAIMS["BB83:5.7-shared-edge-value"], papers).verdict.value == "holds"


# --- 5. BB83 §5.7: "across a vertical patch boundary" for v = 0, 1 --------------------

PROPS = '"E28-properties"'
VERTICAL = 'flags.v_border_vertical = "1"'
MESH_ROWS = [f'  ["V[0,{b}]", "V[1,{b}]", "V[2,{b}]", "V[3,{b}]"],' for b in (4, 3, 2, 1, 0)]
MESH_COLUMNS = [f'  ["V[{a},4]", "V[{a},3]", "V[{a},2]", "V[{a},1]", "V[{a},0]"],' for a in range(4)]


def _transpose_mesh(papers: Path) -> None:
    edit(papers, S57, PROPS, "\n".join(MESH_ROWS), "\n".join(MESH_COLUMNS))


def test_the_v_borders_are_horizontal_on_the_printed_mesh(on_the_transcription):
    outcome = on_the_transcription["BB83:E28-boundary-name"].outcome
    assert dict(outcome.printed) == {"v_border": r"\text{vertical}"}
    assert dict(outcome.derived) == {"v_border": r"\text{horizontal}"}


def test_horizontal_as_printed_holds(tmp_path):
    papers = mutated_papers(tmp_path, S57, VERTICAL, 'flags.v_border_vertical = "0"', entry=PROPS)
    assert outcome_of(CLAIMS["BB83:E28-boundary-name"], papers).verdict.value == "holds"


@pytest.mark.parametrize(("flag", "expected"), [("1", "holds"), ("0", "erratum")])
def test_on_a_mesh_printed_the_other_way_round_vertical_is_right(tmp_path, flag, expected):
    papers = mutated_papers(tmp_path, S57, VERTICAL, f'flags.v_border_vertical = "{flag}"', entry=PROPS)
    _transpose_mesh(papers)
    assert outcome_of(CLAIMS["BB83:E28-boundary-name"], papers).verdict.value == expected


def test_the_e28_properties_ignore_the_boundary_word(tmp_path):
    papers = mutated_papers(tmp_path, S57, VERTICAL, 'flags.v_border_vertical = "0"', entry=PROPS)
    for folder in (ROOT / "papers", papers):
        assert outcome_of(CLAIMS["BB83:E28-properties"], folder).verdict.value == "holds"


# --- 6. BD85 Map_Beta2_Surface_To_Bezier: gamma read, never computed ------------------

SUB = "bd85.subdivision.toml"
SURFACE = "Map_Beta2_Surface_To_Bezier"
FIRST = '  "tau1 := 2*gamma",\n'


def test_the_printed_surface_map_reads_gamma_it_never_computes(on_the_transcription):
    outcome = on_the_transcription["BD85:Map_Beta2_Surface_To_Bezier-gamma"].outcome
    assert "`gamma := 1/(beta2 + 12)`" in dict(outcome.correction)["before statement 1"]
    assert dict(outcome.witness)["gamma"].startswith("statement 1 `tau1 := 2*gamma`")
    assert dict(outcome.evidence)["corrected outputs equal to the reading's"] == "16 of 16"


def test_the_surface_map_computing_gamma_first_holds(tmp_path):
    papers = mutated_papers(tmp_path, SUB, FIRST, '  "gamma := 1/(beta2 + 12)",\n' + FIRST, entry=SURFACE)
    assert outcome_of(CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-gamma"], papers).verdict.value == "holds"


def test_the_first_statement_that_reads_gamma_is_named(tmp_path):
    papers = mutated_papers(tmp_path, SUB, FIRST, '  "tau1 := 2/(beta2 + 12)",\n', entry=SURFACE)
    outcome = outcome_of(CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-gamma"], papers)
    assert outcome.verdict.value == "erratum"
    assert dict(outcome.witness)["gamma"].startswith("statement 2 `tau2 := gamma*(beta2 + 8)`")
