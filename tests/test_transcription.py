"""Loading papers/*.toml: validation errors name the file, the entry and the text."""

import pytest
import sympy

from betaverify.claims.transcription import PrintedNumber, TranscriptionError, load_paper

from .conftest import ROOT, replace_once

HEAD = '[paper]\nid = "BB83"\ntitle = "t"\n[symbols]\nu = "real"\n'


def write(tmp_path, text, name="bb83.toml"):
    (tmp_path / name).write_text(text)
    return tmp_path


def test_real_transcriptions_load():
    for paper in ("BB83", "BD85"):
        t = load_paper(ROOT / "papers", paper)
        assert t.entries, paper
        for entry in t:
            assert entry.section and entry.label and entry.what


def test_where_definitions_are_substituted_and_kept_for_display():
    t = load_paper(ROOT / "papers", "BB83")
    e17 = t.entry("E17")
    beta1, beta2, u = sympy.symbols("beta1 beta2 u")
    assert e17.expr("b1") == 2 * u**3 / (beta2 + 2 * beta1**3 + 4 * beta1**2 + 4 * beta1 + 2)
    assert r"\delta" in e17.latex("b1")


@pytest.mark.parametrize(
    "body, message",
    [
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nexprs.f = "u + w"\n', "entry 'E1', exprs.f: unknown symbol 'w'"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nexprs.f = "os.system(1)"\n', "entry 'E1', exprs.f"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nexprs.f = 3\n', "formulas are strings"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nnumbers.x = 0.25\n', "as strings"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nnumbers.x = "1/4"\n', "plain decimal digits"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nexpr.f = "u"\n', "unknown key(s) expr"),
        ('[entry.E1]\nlabel = "E1"\nwhat = "w"\n', "needs a non-empty string 'section'"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nequations.e = "u"\n', "one equation 'lhs = rhs'"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nmatrices.M = [["u"], ["u", "u"]]\n', "rows have different lengths"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nprocedures.p = { body = ["x = 1"] }\n', "procedures.p.body[0]"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nwhere.u = "1"\n', "shadows the declared symbol"),
        ('[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nflags.t = "2"\n', 'flags.t: a flag is "0" or "1", got \'2\''),
    ],
)
def test_malformed_entries_are_named(tmp_path, body, message):
    with pytest.raises(TranscriptionError) as info:
        load_paper(write(tmp_path, HEAD + body), "BB83")
    assert message in str(info.value)
    assert "bb83.toml" in str(info.value)


def test_unknown_domain_is_named(tmp_path):
    with pytest.raises(TranscriptionError, match="symbol 'u' has domain 'complex'"):
        load_paper(write(tmp_path, HEAD.replace('"real"', '"complex"')), "BB83")


def test_malformed_toml_empty_and_binary_files(tmp_path):
    with pytest.raises(TranscriptionError, match="malformed TOML"):
        load_paper(write(tmp_path, HEAD + "[entry.E1\n"), "BB83")
    with pytest.raises(TranscriptionError, match="needs a \\[paper\\] table"):
        load_paper(write(tmp_path, ""), "BB83")
    (tmp_path / "bb83.toml").write_bytes(b"\x89PNG\x00\xff\xfe")
    with pytest.raises(TranscriptionError, match="not UTF-8"):
        load_paper(tmp_path, "BB83")
    with pytest.raises(TranscriptionError, match="missing transcription"):
        load_paper(tmp_path / "nowhere", "BB83")


def test_part_files_add_entries_and_duplicates_are_errors(tmp_path):
    entry = '[entry.E1]\nsection = "1"\nlabel = "E1"\nwhat = "w"\nexprs.f = "u"\n'
    write(tmp_path, HEAD)
    write(tmp_path, '[symbols]\nv = "positive"\n' + entry.replace("u\"", "u*v\""), "bb83.part.toml")
    t = load_paper(tmp_path, "BB83")
    assert t.entry("E1").expr("f") == sympy.Symbol("u") * sympy.Symbol("v")
    assert t.domains["v"] == "positive"
    write(tmp_path, HEAD + entry)
    with pytest.raises(TranscriptionError, match="already transcribed"):
        load_paper(tmp_path, "BB83")


def test_flags_are_booleans(papers_copy):
    entry = load_paper(papers_copy, "BD85").entry("E29-E32")
    assert entry.flag("LV_transposed") is True and entry.flag("LU_transposed") is False


def test_procedures_run_exactly():
    text = HEAD.replace('u = "real"', 'b2 = "real"') + (
        '[entry.P]\nsection = "1"\nlabel = "p"\nwhat = "w"\n'
        'procedures.f = { inputs = ["b2"], body = ["g := 1/(b2 + 12)", "c[-2,0] := 2*g"] }\n'
    )
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        t = load_paper(write(Path(d), text), "BB83")
    out = t.entry("P").procedure("f").run({"b2": sympy.Integer(0)})
    assert out["c[-2,0]"] == sympy.Rational(1, 6)


def test_printed_number_keeps_digits():
    n = PrintedNumber.parse("-0.4224425847634948")
    assert n.significant_digits == 16 and n.decimals == 16
    assert n.value == sympy.Rational(-4224425847634948, 10**16)
    assert PrintedNumber.parse("3.846588867538818").significant_digits == 16


def test_mutated_copy_loads_with_new_value(papers_copy):
    replace_once(papers_copy / "bb83.toml", "(6*beta1)*u", "(5*beta1)*u")
    e17 = load_paper(papers_copy, "BB83").entry("E17")
    beta1, u = sympy.symbols("beta1 u")
    assert sympy.Poly(sympy.fraction(sympy.together(e17.expr("b0")))[0], u).coeff_monomial(u) == 5 * beta1
