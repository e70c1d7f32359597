"""``reports/index.html``: every report in one page.

The Markdown reports are converted with markdown-it-py; their ``$...$`` and
``$$...$$`` math is pre-rendered to MathML with latex2mathml (browsers render
MathML natively, so nothing is fetched at view time); links between the Markdown
files become links within the page.

Figures are linked, not embedded: their PNGs are committed in ``figures/`` beside
the page, and embedding them (twice: in the index's gallery and in the reports)
made the page ten times its :data:`PAGE_BUDGET`. Each figure of a report becomes a
``<figure>`` with its caption, and the index's row of thumbnails a gallery of
cards, each with the figure's id (a link to it in its report) and caption; a click
on an image opens the full-size PNG. No JavaScript; what is wider than the column
(long math, tables, code) scrolls in its own box, so the page never scrolls sideways.
"""

from __future__ import annotations

import html
import re
import struct
from collections.abc import Mapping, Sequence

from latex2mathml.converter import convert as latex_to_mathml
from markdown_it import MarkdownIt

__all__ = ["PAGE_BUDGET", "render_html", "within_budget"]

#: The most ``index.html`` may weigh, in bytes of UTF-8 (issue #31: 2 MB).
PAGE_BUDGET = 2 * 2**20

_DISPLAY = re.compile(r"\$\$(.+?)\$\$", re.S)
#: Display math as the Markdown reports write it for GitHub (:mod:`.math_markdown`).
_MATH_BLOCK = re.compile(r"^```math\n(.*?)\n```$", re.S | re.M)
_INLINE = re.compile(r"(?<![\\$])\$(?!\$)(.+?)(?<![\\])\$")
_STASHED = re.compile(r"(MATH|BLOCK)STASH(\d+)X")
# A report's figure as render_paper writes it: an anchor, the image, and the caption
# paragraph that starts with the figure's id.
_FIGURE = re.compile(
    r'^(?:<a id="(?P<anchor>[^"\n]+)"></a>\n\n)?'
    r"!\[(?P<name>[^\]\n]+)\]\((?P<src>[^)\s]+)\)\n\n"
    r"\*Figure (?P=name)\.\* (?P<caption>[^\n]*)$",
    re.M,
)
# The index's thumbnails, one a line: each links to its figure in a report.
_THUMBNAILS = re.compile(r'^(?:<a href="[^"\n]*"><img [^>\n]*></a>\n)+', re.M)
_THUMBNAIL = re.compile(r'<a href="(?P<href>[^"]*)"><img src="(?P<src>[^"]*)" alt="(?P<name>[^"]*)"[^>]*></a>')

_STYLE = """
html { -webkit-text-size-adjust: 100%; }
body { font-family: system-ui, sans-serif; max-width: 72rem; margin: 2rem auto; padding: 0 1rem;
  line-height: 1.45; color: #1b1b1b; overflow-wrap: break-word; }
section.report { border-top: 3px solid #444; margin-top: 3rem; }
section.report:first-of-type { border-top: 0; margin-top: 0; }
a { color: #0b57a4; }
table { border-collapse: collapse; margin: 0.5rem 0; display: block; max-width: 100%; overflow-x: auto; }
td, th { border: 1px solid #ccc; padding: 0.25rem 0.5rem; vertical-align: top; }
th { background: #f4f4f4; }
code { background: #f4f4f4; padding: 0 0.2rem; overflow-wrap: anywhere; }
pre { background: #f4f4f4; padding: 0.5rem; max-width: 100%; overflow-x: auto; }
pre code { padding: 0; overflow-wrap: normal; }
math { font-size: 1.15em; max-width: 100%; overflow-x: auto; overflow-y: hidden; }
img { max-width: 100%; height: auto; }
figure { margin: 1rem 0 1.5rem; }
figure > a { display: block; }
figure img { display: block; background: #fff; }
figcaption { font-size: 0.9rem; color: #333; margin-top: 0.4rem; }
.figure-id { font-weight: 600; color: #1b1b1b; }
figure.report-figure img { margin: 0 auto; }
figure.report-figure figcaption { max-width: 60rem; margin-left: auto; margin-right: auto; }
.gallery { display: grid; grid-template-columns: repeat(auto-fill, minmax(min(100%, 30rem), 1fr));
  gap: 1.25rem; margin: 1rem 0 2rem; }
.gallery figure { margin: 0; padding: 0.75rem; border: 1px solid #ddd; border-radius: 6px;
  min-width: 0; display: flex; flex-direction: column; }
.gallery figure > a { display: flex; align-items: center; justify-content: center;
  height: 13rem; background: #fff; }
.gallery img { max-height: 100%; width: auto; object-fit: contain; }
.gallery figcaption { font-size: 0.85rem; line-height: 1.4; }
.gallery .figure-id { display: block; font-family: ui-monospace, monospace; margin-bottom: 0.2rem; }
a:hover img { outline: 2px solid #0b57a4; }
"""


def within_budget(page: str | bytes) -> bool:
    """Whether a page (text, counted as UTF-8, or bytes) weighs at most :data:`PAGE_BUDGET` bytes."""
    return len(page.encode("utf-8") if isinstance(page, str) else page) <= PAGE_BUDGET


def _math(latex: str, display: bool) -> str:
    try:
        return latex_to_mathml(latex.strip().strip("`"), display="block" if display else "inline")  # $`...`$: GitHub's form
    except Exception:  # latex2mathml does not know every macro: show the source rather than fail
        return f"<code>{html.escape(latex)}</code>"


def _png_size(data: bytes | None) -> tuple[int, int] | None:
    """Width and height from a PNG's header (its first chunk is IHDR)."""
    if data is None or data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", data[16:24])


class _Page:
    """Conversion state shared by the documents of one page: the markdown-it parser,
    the figures' captions by name (from every report, for the index's gallery) and
    the images' sizes."""

    def __init__(self, documents: Mapping[str, str], images: Mapping[str, bytes]):
        self.md = MarkdownIt("commonmark", {"html": True}).enable("table")
        self.images = images
        self.names = list(documents)
        self.captions = {}
        for text in documents.values():
            for m in _FIGURE.finditer(text):
                self.captions.setdefault(m["name"], m["caption"])

    def _img(self, src: str, name: str) -> str:
        # Width and height let the browser reserve the image's box before it loads,
        # so the lazy images below do not make the page jump.
        size = _png_size(self.images.get(src))
        dims = f' width="{size[0]}" height="{size[1]}"' if size else ""
        src = html.escape(src)
        return (f'<a href="{src}" title="full size"><img src="{src}" alt="{html.escape(name)}"{dims}'
                ' loading="lazy"></a>')

    def _inline(self, markdown: str) -> str:
        """Markdown of one paragraph (a caption) as inline HTML, math included."""
        rendered: list[str] = []

        def stash(m: re.Match) -> str:
            rendered.append(_math(m.group(1), False))
            return f"MATHSTASH{len(rendered) - 1}X"

        return _STASHED.sub(lambda m: rendered[int(m.group(2))], self.md.renderInline(_INLINE.sub(stash, markdown)))

    def figure(self, m: re.Match) -> str:
        ident = f' id="{html.escape(m["anchor"])}"' if m["anchor"] else ""
        return (f'<figure class="report-figure"{ident}>\n{self._img(m["src"], m["name"])}\n'
                f'<figcaption><span class="figure-id">Figure {html.escape(m["name"])}.</span> '
                f"{self._inline(m['caption'])}</figcaption>\n</figure>")

    def gallery(self, block: str) -> str:
        cards = []
        for m in _THUMBNAIL.finditer(block):
            name = m["name"]
            caption = self.captions.get(name)
            cards.append(
                f'<figure>\n{self._img(m["src"], name)}\n<figcaption><a class="figure-id" '
                f'href="{html.escape(m["href"])}">{html.escape(name)}</a> '
                f'{self._inline(caption) if caption is not None else ""}</figcaption>\n</figure>'
            )
        return '<div class="gallery" id="gallery">\n' + "\n".join(cards) + "\n</div>"

    def convert(self, markdown: str) -> str:
        rendered: list[str] = []

        def stash(value: str, kind: str = "MATH") -> str:
            rendered.append(value)
            return f"{kind}STASH{len(rendered) - 1}X"

        # Figures first: their captions are converted on their own, math included.
        text = _FIGURE.sub(lambda m: stash(self.figure(m), "BLOCK"), markdown)
        text = _THUMBNAILS.sub(lambda m: stash(self.gallery(m.group(0)), "BLOCK") + "\n", text)
        text = _MATH_BLOCK.sub(lambda m: stash(_math(m.group(1), True), "BLOCK"), text)
        text = _DISPLAY.sub(lambda m: stash(_math(m.group(1), True)), text)
        text = _INLINE.sub(lambda m: stash(_math(m.group(1), False)), text)
        out = self.md.render(text)
        out = re.sub(r"<p>(BLOCKSTASH\d+X)</p>", r"\1", out)  # a figure is a block, not a paragraph
        out = _STASHED.sub(lambda m: rendered[int(m.group(2))], out)
        for name in self.names:  # links between report files become in-page links
            out = out.replace(f'href="{name}#', 'href="#').replace(f'href="{name}"', f'href="#doc-{name}"')
        return out


def render_html(documents: Mapping[str, str], images: Mapping[str, bytes]) -> str:
    """One HTML page holding ``documents`` (Markdown by file name, index first).

    Their images stay files beside the page, linked by the relative paths the
    Markdown gives (``figures/<name>.png``); ``images`` (PNG bytes by those paths)
    only give each image its width and height.
    """
    page = _Page(documents, images)
    body = [
        f'<section class="report" id="doc-{html.escape(name)}">\n{page.convert(text)}</section>'
        for name, text in documents.items()
    ]
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<title>betaverify reports</title>\n<style>" + _STYLE + "</style>\n</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
