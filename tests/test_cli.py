"""The command line end to end: exit codes and one-line errors."""

import json
import shutil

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
    replace_once(papers_copy / "bb83.toml", "(6*beta1)*u", "(7*beta1)*u")
    code, out, err = run(capsys, "--root", str(ROOT), "--papers", str(papers_copy), "check")
    assert code == 1
    assert "BB83:E17: holds -> erratum" in out
    drifted = [line for line in out.splitlines() if "->" in line]
    assert all("BB83:E17" in line for line in drifted), out


def test_show_prints_printed_derived_and_witness(capsys, papers_copy):
    replace_once(papers_copy / "bd85.toml", '"6*gamma",              "0"', '"5*gamma",              "0"')
    code, out, err = run(capsys, "--root", str(ROOT), "--papers", str(papers_copy), "show", "BD85:E11")
    assert code == 1  # drift from the lock
    assert "verdict:  erratum" in out and "witness:" in out and "C[1,0]" in out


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


def test_report_writes_lock_and_markdown_and_is_reproducible(capsys, tmp_path):
    out1, out2 = tmp_path / "r1", tmp_path / "r2"
    assert run(capsys, "--root", str(ROOT), "report", "--out", str(out1))[0] == 0
    assert run(capsys, "--root", str(ROOT), "report", "--out", str(out2))[0] == 0
    names = sorted(p.name for p in out1.iterdir())
    assert {"index.md", "BB83.md", "BD85.md", "claims.json"} <= set(names)
    for name in names:
        assert (out1 / name).read_bytes() == (out2 / name).read_bytes(), name
    assert json.loads((out1 / "claims.json").read_text())["claims"]
    # the committed reports are what the code generates
    for name in ("index.md", "BB83.md", "BD85.md", "claims.json"):
        assert (out1 / name).read_text() == (ROOT / "reports" / name).read_text(), f"reports/{name} is stale"


def test_list_shows_locked_verdicts(capsys):
    code, out, _ = run(capsys, "--root", str(ROOT), "list", "--only", "BB83:E17")
    assert code == 0 and "BB83:E17" in out and "holds" in out
