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

