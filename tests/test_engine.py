"""Claim model, registry, lock: the engine's own rules."""

import json

import pytest
import sympy

from betaverify.claims import Context, RegistryError, collect, run_claims
from betaverify.claims.lock import compare, lock_json
from betaverify.claims.model import Verdict, claim, erratum, holds, refuted, undecided
from betaverify.checks import compare_forms
from betaverify.symbolic import find_witness

from .conftest import ROOT


def test_outcomes_require_their_evidence():
    with pytest.raises(ValueError, match="correction and a witness"):
        erratum("m", "s", correction={}, witness={"x": "1"})
    with pytest.raises(ValueError, match="witness"):
        refuted("m", "s", witness={})
    with pytest.raises(ValueError, match="reason"):
        undecided("")
    with pytest.raises(ValueError, match="method"):
        holds("", "s")
    with pytest.raises(ValueError, match="one line"):
        holds("m", "two\nlines")
    with pytest.raises(ValueError, match="must look like"):
        claim("E17", section="4", label="E17", title="t")(lambda ctx: None)


def test_digest_is_stable_and_sensitive():
    a = holds("m", "s", evidence={"residual": "0"})
    assert a.digest == holds("m", "s", evidence={"residual": "0"}).digest
    assert a.digest != holds("m", "s", evidence={"residual": "1"}).digest


def test_compare_forms_decides_and_finds_exact_witness():
    u, b = sympy.symbols("u beta1")
    same = compare_forms({"f": (u + b) ** 2}, {"f": u**2 + 2 * u * b + b**2}, domains={}, method="m", what="F")
    assert same.verdict is Verdict.HOLDS
    wrong = compare_forms({"f": u**2 + b}, {"f": u**2 + 2 * b}, domains={"beta1": "positive"}, method="m", what="F")
    assert wrong.verdict is Verdict.ERRATUM
    assert dict(wrong.correction)["f"]
    point = find_witness(u**2 + b, u**2 + 2 * b, {"beta1": "positive"})
    assert point is not None and point[b] > 0
    assert (u**2 + b).subs(point) != (u**2 + 2 * b).subs(point)


def _project(tmp_path, modules):
    (tmp_path / "papers").mkdir()
    (tmp_path / "papers" / "bb83.toml").write_text('[paper]\nid = "BB83"\ntitle = "t"\n')
    (tmp_path / "derivations").mkdir()
    for name, text in modules.items():
        (tmp_path / "derivations" / name).write_text(text)
    return tmp_path


CLAIM_MODULE = '''
from betaverify.claims import claim, holds
@claim("BB83:X{n}", section="1", label="X", title="t")
def x(ctx):
    return holds("by construction in a test", "ok")
'''


def test_collects_by_path_and_rejects_duplicates(tmp_path):
    root = _project(tmp_path, {"a.py": CLAIM_MODULE.format(n=1), "b.py": CLAIM_MODULE.format(n=2),
                               "_private.py": "raise SystemExit"})
    assert [c.id for c in collect(root)] == ["BB83:X1", "BB83:X2"]
    (root / "derivations" / "c.py").write_text(CLAIM_MODULE.format(n=1))
    with pytest.raises(RegistryError, match="registered twice"):
        collect(root)


def test_broken_module_is_named(tmp_path):
    root = _project(tmp_path, {"bad.py": "import nonexistent_module_xyz\n"})
    with pytest.raises(RegistryError, match="bad.py: failed to import"):
        collect(root)


def test_a_claim_reads_only_the_entries_it_declares(tmp_path):
    root = _project(tmp_path, {"a.py": '''
from betaverify.claims import claim, holds
@claim("BB83:X", section="1", label="X", title="t", uses=[])
def x(ctx):
    ctx.entry("E17")
    return holds("m", "s")
'''})
    (result,) = run_claims(collect(root), Context(root / "papers"))
    assert result.outcome is None and "without listing it in uses" in result.error


def test_lock_is_deterministic_and_detects_drift():
    claims = [c for c in collect(ROOT) if c.id in ("BB83:E7", "BD85:E13")]
    first = run_claims(claims, Context(ROOT / "papers"))
    second = run_claims(list(reversed(claims)), Context(ROOT / "papers"))
    assert lock_json(first) == lock_json(second)
    locked = json.loads(lock_json(first))["claims"]
    assert compare(first, locked) == []
    locked["BB83:E7"]["verdict"] = "erratum"
    locked["BB83:GONE"] = {"verdict": "holds"}
    drifts = {d.claim_id: d for d in compare(first, locked)}
    assert drifts["BB83:E7"].locked == "erratum" and drifts["BB83:E7"].now == "holds"
    assert drifts["BB83:GONE"].now == "absent"
    assert "BB83:GONE" not in {d.claim_id for d in compare(first, locked, partial=True)}


def test_every_registered_claim_has_source_title_and_existing_entries():
    context = Context(ROOT / "papers")
    for c in collect(ROOT):
        assert c.title and c.section and c.label, c.id
        for use in c.uses:
            paper, _, key = use.rpartition(":")
            assert key in context.paper(paper or c.paper).entries, (c.id, use)


def test_a_witness_that_shows_no_difference_is_rejected():
    """A refutation or erratum must show its difference: equal sides (the labels
    printed/derived or Q/R, or one text written by sides_at, whatever its second side is
    called) are no witness."""
    from betaverify.claims.model import coinciding_sides
    from betaverify.symbolic import sides_at

    with pytest.raises(ValueError, match="no difference: 'Q / R' is .frac.151..404. on both sides"):
        refuted("m", "s", witness={"point": "u = 1/2", "Q": r"\frac{151}{404}", "R": r"\frac{151}{404}"})
    assert refuted("m", "s", witness={"point": "u = 1/3", "Q": r"\frac{1}{9}", "R": "0"}).verdict is Verdict.REFUTED
    same = sides_at(r"V[1,1] = 1", 0, 0)
    assert same == r"V[1,1] = 1:\ \text{printed} = 0,\ \text{derived} = 0"
    with pytest.raises(ValueError, match="no difference: 'W.0,3.' is 0"):
        erratum("m", "s", correction={"W[0,3]": "1/9"}, witness={"W[0,3]": same})
    assert coinciding_sides((("W[0,3]", sides_at(r"V[1,1] = 1", 0, sympy.Rational(1, 9))),)) == []
    u = sympy.Symbol("u")
    counted = sides_at({u: sympy.Rational(1, 3)}, sympy.Rational(64, 567), sympy.Rational(64, 567), other_name="counted")
    assert coinciding_sides((("W_1", counted),)) == [("W_1", r"\frac{64}{567}")]
    assert coinciding_sides((("W_1", sides_at({u: 2}, 7, 8, other_name="counted")),)) == []
    assert coinciding_sides((("printed", "2"), ("derived", "2"))) == [("printed / derived", "2")]


def test_latex_fields_hold_latex_or_markdown_with_closed_math():
    """An item of printed/derived/correction/witness with a ``$`` is Markdown; its inline
    math must be closed pairs, and display math is refused (it breaks list items and cells)."""
    from betaverify.claims.model import is_markdown

    assert is_markdown("from $V_{i-1}$ to $V_i$") and not is_markdown(r"\frac{1}{2}") and not is_markdown(r"\$5")
    assert holds("m", "s", derived={"line": "from $V_{i-1}$ to $V_i$"}).derived == (("line", "from $V_{i-1}$ to $V_i$"),)
    with pytest.raises(ValueError, match=r"derived 'line': inline math must be closed"):
        holds("m", "s", derived={"line": "from $V_{i-1} to V_i"})
    with pytest.raises(ValueError, match=r"witness 'point': inline math must be closed"):
        refuted("m", "s", witness={"point": r"$$\beta_1 = 1$$"})


def test_sympy_values_in_markdown_fields_become_inline_math():
    """Evidence and unresolved parts are Markdown: a SymPy value there is put in ``$...$``, in
    the LaTeX fields it stays bare LaTeX."""
    x = sympy.Symbol("x")
    outcome = holds("m", "s", derived={"f": x**2}, evidence={"f": x**2, "note": "as text"})
    assert outcome.derived == (("f", "x^{2}"),)
    assert outcome.evidence == (("f", "$x^{2}$"), ("note", "as text"))


def test_find_witness_moves_every_symbol_when_the_first_ones_hide_the_difference():
    """BB83 E12 with |Q'|^2 printed as q1x^3 + q1y^2 + q1z^2: the difference vanishes while the
    first symbol (in name order) stays 0, which it does for every point of the product within
    the limit."""
    a, b, c, d, e, f = sympy.symbols("a b c d e f")
    printed, derived = a**3 * b + c + d + e + f, a**2 * b + c + d + e + f
    point = find_witness(printed, derived, {})
    assert point is not None and printed.subs(point) != derived.subs(point)
    assert point[a] not in (0, 1)
    assert find_witness(a * f, sympy.Integer(0), {}, limit=5)[a] != 0
    assert find_witness(a + b, b + a, {}) is None


def test_compiled_witness_values_are_the_subs_values_including_where_a_denominator_vanishes():
    """find_witness's compiled Fraction evaluation gives _value's result at every point: the
    same rational where every denominator of the tree is nonzero, and SymPy's decision where
    one vanishes (1/(x + 1/(y - 1)) is 0 at y = 1 to SymPy, (x^2 - 1)/(x - 1) undefined at 1);
    Floats and radicals are left to SymPy."""
    from fractions import Fraction

    from betaverify.symbolic.identity import _evaluation, _fast_value, _value

    x, y = sympy.symbols("x y")
    exprs = [1 / (x + 1 / (y - 1)), (x**2 - 1) / (x - 1), x**-2 + y / 3, (x + y) ** 3 - x * y, sympy.sqrt(x**2 + 1),
             sympy.Float("0.25") * x + y]
    assert _fast_value(sympy.sqrt(x**2 + 1), [x, y]) is None and _fast_value(sympy.Float("0.25") * x, [x, y]) is None
    assert _fast_value(x + y, [x]) is None  # a symbol the point does not give: undefined, as for _value
    grid = [sympy.Rational(v) for v in ("0", "1", "-1", "2", "1/2")]
    for expr in exprs:
        value = _evaluation(expr, [x, y])
        for a in grid:
            for b in grid:
                want = _value(expr, {x: a, y: b})
                got = value({x: a, y: b}, [Fraction(int(a.p), int(a.q)), Fraction(int(b.p), int(b.q))])
                assert (got is None) == (want is None) and (want is None or got == want), (expr, a, b, got, want)
    assert _evaluation(1 / (x + 1 / (y - 1)), [x, y])({x: 1, y: 1}, [Fraction(1), Fraction(1)]) == 0
