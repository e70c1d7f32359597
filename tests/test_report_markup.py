"""The reports show every item of an outcome as the math or prose it is.

An item of printed/derived/correction/witness is LaTeX (wrapped in ``$...$`` by the
report) or Markdown with inline math (shown as it is); evidence and unresolved parts are
Markdown. Prose set as LaTeX runs its words together in italics, LaTeX set as
Markdown shows its backslashes, and ``*`` in Markdown prose sets text in italics, so all
three are looked for in every registered claim.
"""

from __future__ import annotations

import re

import pytest

from betaverify.claims.engine import Result
from betaverify.claims.model import Claim, erratum, index_shift, is_markdown, split_inline_math
from betaverify.report.html import render_html
from betaverify.report.markdown import _cell, _claim_block, _math

#: Groups whose content is text or a name, not math to be read letter by letter.
_TEXT_GROUP = re.compile(r"\\(?:text|mathrm|operatorname|begin|end)\{[^{}]*\}")
#: A word of four letters or more that is not a symbol's name (``alpha1``, ``b[0]``, ``V_x``).
_WORD = re.compile(r"(?<![\\A-Za-z])[A-Za-z]{4,}(?![A-Za-z\[_({0-9])")
_LATEX_FIELDS = ("printed", "derived", "correction", "witness")


def prose_in_latex(text: str) -> list[str]:
    """Words of prose in a LaTeX item, outside ``\\text{}`` and macro names."""
    stripped = re.sub(r"\\[A-Za-z]+", " ", _TEXT_GROUP.sub(" ", text))
    return _WORD.findall(stripped)


def _prose(text: str) -> str:
    """The prose of a Markdown item, its inline math left out."""
    return " ".join(split_inline_math(text)[::2])


def latex_in_markdown(text: str) -> list[str]:
    """LaTeX (a macro, ``_{`` or ``^{``) outside the inline math of a Markdown item."""
    return re.findall(r"\\[A-Za-z]+|[_^]\{", _prose(text))


def stray_emphasis(text: str) -> bool:
    """Whether Markdown outside math and code would set part of a Markdown item in italics:
    two ``*`` (``81*d + 1 add/sub, 43*d``) or a ``_word_``."""
    outside = re.sub(r"`[^`]*`", " ", _prose(text))
    return outside.count("*") >= 2 or bool(re.search(r"(?<![\\\w])_\w+_", outside))


def test_the_detectors_tell_prose_from_symbols():
    assert prose_in_latex(r"\text{all differences vanish there}") == []
    assert prose_in_latex(r"alpha1[-1] b[1,1,1] - \frac{\beta_{2}}{2} \left[\begin{matrix}1\end{matrix}\right]") == []
    assert prose_in_latex("all differences vanish there") == ["differences", "vanish", "there"]
    assert prose_in_latex("exhibited 21 vs printed 28: achievable") == ["exhibited", "printed", "achievable"]
    assert latex_in_markdown(r"at $u = \frac{1}{2}$ the sum is $1$") == []
    assert latex_in_markdown(r"at u = \frac{1}{2} the sum is 1") == [r"\frac"]
    assert latex_in_markdown("b_{-2} vanishes") == ["_{"]
    assert stray_emphasis("81*d + 1 add/sub, 43*d + 8 mult") and stray_emphasis("see _this_ part")
    assert not stray_emphasis("$81 d + 1$ add/sub, `u2 := u*u; u3 := u2*u`, $a*b*c$, alpha1_i")


@pytest.mark.parametrize("field", _LATEX_FIELDS + ("evidence", "unresolved"))
def test_every_item_of_every_claim_is_set_as_what_it_is(all_results, field):
    wrong = []
    for claim_id, result in all_results.items():
        assert result.outcome is not None, result.error
        for label, text in getattr(result.outcome, field):
            if field in _LATEX_FIELDS and not is_markdown(text):
                found = prose_in_latex(text)
            else:
                found = latex_in_markdown(text) + (["emphasis"] if stray_emphasis(text) else [])
            if found:
                wrong.append(f"{claim_id} {field} {label!r}: {found[:3]} in {text[:80]!r}")
    assert not wrong, "\n".join(wrong)


def test_report_wraps_latex_and_shows_markdown_as_it_is():
    assert _math(r"\frac{1}{2}") == r"$\frac{1}{2}$"
    assert _math("from $V_{i-1}$ to $V_i$") == "from $V_{i-1}$ to $V_i$"
    assert _math("") == ""
    # A table cell: a bar is \vert in math and an entity in prose, so it neither ends the cell
    # nor shows a backslash.
    assert _cell(r"$\sup|1 - S|$ is |x|") == r"$\sup\vert 1 - S\vert $ is &#124;x&#124;"


def test_a_markdown_witness_renders_as_text_with_math_in_the_html_report():
    outcome = erratum("m", "s", correction={"vertex": "$V_{i-1}$ (the joint moves through $V_i$)"},
                      witness={"line": "through $(1, 0)$ with direction $(0, 1)$"})
    claim = Claim("BB83:X", section="0", label="X", title="t", uses=(), check=lambda ctx: outcome)
    lines = _claim_block(Result(claim, outcome, 0.0), None)
    assert "- `line`: through $(1, 0)$ with direction $(0, 1)$" in lines
    assert "- `vertex`: $V_{i-1}$ (the joint moves through $V_i$)" in lines
    body = render_html({"BB83.md": "\n".join(lines)}, {}).split("<body>")[1]
    assert "through <math" in body and "$" not in body


def test_errata_with_the_same_index_shift_are_linked_in_the_index():
    from betaverify.report.markdown import render_index

    def result(claim_id, shift):
        outcome = erratum("m", f"{claim_id} is off", correction={"k": "1"}, witness={"k": "2"},
                          evidence=index_shift("knot", shift))
        return Result(Claim(claim_id, section="3", label="x", title="t", uses=(), check=lambda ctx: outcome), outcome, 0.0)

    index = render_index([result("BB83:A", 1), result("BB83:B", 1), result("BB83:C", -1)], {"BB83": "t"})
    assert "- The printed index is off by $+1$ in each of [BB83:A](BB83.md#bb83-a), [BB83:B](BB83.md#bb83-b)" in index
    assert "off by $-1$" not in index  # a shift no other erratum has is not a pattern
