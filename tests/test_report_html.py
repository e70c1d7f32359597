"""``reports/index.html`` (issue #31): figures linked as the files beside it, not embedded; each
with its id and caption; the page within its size budget; its links resolve.

The page's look at 1280 px (no sideways scrolling) is checked in a browser by
``experiments/check_index_html.py``."""

from __future__ import annotations

import struct
import zlib
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from betaverify.claims import Claim, Context, holds
from betaverify.claims.engine import Result
from betaverify.report import render_reports
from betaverify.report.figures import Figure
from betaverify.report.html import PAGE_BUDGET, render_html, within_budget

from .conftest import ROOT

REPORTS = ROOT / "reports"


class _Elements(HTMLParser):
    """Every element's tag and attributes, and the text inside each ``<figure>``, in order."""

    def __init__(self, page: str):
        super().__init__(convert_charrefs=True)
        self.elements: list[tuple[str, dict[str, str]]] = []
        self.figures: list[dict] = []
        self._open: dict | None = None
        self.feed(page)
        self.close()

    def handle_starttag(self, tag, attrs):
        attributes = {k: v or "" for k, v in attrs}
        self.elements.append((tag, attributes))
        if tag == "figure":
            self._open = {"imgs": [], "captions": 0, "text": ""}
        elif self._open is not None and tag == "img":
            self._open["imgs"].append(attributes)
        elif self._open is not None and tag == "figcaption":
            self._open["captions"] += 1

    def handle_endtag(self, tag):
        if tag == "figure" and self._open is not None:
            self.figures.append(self._open)
            self._open = None

    def handle_data(self, data):
        if self._open is not None:
            self._open["text"] += data


def _png(width: int, height: int, padding: int = 0) -> bytes:
    """A PNG header of the given size; ``padding`` bytes after it stand for the image data."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    chunk = struct.pack(">I", len(ihdr)) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    return b"\x89PNG\r\n\x1a\n" + chunk + bytes(padding)


FIGURES = [
    Figure("beyond-wide", "BEYOND", "5", "BEYOND:A", "A wide figure: the curve for $\\beta_1 = 2$ and *its* tangent.",
           draw=lambda: None),
    Figure("beyond-tall", "BEYOND", "6", "", "A tall figure of section 6, with no claim.", draw=lambda: None),
]


def _page(images: dict[str, bytes] | None = None) -> str:
    """``index.html`` as ``betaverify report`` writes it, for two claims and the two figures."""
    results = [Result(Claim(f"BEYOND:{c}", section=s, label=c, title="t", uses=(),
                            check=lambda ctx: holds("m", "s")), holds("m", "fine"), 0.0)
               for c, s in (("A", "5"), ("B", "6"))]
    if images is None:
        images = {FIGURES[0].file: _png(1155, 352), FIGURES[1].file: _png(704, 792)}
    files = render_reports(results, Context(ROOT / "tests" / "no-papers-here"), FIGURES, images)
    return files["index.html"]


def test_figures_are_linked_files_with_their_id_and_caption_in_the_gallery_and_the_report():
    page = _page()
    assert "data:image" not in page and "base64" not in page
    parsed = _Elements(page)
    srcs = [a["src"] for tag, a in parsed.elements if tag == "img"]
    assert sorted(srcs) == sorted(f.file for f in FIGURES for _ in ("gallery", "report"))
    for src in srcs:  # relative to the page, so the committed figures/ folder beside it serves them
        parts = urlsplit(src)
        assert not parts.scheme and not parts.netloc and not src.startswith("/") and ".." not in src, src
    assert len(parsed.figures) == 2 * len(FIGURES)
    for fig in FIGURES:
        shown = [f for f in parsed.figures if [i["src"] for i in f["imgs"]] == [fig.file]]
        assert len(shown) == 2, fig.name  # once in the index's gallery, once in its report
        for f in shown:
            assert f["captions"] == 1
            assert fig.name in f["text"]
            assert fig.caption.split(":")[0] in " ".join(f["text"].split())
    # A click on an image opens it at full size; its box is the PNG's size before it loads.
    links = {a["href"] for tag, a in parsed.elements if tag == "a" and "href" in a}
    assert {f.file for f in FIGURES} <= links
    sizes = {(a["src"], a.get("width"), a.get("height")) for tag, a in parsed.elements if tag == "img"}
    assert sizes == {(FIGURES[0].file, "1155", "352"), (FIGURES[1].file, "704", "792")}
    # The gallery's id links go to the figures in the page, and its math is MathML.
    ids = {a["id"] for _, a in parsed.elements if "id" in a}
    for fig in FIGURES:
        assert f"#fig-{fig.name}" in links and f"fig-{fig.name}" in ids
    assert "<math" in page.split('<div class="gallery"')[1].split("</div>")[0]
    assert "$" not in page


def test_the_page_does_not_grow_with_its_figures_and_is_the_same_on_every_run():
    small = _page()
    heavy = _page({FIGURES[0].file: _png(1155, 352, padding=3 * PAGE_BUDGET),
                   FIGURES[1].file: _png(704, 792, padding=3 * PAGE_BUDGET)})
    assert heavy == small == _page()
    assert within_budget(heavy)


def test_the_budget_counts_utf8_bytes():
    assert PAGE_BUDGET == 2 * 2**20
    assert within_budget("a" * PAGE_BUDGET) and not within_budget("a" * (PAGE_BUDGET + 1))
    # MathML is full of non-ASCII characters: two bytes each for a Greek letter.
    assert within_budget("β" * (PAGE_BUDGET // 2)) and not within_budget("β" * (PAGE_BUDGET // 2 + 1))
    assert within_budget(b"x" * PAGE_BUDGET) and not within_budget(b"x" * (PAGE_BUDGET + 1))


def test_what_is_wider_than_the_column_scrolls_in_its_own_box():
    page = render_html({"index.md": "| a | b |\n|---|---|\n| $x$ | `y` |\n\n```\ncode\n```\n"}, {})
    style = page.split("<style>")[1].split("</style>")[0]
    rules = {sel.strip(): body for sel, body in (r.split("{", 1) for r in style.split("}") if "{" in r)}
    for selector in ("table", "pre", "math"):
        assert "overflow-x: auto" in rules[selector], selector
        assert "max-width: 100%" in rules[selector], selector
    assert "<script" not in page


@pytest.mark.skipif(not (REPORTS / "index.html").is_file(), reason="no committed reports")
def test_the_committed_page_is_within_budget_and_everything_it_references_exists():
    page_file = REPORTS / "index.html"
    size = page_file.stat().st_size
    assert size <= PAGE_BUDGET, f"reports/index.html is {size} bytes, over {PAGE_BUDGET}: regenerate the reports"
    page = page_file.read_text(encoding="utf-8")
    missing = []
    for tag, attrs in _Elements(page).elements:
        for key in ("src", "href"):
            target = attrs.get(key)
            if target is None or target.startswith("#"):
                continue
            parts = urlsplit(target)
            if parts.scheme or parts.netloc:
                assert parts.scheme in ("http", "https", "mailto"), f"<{tag} {key}={target[:40]!r}>"
                continue
            path = (REPORTS / unquote(parts.path)).resolve()
            if not path.is_relative_to(REPORTS.resolve()) or not path.is_file():
                missing.append(f"<{tag} {key}={target!r}>")
    assert missing == []


def test_display_math_blocks_become_mathml():
    # The Markdown reports write display math as GitHub's ```math fence (report/math_markdown.py);
    # on the page it is MathML, not a code block.
    page = render_html({"a.md": "before\n\n```math\n\\frac{1}{2} \\\\ x\n```\n\nafter"}, {})
    assert '<math xmlns="http://www.w3.org/1998/Math/MathML" display="block">' in page and "<mfrac>" in page
    assert "<pre>" not in page and "```" not in page
