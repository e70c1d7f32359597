"""The review's defects (issue 30) in BB83 §5.6/§6 and BD85's beta2 claims: the premise of
BB83:6-sum-below-one and its decision under the corrected premise, one rule for approximate
statements (betaverify.claims.approximate), and checks that can fail (BB83:5.6-basis-cost,
BD85:beta2-zero, BD85:convex-hull). Each defect has a test that fails on the old behaviour and a
mutation-style test: a wrong transcription in a copy of papers/ changes the verdict."""

from __future__ import annotations

from decimal import ROUND_HALF_EVEN, Decimal

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from betaverify.claims import TranscriptionError, approximate
from betaverify.claims.registry import claim_module

from .conftest import ROOT, claims_of, mutated_papers, outcome_of

CLAIMS = claims_of("proofs/bb83_naive.py", "proofs/bb83_evaluation_cost.py", "derivations/bd85_constraints.py",
                   "proofs/bd85_properties.py")


def run(claim_id, papers=ROOT / "papers"):
    return outcome_of(CLAIMS[claim_id], papers)


# -- the approximate rule -------------------------------------------------------

def test_rule_examples():
    about20, almost17 = approximate.parse("about", "20"), approximate.parse("almost", "17")
    assert (about20.significant, about20.unit, about20.band()) == (1, 10, (15, 25))
    assert about20.matches(sympy.Rational(35, 2))  # 17.5 rounds to 20 at one significant digit
    assert not about20.matches(sympy.Rational(149, 10)) and not about20.matches(sympy.Rational(251, 10))
    assert (almost17.significant, almost17.band()) == (2, (sympy.Rational(33, 2), 17))
    assert not almost17.matches(sympy.Rational(103, 6))  # 17.17 rounds to 17 but is above it
    assert almost17.matches(sympy.Rational(83, 5)) and almost17.matches(17)
    assert approximate.parse("about", "17").matches(sympy.Rational(103, 6))
    assert approximate.parse("about", "20.").band() == (sympy.Rational(39, 2), sympy.Rational(41, 2))
    assert approximate.parse("roughly", "0.50").unit == sympy.Rational(1, 100)
    with pytest.raises(ValueError):
        approximate.parse("circa", "20")


def _printed(digits: str, point: int | None) -> str:
    return digits if point is None else digits[:min(point, len(digits))] + "." + digits[min(point, len(digits)):]


printed_numbers = st.builds(
    _printed,
    st.text("0123456789", min_size=1, max_size=6).filter(lambda d: d.strip("0")).map(lambda d: d.lstrip("0")),
    st.one_of(st.none(), st.integers(0, 6)),
)
values = st.fractions(min_value=0, max_value=10**7, max_denominator=10**4).map(lambda f: sympy.Rational(f.numerator, f.denominator))


@settings(max_examples=300, deadline=None)
@given(printed_numbers, values)
def test_two_sided_words_are_rounding_at_the_printed_digits(text, x):
    stated = approximate.parse("about", text)
    assert stated.matches(x) == (abs(x - stated.value) <= stated.unit / 2)
    for word in ("approximately", "roughly", "around"):
        assert approximate.parse(word, text).matches(x) == stated.matches(x)
    # away from a tie, "matches" is "rounds to the printed value" in decimal arithmetic
    if abs(x - stated.value) != stated.unit / 2:
        unit = Decimal(str(stated.unit.p)) / Decimal(str(stated.unit.q))
        scaled = (Decimal(x.p) / Decimal(x.q) / unit).quantize(Decimal(1), rounding=ROUND_HALF_EVEN)
        assert stated.matches(x) == (scaled * unit == Decimal(str(stated.value.p)) / Decimal(str(stated.value.q)))


@settings(max_examples=300, deadline=None)
@given(printed_numbers, values)
def test_one_sided_words_are_the_near_half_of_the_band(text, x):
    about, almost = approximate.parse("about", text), approximate.parse("almost", text)
    assert almost.matches(x) == (about.matches(x) and x <= almost.value)
    assert approximate.parse("nearly", text).matches(x) == almost.matches(x)
    assert about.matches(about.value) and almost.matches(almost.value)


@settings(max_examples=200, deadline=None)
@given(st.text("123456789", min_size=1, max_size=5), st.integers(0, 4))
def test_significant_digits_and_unit(core, zeros):
    integer = approximate.parse("about", core + "0" * zeros)
    assert integer.significant == len(core) and integer.unit == 10**zeros  # an integer's trailing zeros are not significant
    decimal = approximate.parse("about", core + "0" * zeros + ".0")
    assert decimal.significant == len(core) + zeros + 1 and decimal.unit == sympy.Rational(1, 10)
    # more printed digits, a narrower band
    assert decimal.band()[1] - decimal.band()[0] <= integer.band()[1] - integer.band()[0]


def test_qualifier_and_number_are_data(tmp_path):
    """The word is the one flag set in the entry and the number the printed given text: an entry with no
    qualifier flag is an input error naming the entry."""
    papers = mutated_papers(tmp_path, "bb83.s5_6.toml", 'flags.about = "1"', 'flags.about = "0"', entry='"5.6-overhead"')
    from betaverify.claims import Context
    entry = Context(papers).paper("BB83").entry("5.6-overhead")
    with pytest.raises(TranscriptionError, match="5.6-overhead"):
        approximate.read(entry, "percent")


# -- the approximate statements -------------------------------------------------

def test_almost_17_is_not_17_17():
    out = run("BB83:5.6-forward-differencing")
    assert out.verdict.value == "erratum"  # was "holds": 103/6 is above 17, so not "almost 17"
    assert "about 17" in dict(out.correction)["statement"]
    assert "[16.5, 17]" in dict(out.evidence)["rule"]


def test_about_20_states_its_rule():
    out = run("BB83:5.6-overhead")
    assert out.verdict.value == "holds"  # 17.5 % .. 22.2 % all round to 20 at one significant digit
    assert "[15, 25]" in dict(out.evidence)["rule"]
    assert "17.5 is in [15, 25]" in dict(out.evidence)["3D mult/div ratio"]


@pytest.mark.parametrize("file, entry, old, new, claim_id, verdict", [
    ("bb83.s5_6.toml", '"5.6-forward-differencing"', 'flags.almost = "1"', 'flags.about = "1"',
     "BB83:5.6-forward-differencing", "holds"),
    ("bb83.s5_6.toml", '"5.6-forward-differencing"', 'given.factor = "17"', 'given.factor = "18"',
     "BB83:5.6-forward-differencing", "erratum"),
    ("bb83.s5_6.toml", '"5.6-overhead"', 'flags.about = "1"', 'flags.almost = "1"', "BB83:5.6-overhead", "erratum"),
    ("bb83.s5_6.toml", '"5.6-overhead"', 'given.percent = "20"', 'given.percent = "21"', "BB83:5.6-overhead", "erratum"),
    ("bb83.s5_6.toml", '"5.6-overhead"', 'given.percent = "20"', 'given.percent = "20."', "BB83:5.6-overhead", "erratum"),
])
def test_approximate_transcription_mutants(tmp_path, file, entry, old, new, claim_id, verdict):
    papers = mutated_papers(tmp_path, file, old, new, entry=entry)
    assert run(claim_id, papers).verdict.value == verdict


# -- BB83:6-sum-below-one -------------------------------------------------------

def test_sum_below_one_says_its_premise_is_false():
    out = run("BB83:6-sum-below-one")
    assert out.verdict.value == "refuted"
    premise = dict(out.evidence)["premise"]
    assert premise.startswith("false") and "BB83:6-independent-of-alpha2" in premise
    assert "premise is false" in out.summary


def test_sum_below_one_under_the_corrected_premise():
    out = run("BB83:6-sum-below-one-corrected-premise")
    assert out.verdict.value == "holds"
    evidence = dict(out.evidence)
    assert r"\left(a - 1\right)" in evidence["corrected premise on the family"]
    assert "S - 1 = - \\frac{4 h" in evidence["sum at u_i, alpha1 = 1, alpha2 = b except b + h at u_i"]
    assert "need not fall below one" in evidence["scope"]
    assert "$dS/de < 0$" in evidence["monotone in alpha2_i"]


def test_corrected_premise_witness_is_exact():
    """The scope witness satisfies F = 0 and its sum stays above one after raising alpha2_i."""
    naive = claim_module(ROOT / "proofs" / "bb83_naive.py", ROOT)
    joints, before, after = naive._unbounded_witness()
    common, exact = naive.alpha2_derivatives()
    assert exact and sympy.cancel(common.subs(naive._joint_values(joints))) == 0
    assert after >= 1 and after < before


@pytest.mark.parametrize("old, new", [('exprs.raised = "alpha2[0]"', 'exprs.raised = "alpha1[0]"'),
                                      ('exprs.bound = "1"', 'exprs.bound = "2"')])
def test_corrected_premise_mutants(tmp_path, old, new):
    papers = mutated_papers(tmp_path, "bb83.s6.toml", old, new, entry='"6-sum-below-one"')
    assert run("BB83:6-sum-below-one-corrected-premise", papers).verdict.value == "open"


# -- BB83:5.6-basis-cost fails both ways ----------------------------------------

@pytest.mark.parametrize("old, new", [('counts.mult_div = "28"', 'counts.mult_div = "29"'),
                                      ('counts.mult_div = "28"', 'counts.mult_div = "27"'),
                                      ('counts.add_sub = "21"', 'counts.add_sub = "22"'),
                                      ('counts.add_sub = "21"', 'counts.add_sub = "20"')])
def test_basis_cost_mutants_change_the_verdict(tmp_path, old, new):
    assert run("BB83:5.6-basis-cost").verdict.value == "holds"
    papers = mutated_papers(tmp_path, "bb83.s5_6.toml", old, new, entry='"5.6-basis-cost"')
    out = run("BB83:5.6-basis-cost", papers)
    assert out.verdict.value == "erratum"
    assert set(dict(out.correction).values()) <= {"28", "21"}


def test_basis_cost_with_inconsistent_totals_is_open(tmp_path):
    papers = mutated_papers(tmp_path, "bb83.s5_6.toml", 'counts.mult_div_2d = "36"', 'counts.mult_div_2d = "37"',
                            entry='"5.6-point-totals"')
    assert run("BB83:5.6-basis-cost", papers).verdict.value == "open"


# -- BD85:beta2-zero has an independent reference --------------------------------

def test_reference_bspline_is_cox_de_boor():
    constraints = claim_module(ROOT / "derivations" / "bd85_constraints.py", ROOT)
    u = sympy.Symbol("u")
    closed = {1: u**3 / 6, 0: (1 + 3 * u + 3 * u**2 - 3 * u**3) / 6, -1: (4 - 6 * u**2 + 3 * u**3) / 6, -2: (1 - u) ** 3 / 6}
    reference = constraints.reference_bspline_basis()
    assert all(sympy.expand(reference[r] - closed[r]) == 0 for r in closed)
    assert not hasattr(constraints, "uniform_bspline_basis")  # the solver's own B-spline is not the reference
    assert "Cox-de Boor" in run("BD85:beta2-zero").method


def test_beta2_zero_independent_of_a_broken_solver(monkeypatch):
    """A solver bug that scales every solution by 2 made the Beta2 basis and the old reference (the solver's
    own uniform B-spline) wrong alike, so their comparison passed; the Cox-de Boor reference catches it in the
    derived basis itself."""
    import betaverify.symbolic.constraints as solver
    from betaverify.symbolic import JointRule, basis_system

    real = solver.solve_basis
    broken = lambda system: {r: 2 * b for r, b in real(system).items()}  # noqa: E731
    monkeypatch.setattr(solver, "solve_basis", broken)
    constraints = claim_module(ROOT / "derivations" / "bd85_constraints.py", ROOT)
    monkeypatch.setattr(constraints, "beta2_basis",
                        lambda: broken(basis_system([JointRule(sympy.Integer(1), constraints.beta2)] * 5)))
    out = outcome_of(constraints.beta2_zero)
    assert out.verdict.value == "refuted"
    assert {"b1", "b0", "bm1", "bm2"} <= set(dict(out.witness))  # the derived basis, not only printed E12


def test_beta2_zero_mutant(tmp_path):
    papers = mutated_papers(tmp_path, "bd85.derivation.toml", 'given.beta2 = "0"', 'given.beta2 = "1"',
                            entry="beta2-zero")
    assert run("BD85:beta2-zero", papers).verdict.value == "refuted"


# -- BD85:convex-hull reports the exact range -------------------------------------

def test_convex_hull_reports_exact_range():
    out = run("BD85:convex-hull")
    assert out.verdict.value == "holds"
    evidence = dict(out.evidence)
    assert evidence["exact range"].startswith(r"$\beta_2 \ge -8$ exactly")
    assert "sufficient, not necessary" in evidence["printed condition"]
    assert "sufficient, not necessary" in out.summary


@pytest.mark.parametrize("new, verdict, note", [("-8", "holds", "is the exact range"), ("-9", "refuted", None)])
def test_convex_hull_mutants(tmp_path, new, verdict, note):
    papers = mutated_papers(tmp_path, "bd85.derivation.toml", 'given.beta2_min = "0"', f'given.beta2_min = "{new}"',
                            entry="convex-hull")
    out = run("BD85:convex-hull", papers)
    assert out.verdict.value == verdict
    if note:
        assert note in dict(out.evidence)["printed condition"]
