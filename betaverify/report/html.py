"""``reports/index.html``: every report in one self-contained page.

The Markdown reports are converted with markdown-it-py; their ``$...$`` and
``$$...$$`` math is pre-rendered to MathML with latex2mathml (browsers render
MathML natively, so nothing is fetched at view time); figures are embedded as
``data:`` URIs; links between the Markdown files become links within the page.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Mapping, Sequence

from latex2mathml.converter import convert as latex_to_mathml
from markdown_it import MarkdownIt

__all__ = ["render_html"]

_DISPLAY = re.compile(r"\$\$(.+?)\$\$", re.S)
_INLINE = re.compile(r"(?<![\\$])\$(?!\$)(.+?)(?<![\\])\$")
_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto; padding: 0 1rem; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.5rem 0; display: block; overflow-x: auto; }
td, th { border: 1px solid #ccc; padding: 0.25rem 0.5rem; vertical-align: top; }
img { max-width: 100%; }
section.report { border-top: 3px solid #444; margin-top: 3rem; }
code { background: #f4f4f4; padding: 0 0.2rem; }
math { font-size: 1.15em; }
"""


def _math(latex: str, display: bool) -> str:
    try:
        return latex_to_mathml(latex.strip(), display="block" if display else "inline")
    except Exception:  # latex2mathml does not know every macro: show the source rather than fail
        return f"<code>{html.escape(latex)}</code>"


def _convert(markdown: str, images: Mapping[str, bytes], documents: Sequence[str]) -> str:
    rendered: list[str] = []

    def stash(value: str) -> str:
        rendered.append(value)
        return f"MATHSTASH{len(rendered) - 1}X"

    text = _DISPLAY.sub(lambda m: stash(_math(m.group(1), True)), markdown)
    text = _INLINE.sub(lambda m: stash(_math(m.group(1), False)), text)
    out = MarkdownIt("commonmark", {"html": True}).enable("table").render(text)
    out = re.sub(r"MATHSTASH(\d+)X", lambda m: rendered[int(m.group(1))], out)
    for name in documents:  # links between report files become in-page links
        out = out.replace(f'href="{name}#', 'href="#').replace(f'href="{name}"', f'href="#doc-{name}"')
    for name, data in images.items():
        uri = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
        out = out.replace(f'src="{name}"', f'src="{uri}"')
    return out


def render_html(documents: Mapping[str, str], images: Mapping[str, bytes]) -> str:
    """One HTML page holding ``documents`` (Markdown by file name, index first)
    with ``images`` (PNG bytes by relative path) embedded."""
    names = list(documents)
    body = [
        f'<section class="report" id="doc-{html.escape(name)}">\n{_convert(text, images, names)}</section>'
        for name, text in documents.items()
    ]
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<title>betaverify reports</title>\n<style>" + _STYLE + "</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
