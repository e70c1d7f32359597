r"""Math in the Markdown reports, written so that GitHub renders it.

GitHub runs its Markdown processing over ``$...$`` before its math renderer sees the
LaTeX: a backslash before punctuation is an escape and goes (``\,`` shows a comma, ``\{``
a bare brace, ``\\`` one backslash, and ``\%`` becomes a TeX comment that swallows the rest
of the formula), ``*`` ``_`` ``~`` may mark emphasis, ``<b`` is an HTML tag, ``&lt;`` an
entity, ``[a](b)`` a link. So every math span of a report goes through :func:`inline_math`
(or :func:`display_math`), which

* renames indexed symbols (:func:`~betaverify.claims.printing.rename_in_latex`);
* rewrites each escape Markdown eats into LaTeX that means the same without one: ``\,``
  ``\;`` ``\:`` ``\>`` -> ``\ ``, ``\!`` -> nothing, ``\%`` -> ``\text{ percent}``, ``\{ \}``
  -> ``\lbrace \rbrace``, ``\|`` -> ``\Vert``, and in inline math the row break ``\\`` ->
  ``\cr`` (a matrix in a table cell or a list item cannot be a block);
* writes ``$...$``, or GitHub's ``$`...`$`` where Markdown would still read something
  (:func:`markdown_eats`: another escape, ``*``, ``~``, a ``_`` that can open emphasis as
  in ``\right)_{2}``, a tag, an entity, a link); between the backticks the LaTeX is code
  to Markdown, so nothing is eaten.

Display math becomes a fenced ```` ```math ```` block, the one place ``\\`` stays.
:func:`github_math` applies all this to every math span of a finished report, so that
no writer of report Markdown has to remember it.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import NamedTuple

from ..claims.model import split_inline_math
from ..claims.printing import rename_in_latex

__all__ = ["MathSpan", "display_math", "github_math", "inline_math", "math_spans", "markdown_eats"]

#: A backslash escape that Markdown removes: a backslash before ASCII punctuation.
_ESCAPE = re.compile(r"\\[!-/:-@\[-`{-~]")
#: ``_`` after a character that is not a letter or digit can open emphasis (CommonMark's
#: left-flanking rule); after a letter or digit it cannot, and a lone closer does nothing.
_EMPHASIS_UNDERSCORE = re.compile(r"(?:^|(?<=[^A-Za-z0-9]))_")
#: What else Markdown reads inside ``$...$``: an HTML tag, an entity, a link or image.
_HTML_TAG = re.compile(r"<[A-Za-z/!?]")
_ENTITY = re.compile(r"&(?:#\d+|#[xX][0-9A-Fa-f]+|[A-Za-z][A-Za-z0-9]*);")
_LINK = re.compile(r"\]\(|\]\[")


def _rewrite(latex: str, *, display: bool) -> str:
    """``latex`` with the escapes Markdown eats replaced by LaTeX that means the same."""

    def escape(m: re.Match) -> str:
        token = m.group()
        if token == "\\\\":
            return token if display else r"\cr "
        return {r"\,": r"\ ", r"\;": r"\ ", r"\:": r"\ ", r"\>": r"\ ", r"\!": "",
                r"\%": r"\text{ percent}", r"\{": r"\lbrace ", r"\}": r"\rbrace ", r"\|": r"\Vert "}.get(token, token)

    out = re.sub(r"(?:\\[,;:> ]|\s)*(?=\\%)", "", latex)  # the percent brings its own space
    out = re.sub(r"\\\\|\\[^A-Za-z]", escape, out)
    # The new macros end in a space so that a letter after them does not run into their
    # name (``\lbrace x``); it goes where no letter follows.
    out = re.sub(r"(\\(?:lbrace|rbrace|Vert|cr)) (?=$|[^A-Za-z])", r"\1", out)
    return re.sub(r"\\ \s+", r"\\ ", out).strip()  # ``\,`` before a space was one space


def markdown_eats(latex: str) -> list[str]:
    """What Markdown would take from ``latex`` written as ``$latex$``: backslash escapes,
    emphasis or strikethrough marks, an HTML tag, an entity, a link (none: it survives)."""
    found = _ESCAPE.findall(latex) + re.findall(r"[*~]", latex) + _EMPHASIS_UNDERSCORE.findall(latex)
    return found + _HTML_TAG.findall(latex) + _ENTITY.findall(latex) + _LINK.findall(latex)


def inline_math(latex: str) -> str:
    """Inline math for GitHub: ``$latex$`` rewritten to survive Markdown, or ``$`latex`$``
    where it would not (see the module)."""
    latex = _rewrite(rename_in_latex(latex), display=False)
    if not latex:
        return ""
    if markdown_eats(latex) and "`" not in latex:
        return f"$`{latex}`$"
    return f"${latex}$"


def display_math(latex: str) -> str:
    """Display math for GitHub: a fenced ```` ```math ```` block (its own lines)."""
    return "```math\n" + _rewrite(rename_in_latex(latex), display=True) + "\n```"


class MathSpan(NamedTuple):
    """One math span of a Markdown text."""

    kind: str  #: ``"dollar"`` (``$...$``), ``"backtick"`` (``$`...`$``) or ``"block"`` (```` ```math ````)
    latex: str


#: A code span of one or more backticks (CommonMark: the same run closes it).
_CODE = re.compile(r"(?P<ticks>`+)(?:.+?)(?<!`)(?P=ticks)(?!`)")
#: GitHub's inline math with backticks, ``$`...`$``.
_BACKTICK_MATH = re.compile(r"\$`(?P<latex>[^`]*)`\$")


def _pieces(line: str) -> Iterator[tuple[str, str]]:
    """``line`` cut into ``("code", text)`` (code spans and ``$`...`$`` math, which Markdown
    leaves alone) and ``("text", text)`` pieces."""
    last = 0
    for m in re.finditer(rf"{_BACKTICK_MATH.pattern}|{_CODE.pattern}", line):
        if m.start() > last:
            yield "text", line[last:m.start()]
        yield "code", m.group()
        last = m.end()
    if last < len(line):
        yield "text", line[last:]


def _lines(markdown: str) -> Iterator[tuple[bool, str]]:
    """``(in_fence, line)`` for each line: whether it belongs to a fenced code block."""
    fence = None
    for line in markdown.split("\n"):
        opened = re.match(r"\s*(```+|~~~+)", line)
        if fence is None and opened:
            fence = opened.group(1)
            yield True, line
        elif fence is not None:
            if line.strip().startswith(fence) and not line.strip()[len(fence):].strip():
                fence = None
            yield True, line
        else:
            yield False, line


def github_math(markdown: str) -> str:
    """``markdown`` with each math span written by :func:`inline_math`, and display math
    (``$$...$$`` on lines of its own) by :func:`display_math`; code is left as it is."""
    out: list[str] = []
    display: list[str] | None = None
    indent = ""
    for fenced, line in _lines(markdown):
        if fenced and display is None:
            out.append(line)
            continue
        if display is None and line.strip().startswith("$$"):
            indent, display = line[: len(line) - len(line.lstrip())], []
        if display is not None:
            display.append(line.strip())
            body = "\n".join(display)
            if len(body) >= 4 and body.endswith("$$"):
                out += [indent + row for row in display_math(body[2:-2].strip()).split("\n")]
                display = None
            continue
        out.append("".join(text if kind == "code" else _inline_spans(text) for kind, text in _pieces(line)))
    if display is not None:  # a $$ never closed: not math
        out += [indent + row for row in display]
    return "\n".join(out)


def _inline_spans(text: str) -> str:
    parts = split_inline_math(text)
    if len(parts) % 2 == 0 or "$$" in text:  # a $ left open, or display math within a line: as written
        return text
    return "".join(p if k % 2 == 0 else inline_math(p) for k, p in enumerate(parts))


def math_spans(markdown: str) -> list[MathSpan]:
    """Every math span of a Markdown text, as GitHub would find it: ```` ```math ```` blocks,
    ``$`...`$`` and ``$...$`` (outside code)."""
    spans: list[MathSpan] = []
    block: list[str] | None = None
    for fenced, line in _lines(markdown):
        if fenced:
            if block is None and re.match(r"\s*```+\s*math\s*$", line):
                block = []
            elif block is not None and re.match(r"\s*```+\s*$", line):
                spans.append(MathSpan("block", "\n".join(block)))
                block = None
            elif block is not None:
                block.append(line.strip())
            continue
        for kind, text in _pieces(line):
            if kind == "code":
                if m := _BACKTICK_MATH.fullmatch(text):
                    spans.append(MathSpan("backtick", m["latex"]))
                continue
            parts = split_inline_math(text)
            spans += [MathSpan("dollar", p) for p in parts[1::2]] if len(parts) % 2 else []
    return spans
