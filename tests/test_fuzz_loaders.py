"""Fuzzing the loaders of untrusted input (issue 8, "soundness").

* The restricted formula parser (:mod:`betaverify.claims.expr`) on random text: it
  either parses or raises ``ExprError``, within a time limit, never evaluates
  anything outside its whitelist (no ``eval``/``exec``/``sympify`` of text, no
  function but ``sqrt``/``abs``, no name outside the scope), and parses the
  formulas it accepts to their exact value.
* The TOML transcription loader on random text/bytes and random TOML structures
  written as a part file into a copy of ``papers/``: a ``Transcription`` or a
  ``TranscriptionError``, nothing else.
* The ``render`` vertex loaders on random bytes and random arrays (.csv/.json/.npy):
  an array or a one-line ``ValueError``; the CLI on them exits 0 or 2 with one
  line on stderr.

Example counts are small (about 200 for the parser, 50 for files) so the file runs
in well under a minute; set ``BETAVERIFY_FUZZ_SCALE=20`` for a longer campaign.
"""

from __future__ import annotations

import builtins
import contextlib
import io
import json
import math
import os
import shutil
import signal
import tempfile
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from betaverify.cli import main
from betaverify.claims.expr import FUNCTIONS, ExprError, parse_assignment, parse_expr, parse_name
from betaverify.claims.transcription import Transcription, TranscriptionError, load_paper
from betaverify.render.command import load_vertices

from .conftest import ROOT

SCALE = float(os.environ.get("BETAVERIFY_FUZZ_SCALE", "1"))


def examples(n: int) -> int:
    return max(1, int(n * SCALE))


# Derandomized by default so a CI run is reproducible; a scaled-up campaign explores afresh.
DERANDOMIZE = SCALE == 1
PARSER = settings(max_examples=examples(200), deadline=None, derandomize=DERANDOMIZE,
                  suppress_health_check=[HealthCheck.too_slow])
FILES = settings(max_examples=examples(50), deadline=None, derandomize=DERANDOMIZE,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

#: Wall-clock limit for one parse or one file load; a hang fails the test.
TIME_LIMIT = 5


class Hang(Exception):
    pass


@contextlib.contextmanager
def time_limit(seconds: int = TIME_LIMIT):
    def alarm(signum, frame):
        raise Hang(f"did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@contextlib.contextmanager
def no_evaluation_of_text():
    """Fail if anything hands a string to ``eval``/``exec``/``compile``/``sympify``."""

    def guard(name, real):
        def wrapped(*args, **kwargs):
            if args and isinstance(args[0], str):
                raise AssertionError(f"{name} was called on text {args[0][:60]!r}")
            return real(*args, **kwargs)
        return wrapped

    with contextlib.ExitStack() as stack:
        for name in ("eval", "exec", "compile"):
            stack.enter_context(mock.patch.object(builtins, name, guard(name, getattr(builtins, name))))
        stack.enter_context(mock.patch.object(sympy, "sympify", guard("sympify", sympy.sympify)))
        stack.enter_context(mock.patch.object(sympy, "parse_expr", guard("parse_expr", sympy.parse_expr), create=True))
        yield


# ============================================================================ the formula parser

SYMBOLS = {name: sympy.Symbol(name) for name in ("u", "beta1", "beta2", "c[-2,0]", "V[1,2]")}
ALLOWED_FUNCTIONS = {sympy.Abs}  # sqrt is a Pow

TOKENS = [
    "u", "beta1", "beta2", "c[-2,0]", "c[-2, 0]", "V[1,2]", "V[", "]", "[", ",", "sqrt", "abs", "(", ")",
    "+", "-", "*", "/", "^", "**", ":=", "=", "0", "1", "2", "3", "7", "9", "10", "0.5", ".25", "1e3", "1e-3",
    "1e999", "1E400", "e", ".", " ", "\t", "\n", "x", "beta3", "delta", "exp", "sin", "__import__", "'os'",
    ".system", "u.func", "lambda", ":", "'", '"', "__class__", "#", "\\", "\x00", "٣", "²", "½", "∞", "NaN",
    "inf", "oo", "zoo", "I", "pi", "E", "True", "None", "99999999999999999999",
]

formula_like = st.lists(st.sampled_from(TOKENS), max_size=40).map("".join)
any_text = st.text(max_size=60)
nested = st.builds(lambda k, inner, op: op[0] * k + inner + op[1] * k,
                   st.integers(0, 400), st.sampled_from(["u", "2", "-u"]),
                   st.sampled_from([("(", ")"), ("-(", ")"), ("sqrt(", ")"), ("2^", ""), ("- ", ""), ("2^(", ")")]))


def _check_parsed(value, scope) -> None:
    assert isinstance(value, sympy.Basic), type(value)
    assert value.free_symbols <= set(scope.values()), value.free_symbols
    functions = {type(f) for f in value.atoms(sympy.Function)}
    assert functions <= ALLOWED_FUNCTIONS, functions
    assert not value.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo), value
    assert not value.atoms(sympy.Float), value  # numbers are read as exact rationals


def _parse_or_reject(text: str, scope=SYMBOLS):
    with time_limit(), no_evaluation_of_text():
        try:
            value = parse_expr(text, scope)
        except ExprError as exc:
            assert "\n" not in str(exc), str(exc)
            return None
    _check_parsed(value, scope)
    return value


@PARSER
@given(st.one_of(formula_like, any_text, nested))
def test_parser_either_parses_or_raises_expr_error(text):
    _parse_or_reject(text)


@settings(max_examples=examples(100), deadline=None, derandomize=DERANDOMIZE)
@given(st.one_of(formula_like, any_text))
def test_assignment_and_name_parsers_either_parse_or_raise_expr_error(text):
    with time_limit(), no_evaluation_of_text():
        for parse in (lambda t: parse_assignment(t, SYMBOLS), parse_name, lambda t: parse_assignment("y := " + t, SYMBOLS)):
            try:
                result = parse(text)
            except ExprError:
                continue
            if isinstance(result, tuple):
                _check_parsed(result[1], SYMBOLS)
            else:
                assert isinstance(result, str)


def test_parser_never_evaluates_outside_its_whitelist():
    hostile = [
        "__import__('os').system('touch /tmp/pwned')", "u.__class__", "u.func", "(1).__class__", "exp(u)",
        "sympify('u')", "eval('1')", "open('x')", "getattr(u, 'func')", "u(1)", "beta1(u)", "sqrt.x", "Symbol('z')",
        "lambda: 1", "[1, 2]", "{1: 2}", "u if u else u", "1; u", "u[0]", "f'{u}'", "S(1)/2", "Rational(1, 2)",
    ]
    for text in hostile:
        with pytest.raises(ExprError):
            _parse_or_reject_strict(text)
    assert set(FUNCTIONS) == {"sqrt", "abs"}


def _parse_or_reject_strict(text):
    with time_limit(), no_evaluation_of_text():
        return parse_expr(text, SYMBOLS)


@pytest.mark.parametrize("text", [
    "9^9^9", "2^2^2^2^2^2", "(10^1000)^1000", "1e999999999", "1" * 5000, "u[" + "1" * 5000 + "]",
    "sqrt(" + "*".join(["10^1000"] * 3) + "+1)", "(10^300+7)^(3/2)", "(u*10^1000)^12", "u^(10^9)",
    "(" * 5000 + "u" + ")" * 5000, "-" * 9000 + "u", "2^" * 3000 + "2", "u" + "+u" * 4900, "u" + "*u" * 4900,
    "u" * 100_000,
])
def test_pathological_formulas_terminate_quickly(text):
    """Every one of these used to hang or raise RecursionError/ValueError/TypeError."""
    _parse_or_reject(text)


def test_zero_to_a_negative_power_is_a_division_by_zero():
    for text in ("0^-1", "(1-1)^-1", "0^(-1/2)", "(u-u)^-2"):
        with pytest.raises(ExprError, match="division by zero"):
            parse_expr(text, SYMBOLS)
    assert parse_expr("0^0", SYMBOLS) == 1  # SymPy's convention; finite


@st.composite
def formula_and_value(draw, depth=0):
    """A random formula of the grammar and its value built directly in SymPy."""
    if depth >= 4 or draw(st.booleans()):
        kind = draw(st.sampled_from(["int", "dec", "name"]))
        if kind == "int":
            n = draw(st.integers(0, 50))
            return str(n), sympy.Integer(n)
        if kind == "dec":
            whole, frac = draw(st.integers(0, 99)), draw(st.integers(0, 999))
            return f"{whole}.{frac:03d}", sympy.Rational(whole * 1000 + frac, 1000)
        name = draw(st.sampled_from(sorted(SYMBOLS)))
        return name, SYMBOLS[name]
    op = draw(st.sampled_from(["+", "-", "*", "/", "^", "neg", "paren", "sqrt", "abs"]))
    a_text, a = draw(formula_and_value(depth + 1))
    if op in ("neg", "paren", "sqrt", "abs"):
        return {"neg": (f"-({a_text})", -a), "paren": (f"({a_text})", a),
                "sqrt": (f"sqrt({a_text})", sympy.sqrt(a)), "abs": (f"abs({a_text})", sympy.Abs(a))}[op]
    if op == "^":
        k = draw(st.integers(0, 4))
        assume(not (a == 0 and k < 0))
        return f"({a_text})^{k}", a**k
    b_text, b = draw(formula_and_value(depth + 1))
    if op == "/":
        assume(b != 0)
    value = {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b != 0 else None}[op]
    return f"({a_text}) {op} ({b_text})", value


@settings(max_examples=examples(150), deadline=None, derandomize=DERANDOMIZE, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(formula_and_value())
def test_accepted_formulas_have_their_exact_value(pair):
    text, expected = pair
    value = _parse_or_reject(text)
    assert value is not None, f"{text!r} was rejected"
    assert sympy.simplify(value - expected) == 0, (text, value, expected)


# ============================================================================ TOML transcription loader


@pytest.fixture(scope="module")
def papers_template(tmp_path_factory) -> Path:
    target = tmp_path_factory.mktemp("fuzz") / "papers"
    shutil.copytree(ROOT / "papers", target)
    load_paper(target, "BB83")  # warm SymPy's caches once
    return target


def _load_with_part(papers: Path, content: bytes):
    part = papers / "bb83.zz_fuzz.toml"
    part.write_bytes(content)
    try:
        with time_limit(), no_evaluation_of_text():
            try:
                return load_paper(papers, "BB83")
            except TranscriptionError as exc:
                assert "\n" not in str(exc).strip() or "malformed TOML" in str(exc), str(exc)
                return exc
    finally:
        part.unlink()


def _toml_key(draw_text: str) -> str:
    return json.dumps(draw_text)  # a quoted TOML key (basic strings are JSON-compatible)


formula_strings = st.one_of(formula_like, any_text, st.sampled_from(["u", "2*beta1", "1/delta", "beta1^3"]))
toml_scalars = st.one_of(
    formula_strings, st.integers(-10, 10), st.booleans(), st.floats(allow_nan=False, allow_infinity=False),
)
toml_values = st.recursive(toml_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(st.sampled_from(["a", "b", "inputs", "body", "x y"]), inner, max_size=3)),
    max_leaves=8)


def _toml(value) -> str:
    """A value as inline TOML (JSON strings are valid TOML basic strings but for a few escapes)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if math.isfinite(value) else "0"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml(v)}" for k, v in value.items()) + "}"


ENTRY_KEYS = ["section", "label", "what", "note", "where", "exprs", "matrices", "numbers", "given", "counts",
              "equations", "procedures", "bogus"]


@st.composite
def toml_documents(draw) -> str:
    lines = []
    if draw(st.booleans()):
        lines.append("[symbols]")
        for name in draw(st.lists(st.sampled_from(["u", "q", "z1", "c[1]", "2x", "V[1, 2]", "beta1"]), max_size=3,
                                  unique=True)):
            lines.append(f"{json.dumps(name)} = {_toml(draw(st.one_of(st.sampled_from(['real', 'positive', 'natural', 'complex']), toml_scalars)))}")
    for key in draw(st.lists(st.sampled_from(["X", "Y", "E7", "a b"]), max_size=2, unique=True)):
        lines.append(f"[entry.{json.dumps(key)}]")
        fields = {"section": "'3'", "label": "'L'", "what": "'w'"}
        for field in draw(st.lists(st.sampled_from(ENTRY_KEYS), max_size=4, unique=True)):
            fields[field] = _toml(draw(st.one_of(
                toml_values, st.dictionaries(st.sampled_from(["a", "b", "delta"]), formula_strings, max_size=2),
                st.dictionaries(st.sampled_from(["M"]), st.lists(st.lists(formula_strings, max_size=2), max_size=2)),
                st.dictionaries(st.sampled_from(["p"]), st.fixed_dictionaries(
                    {"inputs": st.lists(st.sampled_from(["u", "beta1", "q"]), max_size=2),
                     "body": st.lists(st.one_of(formula_strings, formula_strings.map(lambda t: "y := " + t)), max_size=3)})),
            )))
        lines += [f"{k} = {v}" for k, v in fields.items()]
    if draw(st.booleans()):
        lines.insert(draw(st.integers(0, len(lines))), draw(st.sampled_from(["[paper]", "[other]", "x = 1", "entry = 3", ""])))
    return "\n".join(lines) + "\n"


@FILES
@given(st.one_of(st.binary(max_size=200), any_text.map(str.encode), formula_like.map(str.encode)))
def test_transcription_loader_on_random_bytes(papers_template, content):
    result = _load_with_part(papers_template, content)
    assert isinstance(result, (Transcription, TranscriptionError)), type(result)


@FILES
@given(toml_documents())
def test_transcription_loader_on_random_toml_structures(papers_template, document):
    result = _load_with_part(papers_template, document.encode("utf-8", "surrogatepass"))
    assert isinstance(result, (Transcription, TranscriptionError)), type(result)
    if isinstance(result, Transcription):  # what loaded is usable: every printed formula is a SymPy expression
        for entry in result:
            for table in (entry.exprs, entry.given, entry.counts, entry.equations, entry.where):
                for value in table.values():
                    _check_parsed(value, {**result.symbols, **{k: sympy.Symbol(k) for k in entry.where}})


# ============================================================================ render vertex loaders


def _load(path: Path, surface: bool = False):
    with time_limit():
        try:
            return load_vertices(path, surface)
        except ValueError as exc:
            message = str(exc)
            assert message and "\n" not in message, message
            return exc


def _render_cli(capsys, path: Path, out: Path, surface: bool) -> None:
    argv = ["render", str(path), "--eps", "1000", "--max-depth", "3", "--out", str(out)]
    if surface:
        argv.insert(2, "--surface")
    with time_limit(20):
        code = main(argv)
    _, err = capsys.readouterr()
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err
    if code == 2:
        assert len(err.splitlines()) == 1 and err.startswith("betaverify: error: "), err
    else:
        assert err == "" and out.is_file()
        out.unlink()


@FILES
@given(suffix=st.sampled_from([".csv", ".json", ".npy"]),
       content=st.one_of(st.binary(max_size=300), any_text.map(str.encode), formula_like.map(str.encode)),
       surface=st.booleans())
def test_render_loader_on_random_bytes(capsys, suffix, content, surface):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"v{suffix}"
        path.write_bytes(content)
        result = _load(path, surface)
        assert isinstance(result, (np.ndarray, ValueError)), type(result)
        _render_cli(capsys, path, Path(tmp) / ("o.obj" if surface else "o.csv"), surface)


numeric_dtypes = st.one_of(hnp.floating_dtypes(), hnp.integer_dtypes(), hnp.unsigned_integer_dtypes(),
                           hnp.boolean_dtypes(), hnp.complex_number_dtypes(), st.just(np.dtype("U3")))
arrays = hnp.arrays(dtype=numeric_dtypes, shape=hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=6))


def _csv_text(array: np.ndarray) -> bytes:
    if array.size == 0:
        return b""
    a = np.atleast_2d(array) if array.ndim < 2 else array.reshape(array.shape[0], -1)
    return "\n".join(",".join(str(x) for x in row) for row in a.tolist()).encode()


def _write_array(path: Path, array: np.ndarray) -> Path:
    """``array`` written in the format of ``path``'s suffix (complex JSON as a string, which must be rejected)."""
    if path.suffix == ".npy":
        buf = io.BytesIO()
        np.save(buf, array, allow_pickle=False)
        path.write_bytes(buf.getvalue())
    elif path.suffix == ".json":
        data = array.tolist()
        path.write_text(json.dumps(data if array.dtype.kind != "c" else str(data)))
    else:
        path.write_bytes(_csv_text(array))
    return path


@FILES
@given(array=arrays, suffix=st.sampled_from([".npy", ".json", ".csv"]), surface=st.booleans())
def test_render_loader_on_random_arrays(capsys, array, suffix, surface):
    with tempfile.TemporaryDirectory() as tmp:
        path = _write_array(Path(tmp) / f"v{suffix}", array)
        result = _load(path, surface)
        if isinstance(result, np.ndarray):
            assert result.dtype == np.float64 and np.isfinite(result).all()
            if suffix == ".npy":  # what loads is the data, not something else
                assert np.array_equal(result, array.astype(np.float64))
        _render_cli(capsys, path, Path(tmp) / ("o.obj" if surface else "o.csv"), surface)


def _json_containers(inner):
    return st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.sampled_from(["vertices", "x"]), inner, max_size=2))


@FILES
@given(st.recursive(st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=4)),
                    _json_containers, max_leaves=30))
def test_render_json_loader_on_random_json(capsys, value):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "v.json"
        path.write_text(json.dumps(value))
        result = _load(path)
        if not isinstance(result, ValueError):  # what loads is the file's plain numbers (no bool/None/str)
            data = value["vertices"] if isinstance(value, dict) else value
            assert result.dtype == np.float64 and np.isfinite(result).all()
            leaves, stack = [], [data]
            while stack:
                item = stack.pop()
                if isinstance(item, list):
                    stack.extend(item)
                else:
                    leaves.append(item)
            assert all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in leaves), leaves
            assert np.array_equal(result, np.asarray(data, dtype=np.float64))
        _render_cli(capsys, path, Path(tmp) / "o.csv", False)


# ============================================================================ fit loaders


def _fit_io():
    return pytest.importorskip("betaverify.fit.io", reason="betaverify.fit.io (the fit loaders) is not written yet")


def _load_fit(path: Path):
    io_module = _fit_io()
    from betaverify.fit.core import FitError

    with time_limit():
        try:
            return io_module.load_points(path, what="samples")
        except FitError as exc:
            assert str(exc) and "\n" not in str(exc), str(exc)
            return exc


@FILES
@given(suffix=st.sampled_from([".csv", ".json", ".npy"]),
       content=st.one_of(st.binary(max_size=300), any_text.map(str.encode), formula_like.map(str.encode)))
def test_fit_loader_on_random_bytes(suffix, content):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"s{suffix}"
        path.write_bytes(content)
        result = _load_fit(path)
        if isinstance(result, np.ndarray):
            assert result.ndim == 2 and result.shape[1] >= 1 and np.isfinite(result).all()


@FILES
@given(array=arrays, suffix=st.sampled_from([".npy", ".json", ".csv"]))
def test_fit_loader_on_random_arrays(array, suffix):
    with tempfile.TemporaryDirectory() as tmp:
        path = _write_array(Path(tmp) / f"s{suffix}", array)
        result = _load_fit(path)
        if isinstance(result, np.ndarray):
            assert result.dtype == np.float64 and result.ndim == 2 and np.isfinite(result).all()
            if suffix == ".npy" and array.ndim == 2:  # what loads is the data, not something else
                assert np.array_equal(result, array.astype(np.float64))


@PARSER
@given(x=st.floats(allow_nan=False, allow_infinity=False),
       form=st.sampled_from(["{!r}", "{:.17g}", "{:e}", "{:.3E}", "{:f}", "{:+}"]))
def test_csv_cells_read_every_way_python_writes_a_float(x, form):
    """The CSV grammar (``betaverify.tables._NUMBER``) is stricter than ``float()``, but not
    stricter than what writers produce: ``repr`` (the render exporter's form), ``%g``, ``%e``
    and ``%f`` all read back to the value ``float()`` gives them."""
    from betaverify.tables import decimal

    text = form.format(x)
    assert decimal(text) == float(text)


@PARSER
@given(text=st.text(max_size=12))
def test_csv_cells_are_read_as_float_reads_them_or_rejected(text):
    """Whatever the grammar accepts, ``float()`` reads to the same value; what it rejects
    ``float()`` rejects too, or reads only through digit separators or non-ASCII digits."""
    from betaverify.tables import _number

    value = _number(text)
    try:
        expected = float(text)
    except ValueError:
        assert value is None, text
        return
    if value is None:
        assert "_" in text or not text.isascii() or text != text.strip(), text
    else:
        assert value == expected or (math.isnan(value) and math.isnan(expected)), text
