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
        return self._context.paper(self.claim.home_paper)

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
        for paper, key in item.entries_read():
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
    *,
    jobs: int = 1,
    root: Path | None = None,
) -> list[Result]:
    """Check each claim; with ``jobs > 1``, in that many worker processes.

    Checks are independent (each reads only its transcription entries and
    derives everything else), so the results do not depend on order or on
    ``jobs``. Workers are started with ``spawn`` and collect the claims again
    from ``root``, which is then required.

    Raises:
        TranscriptionError: when the transcription is missing or malformed.
    """
    validate_uses(claims, context)
    if jobs > 1 and len(claims) > 1:
        if root is None:
            raise ValueError("running claims in parallel needs the project root to collect them in the workers")
        return _run_parallel(claims, context, progress, jobs, root)
    results = []
    for k, item in enumerate(claims):
        if progress:
            progress(k, len(claims), item)
        results.append(run_one(item, context))
    return results


_WORKER: dict = {}


def _worker_init(root: str, papers_dir: str) -> None:
    from .registry import collect

    _WORKER["claims"] = {c.id: c for c in collect(Path(root))}
    _WORKER["context"] = Context(papers_dir)


def _worker_run(claim_id: str):
    result = run_one(_WORKER["claims"][claim_id], _WORKER["context"])
    return claim_id, result.outcome, result.seconds, result.error


def _run_parallel(claims, context, progress, jobs, root) -> list[Result]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    by_id = {c.id: c for c in claims}
    done: dict[str, Result] = {}
    with ProcessPoolExecutor(
        max_workers=jobs,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_worker_init,
        initargs=(str(root), str(context.papers_dir)),
    ) as pool:
        futures = [pool.submit(_worker_run, c.id) for c in claims]
        for k, future in enumerate(as_completed(futures)):
            claim_id, outcome, seconds, error = future.result()
            done[claim_id] = Result(by_id[claim_id], outcome, seconds, error)
            if progress:
                progress(k, len(claims), by_id[claim_id])
    return [done[c.id] for c in claims]


def tty_progress(stream=sys.stderr) -> Callable[[int, int, Claim], None] | None:
    """A progress line on a terminal; nothing when not a TTY."""
    if not stream.isatty():
        return None

    def show(k: int, n: int, item: Claim) -> None:
        stream.write(f"\r\x1b[K[{k + 1}/{n}] {item.id}")  # the caller clears the line when done
        stream.flush()

    return show
