"""Soundness of the engine: verdicts do not depend on order or parallelism, and
wrong transcriptions are caught (a fixed sample of mutants runs in CI; the full
run is `betaverify mutate --out reports/mutation.md`)."""

import random

from betaverify.claims import Context, collect, run_claims
from betaverify.claims.lock import lock_json
from betaverify.claims.mutate import generate_mutants, run_mutants, sample

from .conftest import ROOT

CLAIMS = collect(ROOT)


def test_order_and_parallelism_do_not_change_the_lock(all_results):
    chosen = CLAIMS[:12]
    sequential = [all_results[c.id] for c in chosen]  # checked one after another, in order
    shuffled = list(chosen)
    random.Random(7).shuffle(shuffled)
    parallel = run_claims(shuffled, Context(ROOT / "papers"), jobs=2, root=ROOT)
    assert [r.claim.id for r in parallel] == [c.id for c in shuffled]
    assert lock_json(sequential) == lock_json(parallel)


def test_a_fixed_sample_of_mutants_is_killed_or_explained(all_results):
    from betaverify.report.mutation import explanation_for, load_explanations

    explanations = load_explanations(ROOT)
    mutants = sample(generate_mutants(ROOT / "papers"), 40)
    assert len(mutants) == 40
    results = run_mutants(mutants, CLAIMS, ROOT / "papers", baseline=all_results)
    survivors = [f"{r.mutant.label}: {r.detail}" for r in results
                 if r.status == "survived" and not explanation_for(r, explanations)]
    assert not survivors, "\n".join(survivors)
    assert sum(r.status == "killed" for r in results) >= 25


def test_mutation_operators_cover_the_kinds_the_issue_lists():
    operators = {m.operator for m in generate_mutants(ROOT / "papers")}
    assert {"coefficient", "sign", "index", "drop-term", "exponent"} <= operators


def test_a_mutant_is_applied_to_the_copy_and_undone_after_an_error(tmp_path):
    import shutil

    import pytest

    from betaverify.claims.mutate import mutant_applied

    work = tmp_path / "papers"
    shutil.copytree(ROOT / "papers", work)
    mutant = generate_mutants(ROOT / "papers")[0]
    before = (work / mutant.file).read_text(encoding="utf-8")
    with pytest.raises(RuntimeError), mutant_applied(mutant, ROOT / "papers", work):
        changed = (work / mutant.file).read_text(encoding="utf-8")
        assert changed != before and f'"{mutant.mutated}"' in changed
        raise RuntimeError("a check that fails loudly")
    assert (work / mutant.file).read_text(encoding="utf-8") == before


def test_the_witness_audit_finds_a_comparison_whose_sides_coincide():
    import sys

    sys.path.insert(0, str(ROOT / "experiments"))
    from audit_witnesses import coinciding

    assert coinciding({"point": "u = 1/2", "Q": r"\frac{151}{404}", "R": r"\frac{151}{404}"}) == [("Q / R", r"\frac{151}{404}")]
    assert coinciding({"point": "u = 1/3", "Q": r"\frac{1}{9}", "R": "0"}) == []
    same = r"V[1,1] = 1:\ \text{printed} = 0,\ \text{derived} = 0"
    assert coinciding({"W[0,3]": same}) == [("W[0,3]", "0")]
    assert coinciding({"W[0,3]": same.replace("derived} = 0", r"derived} = \frac{1}{9}")}) == []
    assert coinciding({"W_1": "u = 1/3: printed 64/567, derived 64/567"}) == [("W_1", "64/567")]
    assert coinciding({"W_1": "u = 1/3: printed 64/567, derived 1/567"}) == []
