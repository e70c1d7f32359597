"""Reports: Markdown per paper, the index, and the lock file, written atomically."""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from ..claims.engine import Context, Result
from ..claims.lock import lock_json
from .coverage import PAPERS as COVERAGE_PAPERS
from .coverage import load_coverage, render_coverage
from .figures import Figure, collect_figures, render_png, rendering_difference
from .html import render_html
from .markdown import PAPER_REPORTS, render_index, render_paper

__all__ = [
    "collect_figures",
    "previous_figures",
    "render_coverage_page",
    "render_figures",
    "render_reports",
    "settle_figures",
    "write_reports",
]

BEYOND_TITLE = "Beyond the papers: new results proved with the same exact machinery"


def render_figures(figures: Sequence[Figure], previous: Mapping[str, bytes] | None = None,
                   progress: Callable[[Figure], None] | None = None) -> dict[str, bytes]:
    """The PNG of each figure, by name relative to the reports folder
    (``figures/<name>.png``); ``progress(figure)`` is called after each is drawn.

    ``previous`` holds PNGs written before (as :func:`previous_figures` reads them);
    a figure whose fresh rendering shows no
    :func:`~betaverify.report.figures.rendering_difference` from its previous PNG
    keeps those bytes, so regenerating on another machine changes nothing.
    """
    fresh = {}
    for fig in figures:
        fresh[fig.name] = render_png(fig.draw())
        if progress:
            progress(fig)
    return settle_figures(figures, fresh, previous)


def settle_figures(figures: Sequence[Figure], fresh: Mapping[str, bytes],
                   previous: Mapping[str, bytes] | None = None) -> dict[str, bytes]:
    """:func:`render_figures`'s result from the fresh PNGs by figure name: each keeps its
    previous PNG where the two show no rendering difference."""
    previous = previous or {}
    images = {}
    for fig in figures:
        before = previous.get(fig.file)
        new = fresh[fig.name]
        images[fig.file] = before if before is not None and not rendering_difference(before, new) else new
    return images


def previous_figures(out_dir: Path) -> dict[str, bytes]:
    """The PNGs in ``out_dir/figures``, by name relative to ``out_dir`` (none if
    the folder does not exist)."""
    folder = Path(out_dir) / "figures"
    return {f"figures/{p.name}": p.read_bytes() for p in sorted(folder.glob("*.png"))} if folder.is_dir() else {}


def render_reports(
    results: Sequence[Result], context: Context, figures: Sequence[Figure] = (),
    images: Mapping[str, bytes] | None = None,
) -> dict[str, str | bytes]:
    """Every report file's content, by name relative to the reports folder.

    ``images`` are the figures' PNGs as :func:`render_figures` gives them; when
    not given, they are rendered here.
    """
    papers = sorted({r.claim.paper for r in results} | {f.paper for f in figures}, key=list(PAPER_REPORTS).index)
    transcriptions = {p: context.paper(p) for p in papers if p in ("BB83", "BD85")}
    titles = {p: t.title for p, t in transcriptions.items()}
    titles["BEYOND"] = BEYOND_TITLE
    files: dict[str, str | bytes] = {"index.md": render_index(results, titles, figures)}
    for paper in papers:
        files[PAPER_REPORTS[paper]] = render_paper(
            paper, results, transcriptions.get(paper), figures, title=titles.get(paper, ""),
            preamble=_summaries(results, paper),
        )
    coverage = render_coverage_page(results, context)
    if coverage is not None:
        files["coverage.md"] = coverage
        files["index.md"] += COVERAGE_LINK
    files["claims.json"] = lock_json(results)
    images = render_figures(figures) if images is None else images
    pngs = {fig.file: images[fig.file] for fig in figures}
    files.update(pngs)
    documents = {name: text for name, text in files.items() if name.endswith(".md")}
    files["index.html"] = render_html(documents, pngs)
    return files


COVERAGE_LINK = (
    "\n## Coverage\n\nEvery printed statement of both papers, mapped to the claims that decide it or to the "
    "reason it is not a claim: [coverage.md](coverage.md).\n"
)


def render_coverage_page(results: Sequence[Result], context: Context) -> str | None:
    """``coverage.md`` from ``papers/coverage.<paper>.toml`` (None when the papers folder has no map)."""
    maps = [load_coverage(context.papers_dir, p) for p in COVERAGE_PAPERS
            if (Path(context.papers_dir) / f"coverage.{p.lower()}.toml").is_file()]
    if not maps:
        return None
    verdicts = {r.claim.id: r.outcome.verdict.value for r in results if r.outcome}
    return render_coverage(maps, verdicts)


def _summaries(results: Sequence[Result], paper: str) -> str:
    """The ``SUMMARY`` strings of the modules that registered the paper's claims
    (used for the theorem summary at the top of ``beyond.md``)."""
    files = sorted({r.claim.module for r in results if r.claim.paper == paper})
    modules = {getattr(m, "__file__", None): m for m in list(sys.modules.values())}
    texts = [getattr(modules.get(f), "SUMMARY", "") for f in files]
    return "\n\n".join(t.strip() for t in texts if isinstance(t, str) and t.strip())


def write_reports(out_dir: Path, files: Mapping[str, str | bytes], prune: Sequence[str] = ()) -> None:
    """Write ``files`` into ``out_dir`` so that an interruption leaves each file
    either as it was or complete: all are first written to temporary files in
    their folders and flushed, then renamed over the old ones. Should a rename
    fail after others succeeded, the replaced files are restored from hard-link
    backups, so the folder keeps the previous set rather than a mix. Files in the
    ``prune`` subfolders that ``files`` no longer contains are removed last.

    Raises:
        OSError: if the folder cannot be created or written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    staged: list[tuple[str, Path]] = []
    backups: list[tuple[Path, Path | None]] = []  # (target, its previous content or None: it is new)
    try:
        for name, content in files.items():
            target = out_dir / name
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
            staged.append((name, Path(tmp)))  # before writing: a failed write must not leave it behind
            os.chmod(tmp, 0o644)  # mkstemp makes 0600; reports are for everyone to read
            with os.fdopen(fd, "wb") as handle:
                handle.write(content.encode("utf-8") if isinstance(content, str) else content)
                handle.flush()
                os.fsync(handle.fileno())
        try:
            for name, tmp in staged:
                target = out_dir / name
                backup = None
                if target.is_file():
                    backup = target.with_name(f".{target.name}.{os.getpid()}.previous")
                    backup.unlink(missing_ok=True)
                    try:
                        os.link(target, backup)
                    except OSError:  # a file system without hard links
                        shutil.copy2(target, backup)
                backups.append((target, backup))
                os.replace(tmp, target)
        except BaseException:
            for target, backup in reversed(backups):  # put the previous set back
                if backup is not None:
                    os.replace(backup, target)
                else:
                    target.unlink(missing_ok=True)
            raise
        staged.clear()
        for folder in prune:  # files a previous run wrote that this run no longer produces
            for old in sorted((out_dir / folder).glob("*")):
                if old.is_file() and f"{folder}/{old.name}" not in files:
                    old.unlink()
    finally:
        for _, tmp in staged:
            tmp.unlink(missing_ok=True)
        for _, backup in backups:  # also after a rollback: renaming a hard link onto its twin is a no-op
            if backup is not None:
                backup.unlink(missing_ok=True)
