r"""The reports' math renders on GitHub, and indexed symbols print as symbols.

GitHub's Markdown takes a backslash before punctuation as an escape (``\,`` ``\%`` ``\{``
``\\`` inside ``$...$`` break the formula), ``*``/``_``/``~`` as emphasis, ``<b`` as a tag.
Every math span of the generated Markdown (``$...$``, ``$`...`$``, ```` ```math ````) is
scanned for what Markdown would eat and for symbol names with an operator outside a
subscript (``Vx-1``, ``alpha1[-1]``), which read as arithmetic.

The scan runs on Markdown the real writer makes from a synthetic sample and from a few
real claims, on every claim (with the ``all_results`` fixture), and on the committed
``reports/*.md``; that last one passes only once the reports are regenerated with this
writer (``betaverify report``).
"""

from __future__ import annotations

import re

import pytest
import sympy

from betaverify.claims import Context, collect, run_claims
from betaverify.claims.engine import Result
from betaverify.claims.model import Claim, erratum, holds, is_markdown, split_inline_math
from betaverify.claims.printing import indexed_names_in_latex, rename_in_latex, symbol_latex
from betaverify.report.html import render_html
from betaverify.report.markdown import _claim_block, render_index, render_paper
from betaverify.report.math_markdown import display_math, github_math, inline_math, markdown_eats, math_spans
from betaverify.symbolic.identity import format_point

from .conftest import ROOT

# -- the scan (its own reading of LaTeX, not the writer's) -----------------------------------

#: Groups of words, not symbols.
_TEXT_GROUP = re.compile(r"\\(?:text|mathrm|operatorname)\{[^{}]*\}")
#: A name with an operator outside a subscript: brackets holding one (``alpha1[-1]``,
#: ``b[-1,1,0]``), or a signed number glued to a name of two or more characters (``Vx-1``;
#: ``i-1`` and ``k+1`` are arithmetic written by hand, and sympy spaces its own operators).
_OPERATOR_NAME = re.compile(r"(?<![\\A-Za-z0-9])[A-Za-z][A-Za-z0-9]*"
                            r"(?:\[[^\]\s]*[-+*/][^\]\s]*\]|(?<=[A-Za-z0-9]{2})[-+][0-9]+)")
#: A name with its index in brackets rather than a subscript (``W[0,3]``).
_BRACKET_NAME = re.compile(r"(?<![\\A-Za-z0-9])[A-Za-z][A-Za-z0-9]*\[-?\w+(?:,-?\w+)*\]")


def _outside_scripts(latex_text: str) -> str:
    """``latex_text`` with text groups and the arguments of ``_`` and ``^`` blanked."""
    chars, depth, opened = list(_TEXT_GROUP.sub(" ", latex_text)), 0, []
    for k, ch in enumerate(chars):
        if ch == "{":
            script = k > 0 and chars[k - 1] in "_^"
            opened.append(script)
            depth += script
        elif ch == "}" and opened:
            depth -= opened.pop()
            continue
        if depth:
            chars[k] = " "
    return "".join(chars)


def names_with_operators(latex_text: str) -> list[str]:
    return _OPERATOR_NAME.findall(_outside_scripts(latex_text))


def math_problems(markdown: str) -> list[str]:
    """Each math span of ``markdown`` that GitHub would not render as written, and each
    symbol name in one that prints an operator outside a subscript or its index in brackets."""
    found = []
    for kind, body in math_spans(markdown):
        if kind == "dollar":
            eaten = markdown_eats(body) + re.findall(r"\\\\", body)
            if eaten:
                found.append(f"$...$ loses {sorted(set(eaten))}: {body[:100]!r}")
        if kind != "block" and "\n" in body:
            found.append(f"inline math over lines: {body[:100]!r}")
        names = names_with_operators(body) + _BRACKET_NAME.findall(_outside_scripts(body))
        if names:
            found.append(f"names {sorted(set(names))[:4]} in {body[:100]!r}")
    found += [f"display math left as $$: {line[:100]!r}" for line in markdown.split("\n") if "$$" in line]
    return found


def _prose(markdown: str) -> str:
    """The text of ``markdown`` outside math and code."""
    return " ".join(" ".join(split_inline_math(re.sub(r"\$`[^`]*`\$|`[^`]*`", " ", line))[::2])
                    for line in markdown.split("\n"))


def test_the_scan_finds_what_github_eats_and_names_that_read_as_arithmetic():
    assert math_problems(r"a $\frac{1}{2}\,\%$ b") and math_problems(r"$h \in \{1, 2\}$")
    assert math_problems(r"$\left[\begin{matrix}1\\2\end{matrix}\right]$")
    assert math_problems(r"$\mathrm{disc}_u N_0 \mathrm{a}_v$") and math_problems("$a*b*c$")
    assert math_problems("$- Vx-1 + 2 Vx_{0}$") and math_problems("$alpha1[-1]^{2}$")
    assert math_problems("$W[0,3]$") and math_problems("$$x$$")
    assert not math_problems(r"$`\mathrm{disc}_u N_0`$ and $\frac{1}{2}\ \text{percent}$ at $u_{i-1}$")
    assert not math_problems("for joints $k-1..k+2$, $1/(\\beta_2 + 12)$, `$HOME`, $V_{x,-1}$, $\\alpha_{1,-1}^{2}$")
    assert not math_problems("```math\n\\begin{matrix}1\\\\2\\end{matrix}\n```")


# -- rewriting what Markdown eats -----------------------------------------------------------

@pytest.mark.parametrize(("latex_text", "markdown"), [
    (r"\frac{175}{9}\,\% = 19.44\,\%", r"$\frac{175}{9}\text{ percent} = 19.44\text{ percent}$"),
    (r"h \in \{1/64, 1/32\}", r"$h \in \lbrace1/64, 1/32\rbrace$"),
    (r"\left\{x\right\}", r"$\left\lbrace x\right\rbrace$"),
    (r"c\,[\beta(u)]^p\;u\!v", r"$c\ [\beta(u)]^p\ uv$"),
    (r"\left[\begin{matrix}1 & 0\\0 & 1\end{matrix}\right]", r"$\left[\begin{matrix}1 & 0\cr0 & 1\end{matrix}\right]$"),
    (r"\| x \|", r"$\Vert x \Vert$"),
    (r"\mathrm{disc}_u N_0", r"$`\mathrm{disc}_u N_0`$"),  # ``}_`` can open emphasis
    ("a*b", "$`a*b`$"),
    (r"a <b", "$`a <b`$"),
    (r" x ", "$x$"),
    ("", ""),
])
def test_inline_math_survives_markdown(latex_text, markdown):
    assert inline_math(latex_text) == markdown
    assert not math_problems(markdown)


def test_display_math_is_a_math_block_and_keeps_its_row_breaks():
    assert display_math(r"a\\b\,c") == "```math\na\\\\b\\ c\n```"
    page = "text\n\n  $$\n  \\frac{1}{2}\\\\3\n  $$\n\nmore $x$ and $$y$$ inline\n```\n$\\,$\n```"
    out = github_math(page)
    assert "  ```math\n  \\frac{1}{2}\\\\3\n  ```" in out
    assert "```\n$\\,$\n```" in out  # code is left alone
    assert "more $x$ and $$y$$ inline" in out  # display math within a line cannot be a block


def test_html_report_renders_the_backtick_form():
    body = render_html({"a.md": github_math(r"see $\mathrm{d}_u N$ and $\{1\}$")}, {}).split("<body>")[1]
    assert body.count("<math") == 2 and "`" not in body and "$" not in body


# -- names of indexed symbols ----------------------------------------------------------------

NAMES = {  # symbol name (as derivations make it): its LaTeX
    "Vx-1": "V_{x,-1}",
    "Vx0": "V_{x,0}",
    "V[0]_x": "V_{x,0}",
    "V[-1]": "V_{-1}",
    "alpha1[-1]": r"\alpha_{1,-1}",
    "alpha[1,2]": r"\alpha_{1,2}",
    "b[-1,1,0]": "b_{-1,1,0}",
    "VV[-1,2]": "VV_{-1,2}",
    "beta[2,1]": r"\beta_{2,1}",
    "beta1": r"\beta_{1}",  # not indexed: sympy's own
    "u": "u",
}


@pytest.mark.parametrize("name", NAMES)
def test_every_indexed_symbol_has_a_subscript(name):
    shown = NAMES[name]
    assert symbol_latex(name) == shown
    assert not names_with_operators(shown) and not _BRACKET_NAME.findall(shown)
    # Renamed in sympy's LaTeX afterwards, the name is what sympy prints with it as the name.
    expr = 2 * sympy.Symbol(name) ** 2 - sympy.Symbol("u")
    named = sympy.latex(expr, symbol_names={s: symbol_latex(s.name) for s in expr.free_symbols})
    assert rename_in_latex(sympy.latex(expr)) == named


def test_renaming_leaves_hand_written_latex_alone():
    for written in (r"u_{i-1}", r"V_{i+r} b_r(u)", r"(1-s) \alpha_{i-1,j-1}", r"\text{order-1 at Vx-1}",
                    r"\left[\begin{matrix}1\end{matrix}\right]", r"u \in [0, 1]", r"k-1, k+2", r"2)ab-1"):
        assert rename_in_latex(written) == written, written
    assert indexed_names_in_latex(r"- Vx-1 + \frac{Vx_{0}}{3} + b_{i[1,0]} V[0]_{x}") == ["Vx-1", "Vx0", "i[1,0]", "V[0]_x"]


# -- the writer's output ----------------------------------------------------------------------

def _sample() -> list[Result]:
    """Outcomes in the forms the checks write: sympy LaTeX of indexed symbols, witnesses by
    ``format_point``, hand-written LaTeX with the escapes Markdown eats."""
    vx = {k: sympy.Symbol(f"Vx{k}") for k in (-2, -1, 0)}
    a1, b = sympy.Symbol("alpha1[-1]"), sympy.Symbol("b[-1,1,0]")
    first = erratum(
        "m", "differs at the knot",
        printed={"knot": "u_{i+0}"},
        derived={"difference": sympy.latex(-vx[-1] + sympy.Rational(2, 3) * vx[-2] - vx[0] / 6),
                 "matrix": sympy.latex(sympy.Matrix([[1, 0], [sympy.Rational(1, 8), 1]]))},
        correction={"knot": "u_{i-1}"},
        witness={"order 0": format_point({vx[-2]: 0, vx[-1]: 1, sympy.Symbol("V[0]_x"): 9}) + r":\ \text{difference} = - 1"},
        evidence={"ratio": r"$\frac{175}{9}\,\% = 19.44\,\%$", "at": r"$h \in \{1/64, 1/32\}$ and $\mathrm{disc}_u N_0$"},
    )
    second = holds("m", "rows match", printed={"d2": sympy.latex(sympy.Eq(a1 * b - sympy.Symbol("b[0,1,0]"), 0))})
    claims = [Claim(f"BB83:X{k}", section="3", label=f"X{k}", title="t", uses=(), check=lambda ctx: None) for k in (1, 2)]
    return [Result(claims[0], first, 0.0), Result(claims[1], second, 0.0)]


def test_the_writer_output_renders_on_github():
    results = _sample()
    page = render_paper("BB83", results, None, title="t")
    assert not math_problems(page), "\n".join(math_problems(page))
    assert r"$- V_{x,-1} + \frac{2 V_{x,-2}}{3} - \frac{V_{x,0}}{6}$" in page
    assert r"$V_{x,0} = 9,\ V_{x,-1} = 1,\ V_{x,-2} = 0:\ \text{difference} = - 1$" in page
    assert r"$\alpha_{1,-1} b_{-1,1,0} - b_{0,1,0} = 0$" in page
    index = render_index(results, {"BB83": "t"})
    assert not math_problems(index), "\n".join(math_problems(index))


def test_the_scan_fails_on_the_writer_output_before_the_math_is_rewritten():
    # What the writer wrote before this rewriting (the claim blocks as they are) shows
    # every problem the scan looks for, so the scans below can fail.
    before = "\n".join(line for r in _sample() for line in _claim_block(r, None))
    problems = "\n".join(math_problems(before))
    for sign in (r"\%", r"\{", r"\,", r"\\", "Vx-1", "alpha1[-1]", "b[-1,1,0]", "_"):
        assert sign in problems, sign


def _names_in_outcomes(results) -> set[str]:
    """The indexed symbol names in the LaTeX of the outcomes (items and the math of Markdown items)."""
    names = set()
    for r in results:
        o = r.outcome
        for _, item in o.printed + o.derived + o.correction + o.witness + o.evidence + o.unresolved:
            spans = split_inline_math(item)[1::2] if is_markdown(item) else [item]
            names.update(n for s in spans for n in indexed_names_in_latex(s))
        names.update(n for s in split_inline_math(o.summary)[1::2] for n in indexed_names_in_latex(s))
    return names


def _check_reports(results) -> list[str]:
    """The scan over the Markdown of ``results``, and their indexed symbol names left in its prose."""
    problems = []
    pages = [render_paper(p, results, None, title=p) for p in sorted({r.claim.paper for r in results})]
    pages.append(render_index(results, {}))
    for page in pages:
        problems += math_problems(page)
    prose = " ".join(_prose(p) for p in pages)
    for name in sorted(_names_in_outcomes(results)):
        # A bracketed name (V[1,1]) reads as an index in prose too; Vx-1 reads as arithmetic.
        if "[" not in name and re.search(rf"(?<![\w\[]){re.escape(name)}(?![\w\]])", prose):
            problems.append(f"{name!r} in prose, outside math (where it prints as {symbol_latex(name)!r})")
    return problems


#: Fast claims whose evidence has indexed symbols (Vx<k>, b[r,k,x], alpha1[k], V[k]_x),
#: percents and matrices.
FEW = ("BB83:E3-E5", "BB83:E6", "BB83:E34", "BB83:5.6-overhead", "BB83:5.5-phantom-first-derivative",
       "BD85:flatter-subpolygons")


def test_real_claims_render_on_github():
    results = run_claims([c for c in collect(ROOT) if c.id in FEW], Context(ROOT / "papers"))
    assert len(results) == len(FEW) and all(r.outcome is not None for r in results)
    assert {"Vx-1", "b[-1,1,0]", "alpha1[-1]", "V[0]_x"} <= _names_in_outcomes(results)
    problems = _check_reports(results)
    assert not problems, "\n".join(problems)


def test_every_claim_renders_on_github(all_results):
    problems = _check_reports(list(all_results.values()))
    assert not problems, "\n".join(problems[:40])


REPORTS = sorted((ROOT / "reports").glob("*.md"))


@pytest.mark.parametrize("path", REPORTS, ids=lambda p: p.name)
def test_committed_reports_render_on_github(path):
    # Passes once reports/ is regenerated with this writer (`betaverify report`).
    problems = math_problems(path.read_text(encoding="utf-8"))
    assert not problems, f"{len(problems)} problems, e.g.\n" + "\n".join(problems[:20])
