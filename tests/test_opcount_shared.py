"""Shared operation counts (each distinct subexpression once) and the count claims of BD85
judged against the corrected procedures (issue 30)."""

import sympy

from betaverify.symbolic.opcount import D, cost_procedure, count_procedure, reaches_sum

from .conftest import claims_of, mutated_papers, outcome_of, signature

CLAIMS = claims_of("derivations/bd85_subdivision.py", "derivations/bd85_procedures.py")


def checked(claim_id: str):
    """The claim's outcome on the repository's papers (only this claim is checked)."""
    return outcome_of(CLAIMS[claim_id])

SUBDIVISION = CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-count"].check.__globals__


def test_shared_count_of_a_small_procedure_where_reuse_matters():
    body = ["s := a + b", "x := (b + a)*c", "y := c*(a + b) + x", "z := s^2 + s*s"]
    cost = cost_procedure(body)
    assert cost.literal == count_procedure(body)
    assert (cost.literal.adds, cost.literal.mults) == (5, 4)
    # a + b once (commutative), (a + b)*c once, s^2 is s*s: 3 additions, 2 multiplications
    assert (cost.shared.adds, cost.shared.mults) == (3, 2)
    assert {r.expression: r.uses for r in cost.reuses} == {"(s * c)": 2, "(s * s)": 2, "(a + b)": 3}
    assert [cost.reaches("adds", n) for n in (2, 3, 4, 5, 6)] == ["", "shared", "between", "literal", ""]


def test_association_is_kept_as_written():
    # (a + b) + c and a + (b + c) are different values under the stated rules: nothing shared
    cost = cost_procedure(["x := a + b + c", "y := a + (b + c)"])
    assert cost.shared == cost.literal


def test_vector_and_scalar_parts_are_bounded_separately():
    cost = cost_procedure(["t := 2*g", "T := t*V1", "W := V0 + t*V1"], vectors=r"V\d")
    assert (cost.literal.mults, cost.shared.mults) == (1 + 2 * D, 1 + D)
    assert cost.reaches("mults", 1 + 2 * D) == "literal" and cost.reaches("mults", 2 + D) == ""
    k = sympy.Symbol("k")
    assert (cost * k).reaches("mults", k + k * D) == "shared"
    fixed = cost_procedure(["U := 3*V2"], vectors=r"V\d")
    assert reaches_sum("mults", 1 + 2 * D + D, [cost, fixed]) == "literal"
    assert reaches_sum("mults", 1 + D + D, [cost, fixed]) == "shared"
    # two summands that can each be evaluated at more than one cost are not combined
    assert reaches_sum("mults", 2 + 3 * D, [cost, cost]) == ""


def test_w21_reuses_t21_and_gives_the_printed_multiplications():
    ctx_cost = SUBDIVISION["_cost"]
    from betaverify.claims import Context

    from .conftest import ROOT

    context = Context(ROOT / "papers")
    claim_ctx = context.for_claim(CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-count"])
    programs, _ = SUBDIVISION["_surface_map_programs"](claim_ctx)
    printed = claim_ctx.entry("surface-total").count("map_mults")
    (prelude,) = [costs[0] for label, costs in programs.items() if "curve map" in label]
    # T21 := tau5*V[2,1] is the product W[2,1] recomputes: the shared count names it
    assert any(r.name == "T21" and r.uses == 2 for r in prelude.reuses)
    # the corrected program with only that product reused (W[2,1] reading T21) costs the printed mults
    program, _ = SUBDIVISION["_curve_prelude_program"](
        SUBDIVISION["corrected_curve"](claim_ctx)[0],
        SUBDIVISION["surface_repair"](claim_ctx.entry("Map_Beta2_Surface_To_Bezier").procedure(
            "Map_Beta2_Surface_To_Bezier"), claim_ctx.entry("Map_Beta2_Surface_To_Bezier").where["gamma"]).body,
        claim_ctx.entry("E13").raw["exprs"]["gamma"])
    w21 = [st.replace("tau5*V[2,1]", "T21") if st.startswith("W[2,1]") else st for st in program]
    assert sympy.expand(ctx_cost(w21).literal.mults - printed) == 0
    assert prelude.reaches("mults", printed) == "between"


def test_the_map_count_is_no_longer_a_false_erratum():
    # before issue 30: erratum on adds and mults, counted on the printed (wrong) statements, nothing shared
    outcome = checked("BD85:Map_Beta2_Surface_To_Bezier-count")
    assert outcome.verdict.value == "holds"
    assert "mults" not in dict(outcome.correction)
    total = checked("BD85:surface-total-count")
    assert {name for name, _ in total.correction} == {"poly_mults"}


def test_counts_are_of_the_corrected_procedure():
    evidence = dict(checked("BD85:Map_Beta2_Surface_To_Bezier-count").evidence)
    # the derived repair adds V[1,1] to W[0,3]'s tau3 sum: one more d-addition than the printed statements
    assert any("W[0,3]" in v and "V[1,1]" in v for k, v in evidence.items() if k.startswith("corrected"))
    assert "82 d + 2" in evidence["adds"]
    curve = dict(checked("BD85:Map_Beta2_Curve_To_Bezier").evidence)
    assert curve["repair: statement 1"] == "`tau1 := 1/(beta2 + 12)` -> `tau1 := 2/(beta2 + 12)`"
    assert curve["repair: statement 4"] == "`T := tau3*(V2 - V0)` -> `T := tau3*(V2 - V1)`"


def test_a_mutated_printed_count_changes_the_verdict(tmp_path):
    # 44d is above the literal 43d of the corrected procedure: no evaluation reaches it
    papers = mutated_papers(tmp_path, "bd85.subdivision.toml", 'counts.map_mults = "7 + 42*d"',
                            'counts.map_mults = "7 + 44*d"')
    mutated = outcome_of(CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-count"], papers)
    assert signature(mutated) != signature(checked("BD85:Map_Beta2_Surface_To_Bezier-count"))
    assert signature(mutated) == ("erratum", ("mults",))


def test_a_count_below_the_shared_count_is_an_erratum(tmp_path):
    papers = mutated_papers(tmp_path, "bd85.subdivision.toml", 'counts.map_adds = "2 + 79*d"',
                            'counts.map_adds = "2 + 73*d"')
    mutated = outcome_of(CLAIMS["BD85:Map_Beta2_Surface_To_Bezier-count"], papers)
    assert signature(mutated) == ("erratum", ("adds",))
    assert "shared $74 d + 2$" in dict(mutated.evidence)["adds"]
