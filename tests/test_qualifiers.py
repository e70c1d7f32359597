"""Erratum qualifiers (``papers/errata.toml``): paper, likely scan or notation.

Every erratum has one, no other claim has one, a ``likely scan`` changes one symbol where
that can be seen, and the qualifier shows in ``show``, the reports and the lock."""

import json
import shutil
from pathlib import Path

import pytest

from betaverify.claims import Claim, Context, collect, erratum, holds, run_claims
from betaverify.claims.engine import Result, load_qualifiers, qualifier_problem, qualifier_problems
from betaverify.claims.lock import LockError, compare, lock_json, read_lock
from betaverify.claims.model import QUALIFIERS, Qualifier, single_change, token_difference
from betaverify.claims.transcription import TranscriptionError
from betaverify.cli import main

from .conftest import ROOT, without_progress

# --- the project's own table ---------------------------------------------------------


def test_every_table_of_the_project_names_a_registered_claim_and_fits_its_verdict():
    """The claims errata.toml names or the lock calls errata, checked: each erratum has a valid
    qualifier and no other has one (``check`` on every claim does the same for new errata)."""
    table = load_qualifiers(ROOT / "papers")
    assert table and set(q.value for q in table.values()) <= set(QUALIFIERS)
    claims = {c.id: c for c in collect(ROOT)}
    assert sorted(set(table) - set(claims)) == [], "papers/errata.toml names claims that are not registered"
    locked = read_lock(ROOT / "reports" / "claims.json")
    ids = set(table) | {i for i, e in locked.items() if e.get("verdict") == "erratum" and i in claims}
    results = run_claims([claims[i] for i in sorted(ids)], Context(ROOT / "papers"))
    assert qualifier_problems(results) == {}
    assert all(r.qualifier is not None for r in results if r.verdict == "erratum")


# --- the rules, on made-up results ---------------------------------------------------


def _result(claim_id="BB83:X", outcome=None, qualifier=None):
    outcome = outcome or erratum("m", "printed 0, not 1", printed={"x": "a + 0"}, correction={"x": "a + 1"},
                                 witness={"x": "a = 0: 0 vs 1"})
    item = Claim(claim_id, section="3", label="x", title="t", uses=(), check=lambda ctx: outcome)
    return Result(item, outcome, 0.0, qualifier=qualifier)


def test_an_erratum_without_a_qualifier_is_a_drift_and_cannot_be_locked():
    bare = _result()
    assert "without a qualifier" in qualifier_problem(bare) and '["BB83:X"]' in qualifier_problem(bare)
    qualified = _result(qualifier=Qualifier("likely scan", "the next line has 1"))
    locked = json.loads(lock_json([qualified]))["claims"]
    assert locked["BB83:X"]["qualifier"] == "likely scan"
    assert compare([qualified], locked) == []
    (drift,) = compare([bare], locked)
    assert drift.claim_id == "BB83:X" and "without a qualifier" in str(drift)
    with pytest.raises(LockError, match=r"BB83:X: erratum without a qualifier"):
        lock_json([bare])


def test_a_qualifier_on_a_claim_that_is_not_an_erratum_is_a_drift():
    stale = _result(outcome=holds("m", "fine"), qualifier=Qualifier("paper", "was an erratum"))
    assert "its verdict is holds: remove" in qualifier_problem(stale)
    locked = {"BB83:X": {"verdict": "holds", "digest": stale.outcome.digest}}
    (drift,) = compare([stale], locked)
    assert str(drift).startswith("BB83:X: holds -> holds (papers/errata.toml qualifies it as 'paper'")
    with pytest.raises(LockError, match="remove its"):
        lock_json([stale])
    # a verdict that changed and a table not yet removed: one drift that says both
    (drift,) = compare([stale], {"BB83:X": {"verdict": "erratum", "qualifier": "paper"}})
    assert drift.locked == "erratum" and drift.now == "holds" and "fine; papers/errata.toml" in drift.detail


def test_a_lock_without_qualifiers_reads_and_says_what_is_missing():
    qualified = _result(qualifier=Qualifier("notation", "a transpose"))
    old = json.loads(lock_json([qualified]))
    del old["claims"]["BB83:X"]["qualifier"]  # as written before qualifiers existed (same format)
    (drift,) = compare([qualified], old["claims"])
    assert "the lock has no qualifier for it, now 'notation'" in drift.detail
    changed = {"BB83:X": {**old["claims"]["BB83:X"], "qualifier": "paper"}}
    (drift,) = compare([qualified], changed)
    assert "qualifier 'paper' -> 'notation'" in drift.detail


def test_likely_scan_needs_one_changed_symbol_where_the_outcome_shows_it():
    assert token_difference(r"b_{i,-2}(0) = 1", r"b_{i-1,-2}(0) = 1") == 2
    one = _result(qualifier=Qualifier("likely scan", "r"))
    assert single_change(one.outcome)[0] is True and qualifier_problem(one) == ""
    wide = erratum("m", "s", printed={"W0": r"V_{1} + \frac{V_{0}}{2}"},
                   correction={"W0": r"\frac{2 V_{0} + V_{1} \beta_{2} + 8 V_{1}}{\beta_{2} + 12}"}, witness={"W0": "w"})
    assert "differ in" in qualifier_problem(_result(outcome=wide, qualifier=Qualifier("likely scan", "r")))
    assert qualifier_problem(_result(outcome=wide, qualifier=Qualifier("paper", "r"))) == ""
    assert qualifier_problem(_result(outcome=wide, qualifier=Qualifier("likely scan", "r", "derived form"))) == ""
    blind = erratum("m", "s", correction={"weight": "b_{1}(u)"}, witness={"w": "1 vs 2"})  # nothing printed
    assert single_change(blind)[0] is None
    assert qualifier_problem(_result(outcome=blind, qualifier=Qualifier("likely scan", "r"))) == ""


# --- the file -------------------------------------------------------------------------


@pytest.mark.parametrize(("text", "message"), [
    ('["BB83:E35"]\nqualifier = "scan"\nreason = "r"\n', "qualifier 'scan' must be one of 'paper', 'likely scan', 'notation'"),
    ('["BB83:E35"]\nqualifier = "paper"\n', "missing reason"),
    ('["BB83:E35"]\nqualifier = "paper"\nreason = "  "\n', "needs a one-line reason"),
    ('["BB83:E35"]\nqualifier = "paper"\nreason = "r"\nwhy = "x"\n', "unknown key(s) why"),
    ('["BB83:E35"]\nqualifier = "paper"\nreason = "r"\nunchecked = "x"\n', "only explains a 'likely scan'"),
    ('["BB83:E35"]\nqualifier = 1\nreason = "r"\n', "qualifier must be a string"),
    ('[E35]\nqualifier = "paper"\nreason = "r"\n', "not a claim id"),
    ('["BB83:E35"\n', "not valid TOML"),
])
def test_a_malformed_table_is_an_error_naming_file_claim_and_value(tmp_path, text, message):
    (tmp_path / "errata.toml").write_text(text)
    with pytest.raises(TranscriptionError) as info:
        load_qualifiers(tmp_path)
    assert message in str(info.value) and "errata.toml" in str(info.value)


def test_no_file_means_no_qualifiers(tmp_path):
    assert load_qualifiers(tmp_path) == {}


# --- the reports ------------------------------------------------------------------------


def test_the_index_groups_errata_by_qualifier_and_the_reports_show_it():
    from betaverify.report.html import render_html
    from betaverify.report.markdown import _claim_block, render_index, render_paper

    results = [_result("BB83:P1", qualifier=Qualifier("paper", "worded in the text")),
               _result("BB83:S1", qualifier=Qualifier("likely scan", "the next line has 1")),
               _result("BB83:N1", qualifier=Qualifier("notation", "a transpose")),
               _result("BB83:U1")]
    index = render_index(results, {"BB83": "t"})
    headings = ["### The paper's errata", "### Likely errors of the scan", "### Slips of notation",
                "### Errata without a valid qualifier"]
    at = [index.index(h) for h in headings]
    assert at == sorted(at)
    for heading, claim_id, end in zip(headings, ["P1", "S1", "N1", "U1"], at[1:] + [len(index)]):
        start = index.index(heading)
        assert f"[BB83:{claim_id}](BB83.md#bb83-{claim_id.lower()})" in index[start:end]
    assert "*Why likely scan:* the next line has 1" in index
    assert "1 paper, 1 likely scan, 1 notation" in index
    assert "| erratum (likely scan) |" in index and "| erratum (unqualified) |" in index
    block = "\n".join(_claim_block(results[1], None))
    assert "**Verdict: erratum (likely scan)**" in block and "*Qualifier:* likely scan: the next line has 1" in block
    assert "*Qualifier:* **invalid** (erratum without a qualifier" in "\n".join(_claim_block(results[3], None))
    paper = render_paper("BB83", results, None)
    assert "- [BB83:S1](#bb83-s1) (likely scan): printed 0, not 1" in paper
    page = render_html({"index.md": index, "BB83.md": paper}, {})
    assert "Likely errors of the scan" in page and "erratum (likely scan)" in page


# --- the command line, on a tiny project -------------------------------------------------

TINY = '''"""Two fast claims for the qualifier tests."""
from betaverify.claims import claim, erratum, holds


@claim("BB83:E35", section="6", label="E35", uses=["E35"], title="test erratum")
def e35(ctx):
    ctx.entry("E35")
    return erratum("test", "one index dropped", printed={"sum": "b_{i,-2}"}, correction={"sum": "b_{i-1,-2}"},
                   witness={"sum": "at 1: 1 vs 2"})


@claim("BB83:E7", section="3", label="E7", uses=["E7"], title="test holds")
def e7(ctx):
    ctx.entry("E7")
    return holds("test", "fine")
'''
E35 = '["BB83:E35"]\nqualifier = "likely scan"\nreason = "the next sentence reads b_(i-1,-2)"\n'


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def tiny(tmp_path, capsys) -> Path:
    """A project with a copy of papers/, its own errata.toml and a fresh lock."""
    root = tmp_path / "tiny"
    shutil.copytree(ROOT / "papers", root / "papers")
    (root / "papers" / "errata.toml").write_text(E35)
    (root / "derivations").mkdir()
    (root / "derivations" / "tiny_qualifiers.py").write_text(TINY)
    code, out, err = run(capsys, "--root", root, "report", "--out", root / "reports")
    assert code == 0, err
    return root


def test_show_check_and_reports_carry_the_qualifier(capsys, tiny):
    code, out, _ = run(capsys, "--root", tiny, "show", "BB83:E35")
    assert code == 0 and "qualifier: likely scan   (the next sentence reads b_(i-1,-2))" in out
    assert "lock:     agrees" in out
    assert json.loads((tiny / "reports" / "claims.json").read_text())["claims"]["BB83:E35"]["qualifier"] == "likely scan"
    assert "qualifier" not in json.loads((tiny / "reports" / "claims.json").read_text())["claims"]["BB83:E7"]
    assert "### Likely errors of the scan" in (tiny / "reports" / "index.md").read_text()
    assert "**Verdict: erratum (likely scan)**" in (tiny / "reports" / "BB83.md").read_text()
    code, out, _ = run(capsys, "--root", tiny, "check")
    assert code == 0, out


def test_check_names_an_erratum_without_a_table_and_report_refuses_to_lock_it(capsys, tiny):
    (tiny / "papers" / "errata.toml").write_text("")
    code, out, _ = run(capsys, "--root", tiny, "check")
    assert code == 1
    assert 'BB83:E35: erratum -> erratum (erratum without a qualifier: add a ["BB83:E35"] table to papers/errata.toml' in out
    code, out, _ = run(capsys, "--root", tiny, "show", "BB83:E35")
    assert code == 1 and "qualifier: INVALID  erratum without a qualifier" in out
    before = (tiny / "reports" / "claims.json").read_bytes()
    code, _, err = run(capsys, "--root", tiny, "report", "--out", tiny / "reports")
    assert code == 2 and without_progress(err).count("\n") == 1 and "cannot lock 1 claim(s)" in err and "BB83:E35" in err
    assert (tiny / "reports" / "claims.json").read_bytes() == before


def test_check_names_a_table_for_a_claim_that_is_not_an_erratum(capsys, tiny):
    with open(tiny / "papers" / "errata.toml", "a") as f:
        f.write('\n["BB83:E7"]\nqualifier = "paper"\nreason = "stale"\n')
    code, out, _ = run(capsys, "--root", tiny, "check", "--only", "BB83:E7")
    assert code == 1 and "BB83:E7: holds -> holds (papers/errata.toml qualifies it as 'paper', but its verdict is holds: " \
        'remove its ["BB83:E7"] table)' in out


def test_an_invalid_qualifier_exits_2_with_one_line(capsys, tiny):
    (tiny / "papers" / "errata.toml").write_text(E35.replace("likely scan", "scanner"))
    code, _, err = run(capsys, "--root", tiny, "check")
    assert code == 2 and without_progress(err).count("\n") == 1
    assert "errata.toml: ['BB83:E35']: qualifier 'scanner' must be one of" in err
