"""The command line end to end: exit codes and one-line errors."""

import json
import subprocess
import sys

import pytest

from betaverify.cli import main

from .conftest import ROOT, replace_once


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_check_passes_on_main(capsys):
    code, out, err = run(capsys, "--root", str(ROOT), "check", "--only", "BB83:E7,BD85:*")
    assert code == 0, out + err
    assert "all agree" in out


def test_changing_one_coefficient_of_e17_makes_check_fail_naming_it(capsys, papers_copy):
    """Over the claims of BB83's E1x equations and BD85's, not all: that a change reaches no
    claim that does not list the entry is the engine's gate (a check sees only its
    declared entries; test_engine), which a full run only repeated at far more CPU."""
    replace_once(papers_copy / "bb83.toml", "(6*beta1)*u", "(7*beta1)*u")
    code, out, err = run(capsys, "--root", str(ROOT), "--papers", str(papers_copy), "check", "--only", "BB83:E1*,BD85:*")
    assert code == 1
    assert "BB83:E17: holds -> erratum" in out
    drifted = [line for line in out.splitlines() if "->" in line]
    assert all("BB83:E17" in line for line in drifted), out


def test_show_prints_printed_derived_and_witness(capsys, papers_copy):
    replace_once(papers_copy / "bd85.toml", '"6*gamma",              "0"', '"5*gamma",              "0"')
    code, out, err = run(capsys, "--root", str(ROOT), "--papers", str(papers_copy), "show", "BD85:E11")
    assert code == 1  # drift from the lock
    assert "verdict:  erratum" in out and "witness:" in out and "C[1,0]" in out


def test_show_prints_indexed_symbols_with_subscripts(capsys):
    # BB83:E3-E5's differences are in the x coordinates Vx-1, Vx0, ...: printed as they are, they
    # read as arithmetic ("- Vx-1 + 2 Vx-2/3").
    code, out, err = run(capsys, "--root", str(ROOT), "show", "BB83:E3-E5")
    assert code == 0, out + err
    assert "V_{x,-1}" in out and "V_{x,0}" in out and "Vx-1" not in out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["show", "BB83:NOPE"], "unknown claim id 'BB83:NOPE'"),
        (["check", "--only", "XYZ*"], "matches no claim id"),
        (["frobnicate"], "invalid choice"),
        (["check", "--bogus"], "unrecognized arguments"),
    ],
)
def test_usage_errors_exit_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, "--root", str(ROOT), *argv)
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    "mutation, message",
    [
        (("(6*beta1)*u", "(6*beta1))*u"), "bb83.toml: entry 'E17', exprs.b0"),
        (("(6*beta1)*u", "(6*beta3)*u"), "unknown symbol 'beta3'"),
        (('[entry.E7]', '[entry.E7'), "malformed TOML"),
    ],
)
def test_bad_transcriptions_exit_2_naming_the_place(capsys, papers_copy, mutation, message):
    replace_once(papers_copy / "bb83.toml", *mutation)
    code, out, err = run(capsys, "--root", str(ROOT), "--papers", str(papers_copy), "check")
    assert code == 2
    assert message in err and err.count("\n") == 1


def test_report_command_writes_lock_and_markdown(capsys, tmp_path, monkeypatch):
    """The command end to end on a small subset of claims (the full run is below)."""
    import betaverify.cli as cli
    from betaverify.claims import collect

    subset = [c for c in collect(ROOT) if c.id in ("BB83:E7", "BD85:E13")]
    monkeypatch.setattr("betaverify.claims.registry.collect", lambda root: subset)
    monkeypatch.setattr("betaverify.report.collect_figures", lambda root: [])
    out = tmp_path / "r"
    code, stdout, _ = run(capsys, "--root", str(ROOT), "report", "--out", str(out))
    assert code == 0 and "2 claims" in stdout
    names = {p.name for p in out.iterdir()}
    assert {"index.md", "BB83.md", "BD85.md", "claims.json", "index.html"} <= names
    assert set(json.loads((out / "claims.json").read_text())["claims"]) == {"BB83:E7", "BD85:E13"}


def test_committed_reports_are_what_the_code_generates(all_results):
    """Regenerating gives byte-identical files: the committed reports/ (written by an
    earlier, separate run) equal a fresh rendering of the same results. The figures
    are the committed PNGs here; that each still shows what its code draws is
    tests/test_figure_comparison.py's test, one figure at a time."""
    from betaverify.claims import Context
    from betaverify.report import collect_figures, previous_figures, render_reports

    figures = collect_figures(ROOT)
    committed_figures = previous_figures(ROOT / "reports")
    drawn = {f.file for f in figures}
    assert not drawn - set(committed_figures), f"figures not committed: {sorted(drawn - set(committed_figures))}"
    assert not set(committed_figures) - drawn, f"figures no longer generated: {sorted(set(committed_figures) - drawn)}"
    files = render_reports(list(all_results.values()), Context(ROOT / "papers"), figures, committed_figures)
    for name, content in files.items():
        committed = (ROOT / "reports" / name).read_bytes()
        fresh = content.encode() if isinstance(content, str) else content
        assert fresh == committed, f"reports/{name} is stale: run 'betaverify report'"


def test_list_shows_locked_verdicts(capsys):
    code, out, _ = run(capsys, "--root", str(ROOT), "list", "--only", "BB83:E17")
    assert code == 0 and "BB83:E17" in out and "holds" in out


def test_cli_start_does_not_import_jax():
    # Every command's parser is built at start; only `fit` (and claims that need it) may load JAX.
    code = "import sys, betaverify.cli; sys.exit('jax' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0
