"""The coverage map of the papers: ``papers/coverage.<paper>.toml`` and ``reports/coverage.md``.

The map walks a paper in order and lists every printed statement (numbered equation,
program, procedure, operation count, table, figure, caption, footnote, the abstract and
the conclusions, and every sentence asserting a mathematical property) with either the
claim ids that decide it or the reason it is not a claim. It is data, like the
transcriptions: a statement is located by its section and a few words (the equation
number, or the first words of the sentence), never by its prose. Layout::

    [coverage]
    paper = "BB83"
    sections = ["Abstract", "1", "2"]     # paper order, for the report
    equations = ["E1", "E2"]              # every numbered equation the paper prints
    procedures = ["P1"]                   # every program / procedure it prints

    [[statement]]
    section = "3"
    kind = "equation"                     # one of KINDS
    label = "E7"                          # optional: equation / program / procedure label(s)
    at = "b_1(u) = u^3/6"                 # the first few words (at most MAX_WORDS)
    claims = ["BB83:E7"]                  # or: not_a_claim = "definition"

``label`` may name a range (``E3-E5``) or several labels separated by commas.
:func:`render_coverage` writes the report; :func:`load_coverage` validates a file.
"""

from __future__ import annotations

import re
import tomllib
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..claims.transcription import Transcription
from .markdown import PAPER_REPORTS, anchor

__all__ = [
    "KINDS",
    "MAX_WORDS",
    "Coverage",
    "CoverageError",
    "Statement",
    "expand_labels",
    "load_coverage",
    "numbered_labels",
    "printed_labels",
    "reason_category",
    "render_coverage",
]

KINDS = (
    "abstract",
    "equation",
    "program",
    "procedure",
    "count",
    "table",
    "figure",
    "caption",
    "footnote",
    "conclusion",
    "property",
    "prose",
)
#: A locator is the first few words of a sentence, never the sentence.
MAX_WORDS = 9
PAPERS = ("BB83", "BD85")


class CoverageError(ValueError):
    """A coverage file is missing or malformed."""


@dataclass(frozen=True)
class Statement:
    """One printed statement of a paper and what decides it."""

    index: int
    section: str
    kind: str
    at: str
    label: str
    claims: tuple[str, ...]
    not_a_claim: str

    @property
    def labels(self) -> list[str]:
        return expand_labels(self.label)


@dataclass(frozen=True)
class Coverage:
    """The coverage map of one paper."""

    paper: str
    file: str
    sections: tuple[str, ...]
    equations: tuple[str, ...]
    procedures: tuple[str, ...]
    statements: tuple[Statement, ...]

    def labels(self) -> set[str]:
        """Every equation / program / procedure label some statement names."""
        return {label for s in self.statements for label in s.labels}

    def claim_ids(self) -> set[str]:
        return {c for s in self.statements for c in s.claims}


_RANGE = re.compile(r"^([A-Za-z]+)(\d+)\s*-\s*\1?(\d+)$")


def expand_labels(text: str) -> list[str]:
    """``"E3-E5"`` -> ``["E3", "E4", "E5"]``; ``"E11, E12"`` -> ``["E11", "E12"]``; other labels as they are."""
    out: list[str] = []
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        m = _RANGE.match(part)
        if m and int(m[2]) < int(m[3]):
            out += [f"{m[1]}{k}" for k in range(int(m[2]), int(m[3]) + 1)]
        else:
            out.append(part)
    return out


_NUMBERED = re.compile(r"\b(E\d+)(?:\s*-\s*(E?\d+))?\b")


def numbered_labels(transcription: Transcription) -> set[str]:
    """The equation numbers (``E<n>``) the transcription's entry labels name, ranges expanded."""
    found: set[str] = set()
    for entry in transcription:
        for m in _NUMBERED.finditer(entry.label):
            found.update(expand_labels(m[0].replace(" ", "")))
    return found


_PROGRAM = re.compile(r"\bP\d+\b")
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def printed_labels(transcription: Transcription) -> set[str]:
    """The labels of numbered items the transcription names: equation numbers
    (:func:`numbered_labels`), programs (``P<n>``) and the printed procedures (the
    label of an entry with procedures, when it is a procedure name)."""
    found = numbered_labels(transcription)
    for entry in transcription:
        found.update(_PROGRAM.findall(entry.label))
        if entry.procedures and _IDENTIFIER.match(entry.label):
            found.add(entry.label)
    return found


def _read(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CoverageError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise CoverageError(f"{path}: malformed ({exc})") from None


def _strings(where: str, value: object) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
        raise CoverageError(f"{where}: must be a list of non-empty strings")
    return tuple(v.strip() for v in value)


def load_coverage(papers_dir: Path | str, paper: str) -> Coverage:
    """Load and validate ``papers_dir/coverage.<paper>.toml``.

    Raises:
        CoverageError: naming the file, the statement and the rule it breaks.
    """
    path = Path(papers_dir) / f"coverage.{paper.lower()}.toml"
    data = _read(path)
    head = data.get("coverage")
    if not isinstance(head, dict) or head.get("paper") != paper:
        raise CoverageError(f"{path}: needs a [coverage] table with paper = {paper!r}")
    unknown = set(data) - {"coverage", "statement"}
    if unknown:
        raise CoverageError(f"{path}: unknown table(s) {', '.join(sorted(unknown))}")
    sections = _strings(f"{path}: coverage.sections", head.get("sections", []))
    equations = _strings(f"{path}: coverage.equations", head.get("equations", []))
    procedures = _strings(f"{path}: coverage.procedures", head.get("procedures", []))
    rows = data.get("statement", [])
    if not isinstance(rows, list) or not rows:
        raise CoverageError(f"{path}: needs [[statement]] entries")
    statements = []
    for k, row in enumerate(rows, 1):
        here = f"{path}: statement {k}"
        if not isinstance(row, dict):
            raise CoverageError(f"{here}: must be a table")
        extra = set(row) - {"section", "kind", "at", "label", "claims", "not_a_claim"}
        if extra:
            raise CoverageError(f"{here}: unknown key(s) {', '.join(sorted(extra))}")
        for key in ("section", "kind", "at"):
            if not isinstance(row.get(key), str) or not row[key].strip():
                raise CoverageError(f"{here}: needs a non-empty string {key!r}")
        if row["kind"] not in KINDS:
            raise CoverageError(f"{here}: kind {row['kind']!r} is not one of {', '.join(KINDS)}")
        if sections and row["section"] not in sections:
            raise CoverageError(f"{here}: section {row['section']!r} is not in coverage.sections")
        if len(row["at"].split()) > MAX_WORDS:
            raise CoverageError(f"{here}: locator {row['at']!r} has more than {MAX_WORDS} words (a locator, not the prose)")
        claims = _strings(f"{here}: claims", row["claims"]) if "claims" in row else ()
        reason = row.get("not_a_claim", "")
        if not isinstance(reason, str):
            raise CoverageError(f"{here}: not_a_claim must be a string (the reason)")
        if bool(claims) == bool(reason.strip()):
            raise CoverageError(f"{here} ({row['at']!r}): give either claims = [...] or not_a_claim = \"reason\", not both or neither")
        label = row.get("label", "")
        if not isinstance(label, str):
            raise CoverageError(f"{here}: label must be a string")
        statements.append(
            Statement(k, row["section"].strip(), row["kind"], row["at"].strip(), label.strip(), claims, reason.strip())
        )
    return Coverage(paper, str(path), sections, equations, procedures, tuple(statements))


def reason_category(reason: str) -> str:
    """The kind of a not-a-claim reason: its text up to the first ``;``, ``(`` or ``,``."""
    return re.split(r"[;(,]", reason, maxsplit=1)[0].strip()


def _claim_cell(ids: Iterable[str], verdicts: Mapping[str, str]) -> str:
    parts = []
    for cid in ids:
        paper = cid.split(":", 1)[0]
        link = f"[{cid}]({PAPER_REPORTS.get(paper, 'index.md')}#{anchor(cid)})"
        parts.append(f"{link} ({verdicts[cid]})" if cid in verdicts else link)
    return ", ".join(parts)


def _escape(text: str) -> str:
    return text.replace("|", "&#124;").replace("$", r"\$")


def render_coverage(maps: Sequence[Coverage], verdicts: Mapping[str, str] | None = None) -> str:
    """``reports/coverage.md``: per paper, the counts per section and the map itself.

    Args:
        maps: the coverage maps, in paper order.
        verdicts: claim id -> verdict, to show beside each claim (optional).
    """
    verdicts = dict(verdicts or {})
    lines = [
        "# Coverage of the printed statements",
        "",
        "Generated by `betaverify report` from `papers/coverage.<paper>.toml`. Every printed statement "
        "of both papers (numbered equations, programs, procedures, operation counts, tables, figures and "
        "captions, footnotes, the abstract and the conclusions, and every sentence asserting a property) "
        "maps to the claims that decide it, or to the reason it is not a claim. A statement is located by "
        "its section and its first words, not quoted. Do not edit by hand.",
        "",
        "| paper | statements | mapped to claims | not a claim |",
        "|---|---|---|---|",
    ]
    for cov in maps:
        mapped = sum(1 for s in cov.statements if s.claims)
        lines.append(f"| {cov.paper} | {len(cov.statements)} | {mapped} | {len(cov.statements) - mapped} |")
    lines.append("")
    for cov in maps:
        order = list(cov.sections) + [s.section for s in cov.statements if s.section not in cov.sections]
        by_section: dict[str, list[Statement]] = {}
        for s in cov.statements:
            by_section.setdefault(s.section, []).append(s)
        lines += [f"## {cov.paper}", "", "| section | statements | mapped to claims | not a claim | reasons |",
                  "|---|---|---|---|---|"]
        for section in dict.fromkeys(order):
            rows = by_section.get(section, [])
            if not rows:
                continue
            mapped = sum(1 for s in rows if s.claims)
            why = Counter(reason_category(s.not_a_claim) for s in rows if s.not_a_claim)
            shown = ", ".join(f"{r} {n}" for r, n in why.most_common())
            lines.append(f"| §{section} | {len(rows)} | {mapped} | {len(rows) - mapped} | {_escape(shown)} |")
        reasons = Counter(reason_category(s.not_a_claim) for s in cov.statements if s.not_a_claim)
        lines += ["", "Reasons for \"not a claim\": " + "; ".join(f"{r} ({n})" for r, n in reasons.most_common()) + ".", ""]
        lines += ["| § | kind | label | statement (first words) | claims / reason |", "|---|---|---|---|---|"]
        for s in cov.statements:
            decided = _claim_cell(s.claims, verdicts) if s.claims else f"not a claim: {_escape(s.not_a_claim)}"
            lines.append(f"| {s.section} | {s.kind} | {_escape(s.label)} | {_escape(s.at)} | {decided} |")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
