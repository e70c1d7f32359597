"""Running checks: the context a check sees, and the results of a run."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .model import Claim, Outcome
from .transcription import Entry, Transcription, TranscriptionError, load_paper

__all__ = ["ClaimContext", "Context", "Result", "run_claims", "validate_uses"]


class Context:
    """The transcriptions, loaded once from ``papers_dir`` and shared by all checks."""

    def __init__(self, papers_dir: Path | str):
        self.papers_dir = Path(papers_dir)
        self._papers: dict[str, Transcription] = {}

    def paper(self, paper: str) -> Transcription:
        if paper not in self._papers:
            self._papers[paper] = load_paper(self.papers_dir, paper)
        return self._papers[paper]

    def for_claim(self, item: Claim) -> ClaimContext:
        return ClaimContext(self, item)


class ClaimContext:
    """What one check sees: only the entries its claim declares in ``uses``.

    Keeping a check to its declared entries makes ``uses`` exact, so a change to
    an entry is known to reach exactly the claims that list it.
    """

    def __init__(self, context: Context, item: Claim):
        self._context = context
        self.claim = item

    @property
    def transcription(self) -> Transcription:
        paper = self.claim.paper if self.claim.paper != "BEYOND" else "BB83"
        return self._context.paper(paper)

    def entry(self, key: str, paper: str | None = None) -> Entry:
        """The transcribed entry ``key`` (of this claim's paper unless ``paper`` is given).

        Raises:
            KeyError: if the claim does not list ``key`` (or ``PAPER:key``) in ``uses``.
            TranscriptionError: if the paper has no such entry.
        """
        qualified = key if paper is None else f"{paper}:{key}"
        if qualified not in self.claim.uses:
            raise KeyError(f"claim {self.claim.id} reads entry {qualified!r} without listing it in uses")
        source = self.transcription if paper is None else self._context.paper(paper)
        return source.entry(key)

    def domains(self, paper: str | None = None) -> dict[str, str]:
        """Declared symbol domains (``positive``, ``real``, ...) of the paper."""
        source = self.transcription if paper is None else self._context.paper(paper)
        return dict(source.domains)


@dataclass(frozen=True)
class Result:
    claim: Claim
    outcome: Outcome | None
    seconds: float
    error: str = ""

    @property
    def verdict(self) -> str:
        return self.outcome.verdict.value if self.outcome else "error"


def validate_uses(claims: Sequence[Claim], context: Context) -> None:
    """Every entry a claim lists must exist (so a missing transcription is an input error).

    Raises:
        TranscriptionError: naming the claim and the missing entry.
    """
    for item in claims:
        for use in item.uses:
            paper, _, key = use.rpartition(":")
            paper = paper or (item.paper if item.paper != "BEYOND" else "BB83")
            transcription = context.paper(paper)
            if key not in transcription.entries:
                raise TranscriptionError(
                    f"claim {item.id} uses entry {key!r}, which is not in the {paper} transcription ({transcription.files[0]})"
                )


def run_one(item: Claim, context: Context) -> Result:
    start = time.perf_counter()
    try:
        outcome = item.check(context.for_claim(item))
    except TranscriptionError:
        raise
    except Exception as exc:  # a failing check is reported as that claim's error, not a crash
        return Result(item, None, time.perf_counter() - start, f"{type(exc).__name__}: {exc}")
    if not isinstance(outcome, Outcome):
        return Result(item, None, time.perf_counter() - start, f"check returned {type(outcome).__name__}, not an Outcome")
    return Result(item, outcome, time.perf_counter() - start)


def run_claims(
    claims: Sequence[Claim],
    context: Context,
    progress: Callable[[int, int, Claim], None] | None = None,
) -> list[Result]:
    """Check each claim in turn.

    Raises:
        TranscriptionError: when the transcription is missing or malformed.
    """
    validate_uses(claims, context)
    results = []
    for k, item in enumerate(claims):
        if progress:
            progress(k, len(claims), item)
        results.append(run_one(item, context))
    return results


def tty_progress(stream=sys.stderr) -> Callable[[int, int, Claim], None] | None:
    """A progress line on a terminal; nothing when not a TTY."""
    if not stream.isatty():
        return None

    def show(k: int, n: int, item: Claim) -> None:
        stream.write(f"\r\x1b[K[{k + 1}/{n}] {item.id}")
        if k + 1 == n:
            stream.write("\r\x1b[K")
        stream.flush()

    return show
