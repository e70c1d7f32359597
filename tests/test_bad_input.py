"""Everything a user can get wrong (issue 8, "bad input"): each case gets one line on
stderr naming the value and the rule, exit code 2 from the CLI (``ValueError`` from
the API), never a traceback, and never a half-written or silently wrong output.

The CLI runs in-process through :func:`betaverify.cli.main` (stderr via ``capsys``);
a few cases also run as real subprocesses to prove that no traceback reaches the
terminal. Claim checks are limited to the fast ``BB83:E7`` (``--only``); ``report``
runs on a tiny project (a copy of ``papers/`` and one claim module) so it takes
about a second.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from betaverify import cli
from betaverify.cli import main

from .conftest import ROOT, replace_once, without_progress

FAST = ("check", "--only", "BB83:E7")
VENV_BETAVERIFY = ROOT / ".venv" / "bin" / "betaverify"
GOOD_CSV = "x,y\n0,0\n1,2\n2,0\n3,2\n4,0\n"


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, message: str, expected_code: int = 2) -> None:
    """Exit ``expected_code`` with exactly one line on stderr that contains ``message``, after
    any progress lines."""
    assert code == expected_code, f"exit {code}, stderr: {err!r}"
    assert "Traceback" not in err, err
    err = without_progress(err)
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), f"expected one line on stderr, got {err!r}"
    assert lines[0].startswith("betaverify: "), lines[0]
    assert message in lines[0], f"{message!r} not in {lines[0]!r}"


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (including hidden temporaries) by relative path."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ============================================================================ transcriptions


def _part(papers: Path, text: str | bytes) -> Path:
    path = papers / "bb83.zz_fuzz.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    return path


MAIN_FILE_CASES = [
    pytest.param(b"", "needs a [paper] table with id = 'BB83'", id="empty main file"),
    pytest.param(b"\xff\xfe\x00\x01binary\x80\x81", "not UTF-8 text", id="binary main file"),
    pytest.param(b"\x00\x01\x02 [paper]", "malformed TOML", id="NUL bytes that are valid UTF-8"),
    pytest.param(b"[paper\nid = 'BB83'\n", "malformed TOML", id="unclosed table header"),
    pytest.param(b"[paper]\nid = \"BB83\nx = 1\n", "malformed TOML", id="unterminated string"),
    pytest.param(b"[paper]\nid = 'BB83'\nid = 'BB83'\n", "malformed TOML", id="duplicate key"),
    pytest.param(b"[paper]\nid = 'BD85'\n", "needs a [paper] table with id = 'BB83'", id="wrong paper id"),
    pytest.param(b"[paper]\nid = 'BB83'\n[extras]\n", "unknown table(s) extras", id="unknown table"),
]


@pytest.mark.parametrize("content, message", MAIN_FILE_CASES)
def test_bad_main_transcription_file_exits_2_naming_the_file(capsys, papers_copy, content, message):
    (papers_copy / "bb83.toml").write_bytes(content)
    code, out, err = run(capsys, "--root", ROOT, "--papers", papers_copy, *FAST)
    assert_one_line_error(code, err, message)
    assert "bb83.toml" in err


def test_missing_main_transcription_file(capsys, papers_copy):
    (papers_copy / "bb83.toml").unlink()
    code, _, err = run(capsys, "--root", ROOT, "--papers", papers_copy, *FAST)
    assert_one_line_error(code, err, "missing transcription of BB83")


def test_papers_folder_that_is_not_a_folder(capsys, tmp_path):
    (tmp_path / "file").write_text("x")
    for papers in (tmp_path / "nowhere", tmp_path / "file"):
        code, _, err = run(capsys, "--root", ROOT, "--papers", papers, *FAST)
        assert_one_line_error(code, err, "not a folder")


PART_FILE_CASES = [
    pytest.param(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not UTF-8 text", id="binary part file"),
    pytest.param("[entry.X\n", "malformed TOML", id="malformed part file"),
    pytest.param("[paper]\nid = 'BB83'\n", "only the main file bb83.toml has a [paper] table", id="second [paper] table"),
    pytest.param("entry = 5\n", "[entry] must hold tables", id="entry is not a table"),
    pytest.param("[entry]\nX = 5\n", "entry 'X': must be a table", id="entry value is not a table"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\n", "needs a non-empty string 'what'", id="missing what"),
    pytest.param("[entry.X]\nsection = 3\nlabel = 'X'\nwhat = 'w'\n", "needs a non-empty string 'section'",
                 id="section is a number"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nformula = 'u'\n", "unknown key(s) formula",
                 id="unknown entry key"),
    pytest.param("[symbols]\nu = 'complex'\n", "symbol 'u' has domain 'complex'", id="unknown domain"),
    pytest.param("[symbols]\nu = 'positive'\n", "declared again with domain 'positive'", id="symbol redeclared"),
    pytest.param("[symbols]\n'2x' = 'real'\n", "symbol '2x' is not a name", id="symbol that is not a name"),
    pytest.param("[entry.E7]\nsection = '3'\nlabel = 'E7'\nwhat = 'again'\n", "entry 'E7' is already transcribed",
                 id="duplicate entry key across files"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = \"__import__('os').system('x')\" }\n",
                 "unexpected character", id="python code in a formula"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = 'u.func' }\n",
                 "unexpected character '.'", id="attribute access in a formula"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = 'exp(u)' }\n",
                 "unknown function 'exp'", id="call outside the whitelist"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = 'u/0' }\n",
                 "division by zero", id="division by zero"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = '0^-1' }\n",
                 "division by zero", id="zero to a negative power"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = '9^9^9' }\n",
                 "exponent 387420489 is beyond", id="power too large to compute"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = '" + "(" * 300 + "u" + ")" * 300 + "' }\n",
                 "nested deeper than", id="nesting too deep"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nexprs = { a = 3 }\n",
                 "formulas are strings, got int", id="formula that is not a string"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nnumbers = { n = 0.5 }\n",
                 "write printed numbers as strings", id="printed number as a float"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nnumbers = { n = '.' }\n",
                 "plain decimal digits", id="printed number without digits"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nnumbers = { n = '+-5' }\n",
                 "plain decimal digits", id="printed number with two signs"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nmatrices = { M = [['1'], ['1', '2']] }\n",
                 "rows have different lengths", id="ragged matrix"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nmatrices = { M = [] }\n",
                 "non-empty list of rows", id="empty matrix"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nequations = { e = 'u == u' }\n",
                 "write one equation 'lhs = rhs'", id="equation with two equals signs"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\nwhere = { u = '1' }\n",
                 "shadows the declared symbol 'u'", id="where shadows a symbol"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\n"
                 "procedures = { p = { inputs = ['u'], body = ['y := z + 1'] } }\n",
                 "unknown symbol 'z'", id="procedure reads an undefined name"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\n"
                 "procedures = { p = { inputs = ['u'], body = [] } }\n",
                 "non-empty list of statements", id="procedure without statements"),
    pytest.param("[entry.X]\nsection = '3'\nlabel = 'X'\nwhat = 'w'\n"
                 "procedures = { p = { inputs = ['qz'], body = ['y := 1'] } }\n",
                 "'qz' is not a declared symbol", id="procedure input not declared"),
]


@pytest.mark.parametrize("content, message", PART_FILE_CASES)
def test_bad_part_file_exits_2_naming_file_and_place(capsys, papers_copy, content, message):
    _part(papers_copy, content)
    code, out, err = run(capsys, "--root", ROOT, "--papers", papers_copy, *FAST)
    assert_one_line_error(code, err, message)
    assert "bb83.zz_fuzz.toml" in err
    assert out == ""


def test_empty_part_file_adds_nothing_and_is_accepted(capsys, papers_copy):
    _part(papers_copy, b"")
    code, out, err = run(capsys, "--root", ROOT, "--papers", papers_copy, *FAST)
    assert code == 0 and without_progress(err) == "" and "all agree" in out


def test_wrong_entry_a_claim_uses_is_named(capsys, papers_copy):
    replace_once(papers_copy / "bb83.toml", "[entry.E7]", "[entry.E7x]")
    code, _, err = run(capsys, "--root", ROOT, "--papers", papers_copy, *FAST)
    assert_one_line_error(code, err, "E7")


# ============================================================================ claim ids


@pytest.mark.parametrize("argv, message", [
    pytest.param(["show", "BB83:NOPE"], "unknown claim id 'BB83:NOPE'", id="unknown id"),
    pytest.param(["show", "bd85:e11"], "unknown claim id 'bd85:e11'", id="ids are case-sensitive"),
    pytest.param(["show", ""], "unknown claim id ''", id="empty id"),
    pytest.param(["show", "BB83:E7; rm -rf /"], "unknown claim id", id="id with shell text"),
    pytest.param(["check", "--only", "NOPE:*"], "matches no claim id", id="check pattern matching nothing"),
    pytest.param(["list", "--only", "[BB83"], "matches no claim id", id="list with a broken glob"),
    pytest.param(["check", "--only", ""], "names no claim id pattern", id="empty --only"),
    pytest.param(["check", "--only", " , "], "names no claim id pattern", id="--only of separators"),
    pytest.param(["show"], "the following arguments are required: ID", id="show without an id"),
    pytest.param(["check", "--only", "BB83:E7", "--jobs", "0"], "--jobs must be at least 1", id="zero jobs"),
    pytest.param(["check", "--jobs", "two"], "invalid int value", id="jobs not a number"),
    pytest.param([], "required: COMMAND", id="no command"),
])
def test_usage_errors_exit_2_with_one_line(capsys, argv, message):
    code, out, err = run(capsys, "--root", ROOT, *argv)
    assert_one_line_error(code, err, message)


def test_show_hints_at_known_ids_of_the_same_paper(capsys):
    code, _, err = run(capsys, "--root", ROOT, "show", "BB83:zzzz")
    assert_one_line_error(code, err, "known ids include BB83:")


@pytest.mark.parametrize("typed, meant", [("bb83:e17", "BB83:E17"), ("BB83:E7777", "BB83:E7"), ("BB83:5.4-hul", "BB83:5.4-hull"),
                                          ("BB83:P5", "BB83:P5-control or BB83:P5-control-tangents")])
def test_show_suggests_the_id_meant(capsys, typed, meant):
    code, _, err = run(capsys, "--root", ROOT, "show", typed)
    assert_one_line_error(code, err, f"unknown claim id {typed!r}; did you mean {meant}")


def test_root_without_a_project(capsys, tmp_path):
    code, _, err = run(capsys, "--root", tmp_path, *FAST)
    assert_one_line_error(code, err, "has no papers/ folder")


# ============================================================================ render: vertex files


def _npy_bytes(array) -> bytes:
    import io

    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


_GOOD_NPY = _npy_bytes(np.array([[0, 0], [1, 2], [2, 0], [3, 2.0]]))

RENDER_FILE_CASES = [
    # CSV
    pytest.param("v.csv", b"", "no vertices found", id="empty csv"),
    pytest.param("v.csv", b"# only comments\n\n   \n", "no vertices found", id="csv of comments"),
    pytest.param("v.csv", b"x,y\n", "no vertices found", id="csv with a header only"),
    pytest.param("v.csv", b"\xff\xfe\x00binary\x00", "cannot read", id="binary csv"),
    pytest.param("v.csv", b"0,0\n1,1\n2,zero\n3,3\n", ":3: not a row of numbers", id="csv word in a row"),
    pytest.param("v.csv", b"0,0\n1,1,1\n2,2\n3,3\n", "different numbers of columns", id="ragged csv"),
    pytest.param("v.csv", b"0,0\n1,1\n2,2\n", "at least 4 control vertices, got 3", id="csv with 3 vertices"),
    pytest.param("v.csv", b"0\n1\n2\n", "at least 4 control vertices, got 3", id="csv with 1 column and 3 rows"),
    pytest.param("v.csv", b"0,0,0,0\n1,1,1,1\n2,2,2,2\n3,3,3,3\n", "shape (n, 1), (n, 2) or (n, 3), got (4, 4)",
                 id="csv with 4 columns"),
    pytest.param("v.csv", b"0,0\n1,nan\n2,0\n3,1\n", "v.csv:2: 'nan' is not finite", id="csv NaN"),
    pytest.param("v.csv", b"0,0\n1,inf\n2,0\n3,1\n", "v.csv:2: 'inf' is not finite", id="csv inf"),
    pytest.param("v.csv", b"0,0\n1,1e999\n2,0\n3,1\n", "v.csv:2: '1e999' is not finite", id="csv overflow to inf"),
    pytest.param("v.csv", b"0,0\n1,1e250\n2,0\n3,1\n", "magnitude at most", id="csv huge coordinate"),
    pytest.param("v.csv", b"0,0\n1,1\n2,0\n3,1\nx,y\n", ":5: not a row of numbers", id="csv header after rows"),
    pytest.param("v.csv", b"1,2x\n1,1\n2,0\n3,1\n", ":1: not a row of numbers", id="csv typo in first row"),
    # float() would read these as 10 and 1
    pytest.param("v.csv", b"0,0\n1_0,1\n2,0\n3,1\n", ":2: not a row of numbers: '1_0'", id="csv digit separator"),
    pytest.param("v.csv", "0,0\n\u0661,1\n2,0\n3,1\n".encode(), ":2: not a row of numbers", id="csv arabic-indic digit"),
    # JSON
    pytest.param("v.json", b"", "cannot read", id="empty json"),
    pytest.param("v.json", b"\x00\xff\xfe", "cannot read", id="binary json"),
    pytest.param("v.json", b"[[0, 0], [1, ", "cannot read", id="truncated json"),
    pytest.param("v.json", b"[]", "non-empty list of vertices", id="empty json list"),
    pytest.param("v.json", b"{}", "'vertices' key", id="json object without vertices"),
    pytest.param("v.json", b"{\"vertices\": {}}", "non-empty list of vertices", id="json vertices not a list"),
    pytest.param("v.json", b"42", "non-empty list of vertices", id="json scalar"),
    pytest.param("v.json", b"[[0, 0], [1], [2, 2], [3, 3]]", "rectangular numeric array", id="ragged json"),
    pytest.param("v.json", b"[[0, 0], [1, \"a\"], [2, 2], [3, 3]]", "entry (1, 1) is \"a\", not a number", id="json string coordinate"),
    pytest.param("v.json", b"[[0, 0], [1, true], [2, 2], [3, 3]]", "entry (1, 1) is true, not a number", id="json boolean coordinate"),
    pytest.param("v.json", b"[[0, 0], [1, null], [2, 2], [3, 3]]", "entry (1, 1) is null, not a number", id="json null coordinate"),
    pytest.param("v.json", b"[[0, 0], [1, NaN], [2, 2], [3, 3]]", "entry (1, 1) is not finite", id="json NaN"),
    pytest.param("v.json", b"[[0, 0], [1, Infinity], [2, 2], [3, 3]]", "entry (1, 1) is not finite", id="json Infinity"),
    pytest.param("v.json", b"[[0, 0], [1, 1e400], [2, 2], [3, 3]]", "entry (1, 1) is not finite", id="json overflow"),
    pytest.param("v.json", b"[[0, 0], [1, " + b"9" * 400 + b"], [2, 2], [3, 3]]", "entry (1, 1) is too large for a float",
                 id="json integer too large for a float"),
    pytest.param("v.json", b"[0, 1, 2, 3]", "shape (n, 1), (n, 2) or (n, 3), got (4,)", id="json flat list"),
    pytest.param("v.json", b"[[[0, 0]], [[1, 1]], [[2, 2]], [[3, 3]]]", "shape (n, 1), (n, 2) or (n, 3), got (4, 1, 2)",
                 id="json too many dimensions"),
    pytest.param("v.json", b"[" * 100_000 + b"]" * 100_000, "nested too deeply", id="json nested 100000 deep"),
    # NPY
    pytest.param("v.npy", b"", "cannot read", id="empty npy"),
    pytest.param("v.npy", b"hello, world", "cannot read", id="npy that is not npy"),
    pytest.param("v.npy", _GOOD_NPY[:-5], "cannot read", id="truncated npy data"),
    pytest.param("v.npy", _GOOD_NPY[:40], "cannot read", id="truncated npy header"),
    pytest.param("v.npy", _npy_bytes(np.array([[0, 0], [1, np.nan], [2, 0], [3, 1.0]])), "entry (1, 1) is not finite", id="npy NaN"),
    pytest.param("v.npy", _npy_bytes(np.array([[0, 0], [1, -np.inf], [2, 0], [3, 1.0]])), "entry (1, 1) is not finite", id="npy -inf"),
    pytest.param("v.npy", _npy_bytes(np.zeros((4, 2), dtype=complex)), "numeric array of reals, got dtype complex128",
                 id="npy complex"),
    pytest.param("v.npy", _npy_bytes(np.zeros((4, 2), dtype=bool)), "numeric array of reals, got dtype bool", id="npy bool"),
    pytest.param("v.npy", _npy_bytes(np.array([["0", "0"]] * 4)), "numeric array of reals", id="npy strings"),
    pytest.param("v.npy", _npy_bytes(np.zeros(4, dtype=[("x", "f8"), ("y", "f8")])), "numeric array of reals",
                 id="npy structured"),
    pytest.param("v.npy", _npy_bytes(np.float64(3.0)), "expected a non-empty array of vertices, got shape ()", id="npy scalar"),
    pytest.param("v.npy", _npy_bytes(np.zeros((0, 2))), "expected a non-empty array of vertices, got shape (0, 2)", id="npy empty array"),
    pytest.param("v.npy", _npy_bytes(np.zeros((3, 3))), "at least 4 control vertices, got 3", id="npy 3 vertices"),
    pytest.param("v.npy", _npy_bytes(np.zeros((4, 2, 1))), "shape (n, 1), (n, 2) or (n, 3)", id="npy 3-d array for a curve"),
    # suffixes
    pytest.param("v.xyz", b"0,0\n1,1\n2,0\n3,1\n", "unknown format .xyz; use .csv, .json or .npy", id="unknown suffix"),
    pytest.param("vertices", b"0,0\n1,1\n2,0\n3,1\n", "no suffix", id="no suffix"),
]


@pytest.mark.parametrize("name, content, message", RENDER_FILE_CASES)
def test_bad_vertex_file_exits_2_and_writes_nothing(capsys, tmp_path, name, content, message):
    src = tmp_path / name
    src.write_bytes(content)
    out = tmp_path / "out" / "curve.csv"
    out.parent.mkdir()
    code, stdout, err = run(capsys, "render", src, "--eps", "0.1", "--out", out)
    assert_one_line_error(code, err, message)
    assert stdout == "" and list(out.parent.iterdir()) == []


SURFACE_CASES = [
    pytest.param("g.npy", _npy_bytes(np.zeros((3, 4, 3))), "at least 4 x 4 control vertices, got 3 x 4", id="3 rows"),
    pytest.param("g.npy", _npy_bytes(np.zeros((4, 3, 3))), "at least 4 x 4 control vertices, got 4 x 3", id="3 columns"),
    pytest.param("g.npy", _npy_bytes(np.zeros((4, 4, 2))), "shape (n, m, 3), got (4, 4, 2)", id="2-d points"),
    pytest.param("g.npy", _npy_bytes(np.zeros((16, 3))), "shape (n, m, 3), got (16, 3)", id="flat list of points"),
    pytest.param("g.npy", _npy_bytes(np.full((4, 4, 3), np.inf)), "entry (0, 0, 0) is not finite", id="infinite graph"),
    pytest.param("g.json", json.dumps([[[0, 0, 0]] * 4] * 3 + [[[0, 0, 0]] * 3]).encode(), "rectangular numeric array",
                 id="ragged json graph"),
    pytest.param("g.csv", b"0,0,0\n", "read from .npy or .json, not .csv", id="csv surface"),
]


@pytest.mark.parametrize("name, content, message", SURFACE_CASES)
def test_bad_surface_file_exits_2(capsys, tmp_path, name, content, message):
    src = tmp_path / name
    src.write_bytes(content)
    code, _, err = run(capsys, "render", src, "--surface", "--eps", "0.1", "--out", tmp_path / "m.obj")
    assert_one_line_error(code, err, message)
    assert not (tmp_path / "m.obj").exists()


@pytest.mark.parametrize("argv, message", [
    pytest.param(["--eps", "0"], "eps must be > 0", id="eps zero"),
    pytest.param(["--eps", "-1"], "eps must be > 0", id="eps negative"),
    pytest.param(["--eps", "nan"], "eps must be finite", id="eps NaN"),
    pytest.param(["--eps", "inf"], "eps must be finite", id="eps inf"),
    pytest.param(["--eps", "tiny"], "invalid decimal value: 'tiny'", id="eps not a number"),
    pytest.param(["--eps", "1_0"], "invalid decimal value: '1_0'", id="eps with a digit separator"),  # float(): 10
    pytest.param(["--eps", "0.1", "--beta2", "-1"], "beta2 must be >= 0", id="beta2 negative"),
    pytest.param(["--eps", "0.1", "--beta2=-inf"], "beta2 must be finite", id="beta2 -inf"),
    pytest.param(["--eps", "0.1", "--beta2", "nan"], "beta2 must be finite", id="beta2 NaN"),
    pytest.param(["--eps", "0.1", "--max-depth", "-1"], "max_depth must be an integer in [0, 48]", id="negative depth"),
    pytest.param(["--eps", "0.1", "--max-depth", "99"], "max_depth must be an integer in [0, 48]", id="depth too large"),
    pytest.param(["--eps", "1e-9", "--max-depth", "1"], "max_depth=1", id="depth cap reached"),
    pytest.param(["--eps", "1e-9", "--max-pieces", "4"], "would exceed max_pieces=4", id="piece cap reached"),
    pytest.param(["--eps", "0.1", "--max-pieces", "0"], "max_pieces must be a positive integer", id="no pieces"),
    pytest.param(["--eps", "0.1", "--flatness", "line"], "invalid choice: 'line'", id="unknown flatness"),
    pytest.param(["--out", "x.csv"], "the following arguments are required: --eps", id="no eps"),
])
def test_bad_render_options_exit_2(capsys, tmp_path, argv, message):
    src = tmp_path / "v.csv"
    src.write_text(GOOD_CSV)
    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path / "o.csv")]
    code, _, err = run(capsys, "render", src, *argv)
    assert_one_line_error(code, err, message)
    assert not (tmp_path / "o.csv").exists()


def test_render_file_and_sample_are_exclusive(capsys, tmp_path):
    src = tmp_path / "v.csv"
    src.write_text(GOOD_CSV)
    code, _, err = run(capsys, "render", src, "--sample", "wave", "--eps", "0.1", "--out", tmp_path / "o.csv")
    assert_one_line_error(code, err, "exactly one of VERTICES or --sample")
    code, _, err = run(capsys, "render", tmp_path / "missing.csv", "--eps", "0.1", "--out", tmp_path / "o.csv")
    assert_one_line_error(code, err, "missing.csv: no such file")


def test_csv_with_byte_order_mark_keeps_its_first_vertex(capsys, tmp_path):
    """A spreadsheet's UTF-8 BOM must not turn the first data row into a skipped "header"."""
    from betaverify.render.command import load_vertices

    plain, bom = tmp_path / "plain.csv", tmp_path / "bom.csv"
    plain.write_text("0,0\n1,2\n2,0\n3,2\n4,0\n")
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    assert np.array_equal(load_vertices(bom), load_vertices(plain))
    assert load_vertices(bom).shape == (5, 2)


def test_csv_header_of_names_is_still_skipped(tmp_path):
    from betaverify.render.command import load_vertices

    src = tmp_path / "v.csv"
    src.write_text("# control polygon\nx, y\n0,0\n1,2\n2,0\n3,2\n")
    assert load_vertices(src).shape == (4, 2)
    src.write_text("x,y\nx,y\n0,0\n1,2\n2,0\n3,2\n")
    with pytest.raises(ValueError, match=":2: not a row of numbers"):
        load_vertices(src)


def test_render_rejects_nul_bytes_and_non_finite_values_naming_file_and_place(capsys, tmp_path):
    """Render used to pass NUL bytes through to ``float`` and leave NaN/inf to the
    subdivision checks (whose message names no file); the shared reader rejects both."""
    cases = {
        "nul.csv": (b"0,0\n1,1\x00\n2,0\n3,1\n", "nul.csv: not a text CSV file (contains NUL bytes)"),
        "nan.csv": (b"x,y\n0,0\n1,NaN\n2,0\n3,1\n", "nan.csv:3: 'NaN' is not finite (no NaN/inf)"),
        "inf.json": (b'{"vertices": [[0, 0], [1, 1], [2, -Infinity], [3, 1]]}', "inf.json: entry (2, 1) is not finite"),
        "nan.npy": (_npy_bytes(np.array([[0, 0], [1, 1], [2, 0], [3, np.nan]])), "nan.npy: entry (3, 1) is not finite"),
    }
    for name, (content, message) in cases.items():
        (tmp_path / name).write_bytes(content)
        code, _, err = run(capsys, "render", tmp_path / name, "--eps", "0.1", "--out", tmp_path / "o.csv")
        assert_one_line_error(code, err, message)
    assert not (tmp_path / "o.csv").exists()


def test_fit_reads_a_csv_with_byte_order_mark_like_render(tmp_path):
    """Fit used to read a spreadsheet's BOM into the first cell, so a header line was
    not recognised ('\ufeffx' is not a number)."""
    from betaverify.fit.io import load_points
    from betaverify.render.command import load_vertices

    plain, bom = tmp_path / "plain.csv", tmp_path / "bom.csv"
    plain.write_text(GOOD_CSV)
    bom.write_bytes(b"\xef\xbb\xbf" + plain.read_bytes())
    np.testing.assert_array_equal(load_points(bom), VERTS)
    np.testing.assert_array_equal(load_points(bom), load_vertices(bom))
    bom.write_bytes(b"\xef\xbb\xbf0,0\n1,2\n2,0\n3,2\n4,0\n")  # no header: the first row is data
    np.testing.assert_array_equal(load_points(bom), VERTS)


def test_render_and_fit_read_the_same_files_the_same_way(tmp_path):
    """One reader: the same file gives the same array, or the same message, to both."""
    from betaverify.fit.core import FitError
    from betaverify.fit.io import load_points
    from betaverify.render.command import load_vertices

    files = {
        "a.txt": GOOD_CSV.encode(),
        "b.csv": b"\xef\xbb\xbf# polygon\nx,y\n\n" + b"\n".join(b"%g,%g" % tuple(v) for v in VERTS),
        "c.json": json.dumps({"vertices": VERTS.tolist()}).encode(),
        "d.npy": _npy_bytes(VERTS.astype(np.int32)),
        "e.csv": b"0,0\n1,2\x00\n",
        "f.csv": b"0,0\n1,inf\n",
        "g.json": b"[[0, 0], [1, true]]",
        "h.json": b"[[0, 0], [1, 1e999]]",
        "i.npy": _npy_bytes(np.array([[0, 0], [np.inf, 1]])),
        "j.npy": _npy_bytes(np.zeros((4, 2), dtype=bool)),
        "k.json": b"[[0, 0], [1]]",
    }
    for name, content in files.items():
        path = tmp_path / name
        path.write_bytes(content)
        try:
            fit = load_points(path, what="vertices")
        except FitError as err:
            with pytest.raises(ValueError) as info:
                load_vertices(path)
            assert str(info.value) == str(err) and name in str(err), name
        else:
            np.testing.assert_array_equal(load_vertices(path), fit)
            np.testing.assert_array_equal(fit, VERTS)


# ============================================================================ render: output


def _good_source(tmp_path: Path) -> Path:
    src = tmp_path / "v.csv"
    src.write_text(GOOD_CSV)
    return src


def test_render_out_under_a_file_or_missing_folder_exits_2(capsys, tmp_path):
    src = _good_source(tmp_path)
    (tmp_path / "afile").write_text("keep")
    for out, reason in ((tmp_path / "afile" / "c.csv", "Not a directory"),
                        (tmp_path / "missing" / "c.csv", "No such file or directory")):
        code, _, err = run(capsys, "render", src, "--eps", "0.1", "--out", out)
        assert_one_line_error(code, err, f"cannot write {out}: {reason}")
    assert (tmp_path / "afile").read_text() == "keep"
    assert not (tmp_path / "missing").exists()


def test_render_out_is_a_folder_exits_2_and_leaves_it(capsys, tmp_path):
    src = _good_source(tmp_path)
    folder = tmp_path / "c.csv"
    folder.mkdir()
    code, _, err = run(capsys, "render", src, "--eps", "0.1", "--out", folder)
    assert_one_line_error(code, err, f"cannot write {folder}")
    assert folder.is_dir() and list(folder.iterdir()) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.csv", "v.csv"]


def test_render_into_read_only_folder_exits_2_and_keeps_the_old_file(capsys, tmp_path, monkeypatch):
    """Simulated permission error (tests may run as root, who ignores file modes)."""
    src = _good_source(tmp_path)
    out = tmp_path / "c.csv"
    out.write_text("old output\n")

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", denied)
    code, _, err = run(capsys, "render", src, "--eps", "0.1", "--out", out)
    assert_one_line_error(code, err, f"cannot write {out}: Permission denied")
    assert out.read_text() == "old output\n"


def test_render_failing_midway_leaves_no_half_written_file(capsys, tmp_path, monkeypatch):
    """A write that fails after part of the data (disk full) must not leave a truncated
    file nor destroy the previous one."""
    src = _good_source(tmp_path)
    out = tmp_path / "c.csv"
    out.write_text("old output\n")
    real_fdopen = os.fdopen

    class HalfWriter:
        def __init__(self, handle):
            self.handle = handle

        def write(self, data):
            self.handle.write(data[: len(data) // 2])
            self.handle.flush()
            raise OSError(errno.ENOSPC, "No space left on device")

        def __getattr__(self, name):
            return getattr(self.handle, name)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()

    monkeypatch.setattr(os, "fdopen", lambda fd, *a, **k: HalfWriter(real_fdopen(fd, *a, **k)))
    code, _, err = run(capsys, "render", src, "--eps", "0.001", "--out", out)
    assert_one_line_error(code, err, "No space left on device")
    assert out.read_text() == "old output\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.csv", "v.csv"], "temporary file left behind"


# ============================================================================ numeric API


def _delta_zero_beta2(beta1: float) -> float:
    return -(2 * beta1**3 + 4 * beta1**2 + 4 * beta1 + 2)


VERTS = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0], [3.0, 2.0], [4.0, 0.0]])


@pytest.mark.parametrize("beta1", [1.0, 2.0, 0.5, 0.1, 3.7, 1e-3])
def test_delta_zero_is_rejected_naming_the_rule(beta1):
    from betaverify.numeric import UniformBetaSpline, UniformBetaSplineSurface

    beta2 = _delta_zero_beta2(beta1)
    with pytest.raises(ValueError, match=r"delta\(beta1, beta2\) = .* must not vanish") as info:
        UniformBetaSpline(VERTS, beta1, beta2)
    assert "\n" not in str(info.value) and f"beta1={beta1}" in str(info.value)
    with pytest.raises(ValueError, match="must not vanish"):
        UniformBetaSplineSurface(np.zeros((4, 4, 3)), beta1, beta2)


def test_delta_nonzero_near_the_zero_set_is_accepted():
    from betaverify.numeric import UniformBetaSpline

    curve = UniformBetaSpline(VERTS, 1.0, _delta_zero_beta2(1.0) + 0.5)
    assert np.isfinite(np.asarray(curve(np.linspace(0, 2, 9)))).all()


@pytest.mark.parametrize("beta1", [0.0, -0.0, -1.0, -1e-300, float("nan"), float("-inf")])
def test_beta1_not_positive_is_rejected(beta1):
    from betaverify.numeric import UniformBetaSpline

    with pytest.raises(ValueError, match="beta1"):
        UniformBetaSpline(VERTS, beta1, 0.0)


def test_continuous_alphas_with_delta_zero_at_a_joint_or_between_joints():
    from betaverify.numeric import ContinuousBetaSpline

    a1 = np.ones(3)
    with pytest.raises(ValueError, match="must not vanish"):
        ContinuousBetaSpline(VERTS, a1, np.array([0.0, _delta_zero_beta2(1.0), 0.0]))
    # delta(1, a2) = a2 + 12 changes sign between joints 0 and 1: the interpolated beta2(u) crosses it
    with pytest.raises(ValueError, match="segment 0: .*vanishes or changes sign"):
        ContinuousBetaSpline(VERTS, a1, np.array([0.0, -20.0, -20.0]))
    with pytest.raises(ValueError, match="alpha1 must be > 0"):
        ContinuousBetaSpline(VERTS, np.array([1.0, 0.0, 1.0]), np.zeros(3))
    with pytest.raises(ValueError, match=r"length n - 2 = 3"):
        ContinuousBetaSpline(VERTS, np.ones(4), np.zeros(4))


@pytest.mark.parametrize("vertices, message", [
    pytest.param(VERTS[:3], "at least 4 control vertices; got 3", id="too few vertices"),
    pytest.param(VERTS[:0], "at least 4 control vertices; got 0", id="no vertices"),
    pytest.param(VERTS[:, :0], "dimension d >= 1", id="0-d vertices"),
    pytest.param(VERTS.ravel(), r"shape \(n, d\)", id="flat vertices"),
    pytest.param(VERTS[:, :, None], r"shape \(n, d\)", id="3-d array"),
    pytest.param(np.where(VERTS == 2.0, np.nan, VERTS), "finite", id="NaN vertex"),
    pytest.param(np.where(VERTS == 2.0, np.inf, VERTS), "finite", id="inf vertex"),
    pytest.param(VERTS.astype(complex), "real", id="complex vertices"),
    pytest.param([["a", "b"]] * 4, "numeric", id="string vertices"),
])
def test_bad_vertices_for_the_numeric_api(vertices, message):
    from betaverify.numeric import ContinuousBetaSpline, UniformBetaSpline

    with pytest.raises(ValueError, match=message):
        UniformBetaSpline(vertices, 1.0, 0.0)
    with pytest.raises(ValueError, match=message):
        ContinuousBetaSpline(vertices, np.ones(3), np.zeros(3))


@pytest.mark.parametrize("t", [float("nan"), float("inf"), -0.5, 2.5])
def test_parameter_outside_the_domain(t):
    from betaverify.numeric import UniformBetaSpline

    with pytest.raises(ValueError, match=r"parameter domain \[0, 2"):
        UniformBetaSpline(VERTS, 1.0, 0.0)(np.array([0.0, t]))


# ============================================================================ report: output and interruption

TINY_CLAIM = '''"""One fast claim for testing `betaverify report` on a tiny project."""
from betaverify.claims import claim
from betaverify.checks import compare_forms
from betaverify.symbolic import SEGMENT_NAMES, uniform_bspline_basis


@claim("BB83:E7", section="3", label="E7", uses=["E7"], title="uniform cubic B-spline basis (test copy)")
def e7(ctx):
    entry = ctx.entry("E7")
    printed = {name: entry.expr(name) for name in SEGMENT_NAMES.values()}
    derived = {SEGMENT_NAMES[r]: b for r, b in uniform_bspline_basis().items()}
    return compare_forms(printed, derived, domains=ctx.domains(), method="test", what="E7")
'''

TINY_FIGURE = '''"""A figure whose drawing fails when TINY_FIGURE_FAIL is set (simulated crash mid-report)."""
import os
from betaverify.report.figures import figure


@figure("tiny-figure", paper="BB83", section="3", caption="a test figure")
def draw():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if os.environ.get("TINY_FIGURE_FAIL"):
        raise RuntimeError("figure drawing crashed")
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    return fig
'''


@pytest.fixture
def tiny_root(tmp_path) -> Path:
    """A project with a copy of papers/, one fast claim and one figure."""
    root = tmp_path / "tiny"
    shutil.copytree(ROOT / "papers", root / "papers")
    (root / "derivations").mkdir()
    (root / "derivations" / "tiny_e7.py").write_text(TINY_CLAIM)
    (root / "experiments").mkdir()
    (root / "experiments" / "figures_tiny.py").write_text(TINY_FIGURE)
    return root


@pytest.fixture
def previous_reports(tiny_root, capsys) -> tuple[Path, dict[str, bytes]]:
    """Reports generated once into tiny/reports, and their bytes."""
    out = tiny_root / "reports"
    code, stdout, err = run(capsys, "--root", tiny_root, "report", "--out", out)
    assert code == 0, err
    files = snapshot(out)
    assert {"index.md", "BB83.md", "claims.json", "figures/tiny-figure.png"} <= set(files)
    return out, files


def test_report_out_under_a_file_exits_2_and_creates_nothing(capsys, tiny_root):
    blocker = tiny_root / "afile"
    blocker.write_text("keep")
    code, _, err = run(capsys, "--root", tiny_root, "report", "--out", blocker / "reports")
    assert_one_line_error(code, err, "cannot write the reports to")
    assert "Not a directory" in err
    assert blocker.read_text() == "keep"


def test_report_out_under_a_file_is_refused_before_the_checks(capsys, tiny_root, monkeypatch):
    import betaverify.cli as cli_module

    def no_checks(*args, **kwargs):
        raise AssertionError("the claims were checked before the destination")

    monkeypatch.setattr(cli_module, "_run", no_checks)
    blocker = tiny_root / "afile"
    blocker.write_text("keep")
    code, _, err = run(capsys, "--root", tiny_root, "report", "--out", blocker / "sub" / "reports")
    assert_one_line_error(code, err, f"Not a directory ({blocker} is a file)")


def test_report_into_unwritable_folder_leaves_previous_reports(capsys, previous_reports, monkeypatch):
    out, before = previous_reports

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", denied)
    code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
    assert_one_line_error(code, err, "cannot write the reports to")
    assert snapshot(out) == before


def test_writer_failing_midway_leaves_previous_reports_byte_identical(capsys, previous_reports, monkeypatch):
    out, before = previous_reports
    real_fsync, calls = os.fsync, []

    def fsync(fd):
        calls.append(fd)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
    assert_one_line_error(code, err, "cannot write the reports to")
    assert "No space left on device" in err
    assert snapshot(out) == before, "old reports changed or temporary files left behind"


def test_rename_failing_midway_rolls_back_to_previous_reports(capsys, previous_reports, monkeypatch):
    """Even when the failure hits while the new files are being moved into place
    (after some were already replaced), the old set is restored."""
    out, before = previous_reports
    (out / "index.md").write_text("an older index\n")  # make the regenerated index differ
    before = snapshot(out)
    real_replace, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(errno.EIO, "Input/output error")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
    assert_one_line_error(code, err, "Input/output error")
    assert snapshot(out) == before


def test_figure_crashing_midway_leaves_previous_reports(capsys, previous_reports, monkeypatch):
    out, before = previous_reports
    monkeypatch.setenv("TINY_FIGURE_FAIL", "1")
    code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
    assert_one_line_error(code, err, "RuntimeError: figure drawing crashed", expected_code=1)
    assert snapshot(out) == before


def test_report_in_two_workers_writes_the_same_files(capsys, previous_reports, tmp_path, monkeypatch):
    """report --jobs 2 (betaverify.report.parallel: the claim and the figure, of different
    modules, are two groups) writes byte for byte what report writes; and a figure that
    crashes in a worker is the same one-line error, the previous reports kept."""
    out, before = previous_reports
    again = tmp_path / "again"
    code, _, err = run(capsys, "--root", out.parent, "report", "--jobs", "2", "--out", again)
    assert code == 0, err
    assert snapshot(again) == before
    monkeypatch.setenv("TINY_FIGURE_FAIL", "1")  # read by the spawned workers
    code, _, err = run(capsys, "--root", out.parent, "report", "--jobs", "2", "--out", out)
    assert_one_line_error(code, err, "RuntimeError: figure drawing crashed", expected_code=1)
    assert snapshot(out) == before


def test_report_groups_share_derivations():
    """A paper's claims go with the figures of experiments/figures_<paper>.py; other figures
    (the fit figures) are groups of their own; the largest group first."""
    from types import SimpleNamespace as Item

    from betaverify.report.parallel import groups

    claims = [Item(id="BB83:E1"), Item(id="BD85:x"), Item(id="BB83:E2")]
    figures = [Item(name="a", module="/x/experiments/figures_bb83.py"), Item(name="fit", module="/x/figures_fit.py"),
               Item(name="b", module="figures_bd85.py")]
    assert groups(claims, figures) == [(["BB83:E1", "BB83:E2"], ["a"]), (["BD85:x"], ["b"]), ([], ["fit"])]


def test_interrupt_while_writing_leaves_previous_reports(capsys, previous_reports, monkeypatch):
    out, before = previous_reports
    real_fsync, calls = os.fsync, []

    def fsync(fd):
        calls.append(fd)
        if len(calls) == 2:
            raise KeyboardInterrupt
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
    assert_one_line_error(code, err, "interrupted", expected_code=130)
    assert snapshot(out) == before


# ============================================================================ real subprocesses


# Sets a file size limit (as a full disk would stop a write: EFBIG instead of SIGXFSZ), then execs.
_LIMITED = ("import os, resource, signal, sys; signal.signal(signal.SIGXFSZ, signal.SIG_IGN); "
            "n = int(sys.argv[1]); resource.setrlimit(resource.RLIMIT_FSIZE, (n, n)); "
            "os.execv(sys.argv[2], sys.argv[2:])")


def _spawn(argv, *, cwd, file_size_limit=None, use_module=False) -> subprocess.Popen:
    """Start the real CLI (``.venv/bin/betaverify`` or ``python -m betaverify.cli``)."""
    env = dict(os.environ)
    env.pop("BETAVERIFY_DEBUG", None)
    exe = [sys.executable, "-m", "betaverify.cli"] if use_module else [str(VENV_BETAVERIFY)]
    if file_size_limit is not None:  # no preexec_fn: forking the (multithreaded, JAX-loaded) test process is unsafe
        exe = [sys.executable, "-c", _LIMITED, str(file_size_limit), *exe]
    return subprocess.Popen([*exe, *map(str, argv)], cwd=cwd, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _finish(proc: subprocess.Popen, timeout: float = 120) -> subprocess.CompletedProcess:
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError(f"{proc.args} did not finish within {timeout} s") from None
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def assert_subprocess_error(proc, message: str, expected_code: int = 2) -> None:
    assert_one_line_error(proc.returncode, proc.stderr, message, expected_code)


@pytest.mark.skipif(not VENV_BETAVERIFY.exists(), reason=".venv/bin/betaverify is not installed")
def test_real_processes_print_one_line_and_no_traceback(previous_reports, tmp_path):
    """The real executables (run in parallel to keep the suite fast): a binary
    transcription, an empty .npy, and writes that hit a file size limit (as on a full
    disk) for render and report."""
    out, before = previous_reports
    tiny = out.parent
    binary = tmp_path / "binary"
    shutil.copytree(tiny / "papers", binary)
    _part(binary, b"\x00\xff\xfe binary junk")
    empty = tmp_path / "v.npy"
    empty.write_bytes(b"")
    src = _good_source(tmp_path)
    cases = {
        "binary part file": (["--root", tiny, "--papers", binary, *FAST], {}, "not UTF-8 text", 2),
        "empty npy": (["render", empty, "--eps", "0.1", "--out", tmp_path / "o.csv"], dict(use_module=True),
                      "cannot read", 2),
        "render, disk full": (["render", src, "--eps", "1e-5", "--out", tmp_path / "c.csv"],
                              dict(file_size_limit=2000), "File too large", 2),
        "report, disk full": (["--root", tiny, "report", "--out", out],
                              dict(file_size_limit=max(len(b) for b in before.values()) // 2),
                              "cannot write the reports to", 2),
    }
    procs = {name: _spawn(argv, cwd=tmp_path, **kw) for name, (argv, kw, _, _) in cases.items()}
    for name, proc in procs.items():
        result = _finish(proc)
        _, _, message, code = cases[name]
        assert_subprocess_error(result, message, code)
        assert "Traceback" not in result.stdout, name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary", "tiny", "v.csv", "v.npy"], "partial output"
    assert snapshot(out) == before


@contextlib.contextmanager
def read_only_folder(path: Path):
    """Make ``path`` really unwritable for the test's duration: mode 0555 for a normal
    user; as root (who ignores modes) the immutable attribute (``chattr +i``)."""
    path.chmod(0o555)
    immutable = False
    try:
        if os.geteuid() == 0:
            chattr = shutil.which("chattr")
            if chattr is None or subprocess.run([chattr, "+i", str(path)], capture_output=True).returncode != 0:
                pytest.skip("running as root and this file system has no immutable attribute (chattr +i), "
                            "so a real read-only folder cannot be made; the simulated PermissionError tests cover it")
            immutable = True
        try:
            (path / ".probe").write_text("x")
        except OSError:
            pass
        else:
            (path / ".probe").unlink()
            pytest.skip(f"{path} is still writable after chmod/chattr")
        yield path
    finally:
        if immutable:
            subprocess.run([shutil.which("chattr"), "-i", str(path)], capture_output=True)
        path.chmod(0o755)


def test_report_and_render_into_a_really_read_only_folder(capsys, previous_reports):
    out, before = previous_reports
    src = _good_source(out.parent)
    with read_only_folder(out):
        code, _, err = run(capsys, "--root", out.parent, "report", "--out", out)
        assert_one_line_error(code, err, "cannot write the reports to")
        assert "Permission denied" in err or "Operation not permitted" in err
        code, _, err = run(capsys, "render", src, "--eps", "0.1", "--out", out / "c.csv")
        assert_one_line_error(code, err, f"cannot write {out / 'c.csv'}")
    assert snapshot(out) == before


# ============================================================================ fit


def test_fit_api_rejects_bad_input_before_solving():
    fit = pytest.importorskip("betaverify.fit.core", reason="betaverify.fit.core (fit_shape) is not written yet")
    from betaverify.numeric import UniformBetaSpline

    t = np.linspace(0.0, 2.0, 30)
    p = np.asarray(UniformBetaSpline(VERTS, 1.0, 0.0)(t))
    cases = [
        (dict(vertices=VERTS[:3]), "at least 4 control vertices; got 3"),
        (dict(vertices=VERTS[:, :1]), "samples have dimension 2 but the vertices have dimension 1"),
        (dict(vertices=3), "an open curve needs at least 4 control vertices; got 3"),
        (dict(vertices=200), "30 samples cannot determine 200 control vertices"),
        (dict(samples=np.full_like(p, 1e120)), "magnitude 1e\\+120; at most 1e\\+100"),
        (dict(vertices=VERTS.ravel()), r"vertices must have shape \(n, d\)"),
        (dict(samples=np.where(p > 1.5, np.nan, p)), "samples must be finite"),
        (dict(samples=np.where(p > 1.5, np.inf, p)), "samples must be finite"),
        (dict(samples=p[:, 0]), r"samples must have shape \(N, d\)"),
        (dict(samples=p[:0]), "samples is empty"),
        (dict(samples=np.c_[p, p[:, :1]]), "samples have dimension 3 but the vertices have dimension 2"),
        (dict(params=t[:-1]), "params has 29 values for 30 samples"),
        (dict(params=t + 0.5), r"params must lie in \[0, 2\]"),
        (dict(params=np.where(t > 1, np.nan, t)), "params must be finite"),
        (dict(weights=np.zeros(30)), "weights must be > 0"),
        (dict(weights=np.ones(3)), "weights has 3 values for 30 samples"),
        (dict(options=fit.FitOptions(mode="bogus")), "unknown mode 'bogus'"),
        (dict(options=fit.FitOptions(smooth=float("nan"))), "smooth must be finite"),
        (dict(options=fit.FitOptions(alpha1_init=0.0)), "alpha1_init and alpha2_init must be finite and > 0"),
        (dict(samples=p[:2], params=t[:2]), "underdetermined"),
        (dict(samples=np.zeros((30, 2)), params=None), "all samples coincide"),
        # NumPy would read these as numbers: "0" as 0.0, True as 1.0, and 2.5 steps as 2
        (dict(params=[str(x) for x in t]), "params must be numeric; got dtype <U"),
        (dict(samples=p > 1.0), "samples must be numeric; got booleans"),
        (dict(options=fit.FitOptions(max_steps=2.5)), "max_steps must be an integer >= 1; got 2.5"),
        (dict(options=fit.FitOptions(max_rounds=0)), "max_rounds must be an integer >= 1; got 0"),
    ]
    for override, message in cases:
        args = dict(vertices=VERTS, samples=p, params=t) | override
        with pytest.raises(ValueError, match=message) as info:
            fit.fit_shape(args.pop("vertices"), args.pop("samples"), args.pop("params"), **args)
        assert isinstance(info.value, fit.FitError) and "\n" not in str(info.value), override


def test_fit_rejects_complex_samples():
    fit = pytest.importorskip("betaverify.fit.core", reason="betaverify.fit.core is not written yet")
    t = np.linspace(0.0, 2.0, 30)
    samples = np.c_[t, np.sin(t)] + 0.1j
    # the wrong-length weights stop the call before any solve (they are checked after the samples)
    with pytest.raises(ValueError, match="real"):
        fit.fit_shape(VERTS, samples, t, weights=np.ones(3))


def test_fit_rejects_infinite_initial_alpha():
    fit = pytest.importorskip("betaverify.fit.core", reason="betaverify.fit.core is not written yet")
    t = np.linspace(0.0, 2.0, 30)
    # options are validated before the arrays, so the bad weights only stop a call that got past them
    with pytest.raises(ValueError, match="alpha1_init"):
        fit.fit_shape(VERTS, np.c_[t, t], t, weights=np.ones(3), options=fit.FitOptions(alpha1_init=float("inf")))


FIT_FILE_CASES = [
    pytest.param("s.csv", b"", "no data rows", id="empty csv"),
    pytest.param("s.csv", b"x,y\n", "no data rows", id="csv header only"),
    pytest.param("s.csv", b"\xff\xfe\x00\x01", "not a text CSV file", id="binary csv"),
    pytest.param("s.csv", b"0,0\x00\n1,1\n", "not a text CSV file", id="csv with NUL"),
    pytest.param("s.csv", b"0,0\n1,1,1\n", "rows have different numbers of columns", id="ragged csv"),
    pytest.param("s.csv", b"0,0\n1,nan\n", "is not finite", id="csv NaN"),
    pytest.param("s.csv", b"0,0\n1,-inf\n", "is not finite", id="csv -inf"),
    pytest.param("s.csv", b"0,0\n1;1\n", "mixed separators", id="csv mixing commas and semicolons"),
    pytest.param("s.npy", _npy_bytes(np.zeros((4, 0))), "non-empty", id="npy with no columns"),
    pytest.param("s.json", b"", "malformed JSON", id="empty json"),
    pytest.param("s.json", b"[[0, 0], [1, ", "malformed JSON", id="truncated json"),
    pytest.param("s.json", b"{}", "none of the keys", id="json object without points"),
    pytest.param("s.json", b"[[0, 0], [1, true]]", "not a number", id="json boolean"),
    pytest.param("s.json", b"[[0, 0], [1, NaN]]", "not finite", id="json NaN"),
    pytest.param("s.json", b"[[0, 0], [1]]", "rows have different lengths", id="ragged json"),
    pytest.param("s.json", b"[0, 1, 2]", "shape (N, d)", id="json flat list"),
    pytest.param("s.npy", b"", "not a valid .npy file", id="empty npy"),
    pytest.param("s.npy", b"junk", "not a valid .npy file", id="binary npy"),
    pytest.param("s.npy", _GOOD_NPY[:-3], "not a valid .npy file", id="truncated npy"),
    pytest.param("s.npy", _npy_bytes(np.zeros((4, 2), dtype=complex)), "numeric array of reals, got dtype complex128", id="complex npy"),
    pytest.param("s.npy", _npy_bytes(np.array([[0, np.inf], [1, 1.0]])), "not finite", id="npy inf"),
    pytest.param("s.npy", _npy_bytes(np.zeros((4, 2, 2))), "at most 2 dimensions, got shape (4, 2, 2)", id="npy 3-d"),
    pytest.param("s.xyz", b"0,0\n", "unknown format .xyz", id="unknown suffix"),
    pytest.param("s.json", b"[" * 100_000 + b"]" * 100_000, "nested too deeply", id="json nested 100000 deep"),
    pytest.param("s.json", b"[[0, 1], [1, " + b"9" * 400 + b"]]", "too large for a float", id="json integer too large for a float"),
]


@pytest.mark.parametrize("name, content, message", FIT_FILE_CASES)
def test_fit_loaders_reject_bad_files_with_a_one_line_fit_error(tmp_path, name, content, message):
    io_module = pytest.importorskip("betaverify.fit.io", reason="betaverify.fit.io (the fit loaders) is not written yet")
    from betaverify.fit.core import FitError

    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(FitError) as info:
        io_module.load_points(path, what="samples")
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text, text


def test_fit_params_loader_rejects_bad_shapes_and_counts(tmp_path):
    io_module = pytest.importorskip("betaverify.fit.io", reason="betaverify.fit.io (the fit loaders) is not written yet")
    from betaverify.fit.core import FitError

    path = tmp_path / "t.csv"
    path.write_text("0\n0.5\n1\n")
    assert io_module.load_params(path, 3).shape == (3,)
    with pytest.raises(FitError, match="3 params for 4 samples"):
        io_module.load_params(path, 4)
    path.write_text("0,1\n0.5,1\n")
    with pytest.raises(FitError, match="one number per sample"):
        io_module.load_params(path)


def _fit_command_or_skip():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    if "fit" not in sub.choices:
        pytest.skip("the `betaverify fit` sub-command is not wired into betaverify/cli.py yet "
                    "(betaverify/fit/command.py has add_parser/run, but build_parser does not call it)")
    return sub.choices["fit"]


@pytest.mark.parametrize("name, content, message", [
    pytest.param("s.csv", b"", "no data rows", id="empty samples csv"),
    pytest.param("s.json", b"[[0, 0], [1, ", "malformed JSON", id="truncated samples json"),
    pytest.param("s.npy", b"junk", "not a valid .npy file", id="binary samples npy"),
    pytest.param("s.csv", b"0,0\n1,nan\n2,0\n3,1\n", "not finite", id="NaN sample"),
])
def test_fit_command_bad_sample_files_exit_2(capsys, tmp_path, name, content, message):
    _fit_command_or_skip()
    vertices = tmp_path / "v.csv"
    vertices.write_text(GOOD_CSV)
    samples = tmp_path / name
    samples.write_bytes(content)
    code, _, err = run(capsys, "fit", samples, "--vertices", vertices)
    assert_one_line_error(code, err, message)


@pytest.mark.parametrize("option, name, message", [
    pytest.param("--out", "missing/fit.json", "cannot write {path}: No such file or directory", id="out in a missing folder"),
    pytest.param("--out", "afile/fit.json", "cannot write {path}: Not a directory", id="out under a file"),
    pytest.param("--out", "folder.json", "cannot write {path}: Is a directory", id="out is a folder"),
    pytest.param("--plot", "fit.txt", "--plot {path}: the file is written as .png, not '.txt'", id="plot not png"),
    pytest.param("--out", "fit", "--out {path}: the file is written as .json, not 'no suffix'", id="out without suffix"),
])
def test_fit_destinations_are_checked_before_the_fit(capsys, tmp_path, monkeypatch, option, name, message):
    import betaverify.fit.core as core

    def no_fit(*args, **kwargs):
        raise AssertionError("the fit ran before its destination was checked")

    monkeypatch.setattr(core, "fit_shape", no_fit)
    (tmp_path / "afile").write_text("keep")
    (tmp_path / "folder.json").mkdir()
    vertices = tmp_path / "v.csv"
    vertices.write_text(GOOD_CSV)
    path = tmp_path / name
    code, _, err = run(capsys, "fit", vertices, "--vertices", vertices, option, path)
    assert_one_line_error(code, err, message.format(path=path))
    assert (tmp_path / "afile").read_text() == "keep" and not (tmp_path / "missing").exists()


def test_fit_write_failure_exits_2_naming_the_file(capsys, tmp_path, monkeypatch):
    """A write that fails after the fit (disk full) is a one-line error naming the file; the
    fit itself is replaced by a finished result, as only writing is under test."""
    import errno
    import types

    import numpy as np

    import betaverify.fit.core as core
    import betaverify.fit.io as fit_io

    result = types.SimpleNamespace(
        converged=True, status="successful", rms=0.0, max_residual=0.0, iterations=1, standard_errors=None,
        standard_error_note="", alpha1=np.ones(3), alpha2=np.zeros(3), at_bound=(), options=types.SimpleNamespace(mode="continuous"),
        to_json=lambda: {"alpha1": [1.0, 1.0, 1.0]},
    )
    monkeypatch.setattr(core, "fit_shape", lambda *args, **kwargs: result)

    def full_disk(path, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(fit_io, "write_atomic", full_disk)
    vertices = tmp_path / "v.csv"
    vertices.write_text(GOOD_CSV)
    out = tmp_path / "fit.json"
    code, _, err = run(capsys, "fit", vertices, "--vertices", vertices, "--out", out)
    assert_one_line_error(code, err, f"cannot write {out}: No space left on device")
    assert not out.exists()


def test_chord_length_parameters_validate_their_input():
    from betaverify.fit import FitError, chord_length_parameters

    good = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])
    np.testing.assert_allclose(chord_length_parameters(good, 3), [0.0, 2.5, 3.0])
    for samples, count, message in [
        (np.array([["0", "0"], ["1", "1"]]), 2, "samples must be numeric"),
        (good[:, 0], 2, r"samples must have shape \(N, d\)"),
        (good, 0, "num_segments must be an integer >= 1; got 0"),
        (good, 2.5, "num_segments must be an integer >= 1; got 2.5"),
    ]:
        with pytest.raises(FitError, match=message):
            chord_length_parameters(samples, count)


def _group_members(pgid: int) -> list[int]:
    """The live processes of process group ``pgid`` (from /proc)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            members.append(int(stat.parent.name))
    return members


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads process groups from /proc")
def test_ctrl_c_of_a_jobs_run_stops_its_workers_at_once():
    """Ctrl-C of `check --jobs 2` (the whole process group, as a terminal sends it) ends the
    run within seconds with the one line and exit 130, and leaves no worker behind: the
    workers ignore SIGINT and leave with their parent, and the pool is terminated rather than
    drained (before, the parent waited for every queued claim). No warning of leaked semaphores."""
    env = dict(os.environ)
    env.pop("BETAVERIFY_DEBUG", None)
    proc = subprocess.Popen([str(VENV_BETAVERIFY), "check", "--jobs", "2", "--only", "BB83:*"], cwd=ROOT, env=env,
                            text=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    first = proc.stderr.readline()  # the first progress line: the workers are checking
    assert first.startswith("betaverify: claims "), first
    os.killpg(proc.pid, signal.SIGINT)
    done = _finish(proc, timeout=20)
    assert_one_line_error(done.returncode, first + done.stderr, "interrupted", expected_code=130)
    deadline = time.monotonic() + 5
    while _group_members(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _group_members(proc.pid) == []
