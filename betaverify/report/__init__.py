"""Reports: Markdown per paper, the index, and the lock file, written atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..claims.engine import Context, Result
from ..claims.lock import lock_json
from .figures import Figure, collect_figures, render_png
from .html import render_html
from .markdown import PAPER_REPORTS, render_index, render_paper

__all__ = ["collect_figures", "render_reports", "write_reports"]


def render_reports(
    results: Sequence[Result], context: Context, figures: Sequence[Figure] = ()
) -> dict[str, str | bytes]:
    """Every report file's content, by name relative to the reports folder."""
    papers = sorted({r.claim.paper for r in results} | {f.paper for f in figures}, key=list(PAPER_REPORTS).index)
    transcriptions = {p: context.paper(p) for p in papers if p in ("BB83", "BD85")}
    files: dict[str, str | bytes] = {
        "index.md": render_index(results, {p: t.title for p, t in transcriptions.items()}, figures)
    }
    for paper in papers:
        files[PAPER_REPORTS[paper]] = render_paper(paper, results, transcriptions.get(paper), figures)
    files["claims.json"] = lock_json(results)
    for fig in figures:
        files[f"figures/{fig.name}.png"] = render_png(fig.draw())
    documents = {name: text for name, text in files.items() if name.endswith(".md")}
    images = {name: data for name, data in files.items() if name.endswith(".png")}
    files["index.html"] = render_html(documents, images)
    return files


def write_reports(out_dir: Path, files: Mapping[str, str | bytes], prune: Sequence[str] = ()) -> None:
    """Write ``files`` into ``out_dir`` so that an interruption leaves each file
    either as it was or complete: all are first written to temporary files in
    their folders and flushed, then renamed over the old ones. Files in the
    ``prune`` subfolders that ``files`` no longer contains are removed last.

    Raises:
        OSError: if the folder cannot be created or written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    staged: list[tuple[str, Path]] = []
    try:
        for name, content in files.items():
            target = out_dir / name
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
            os.chmod(tmp, 0o644)  # mkstemp makes 0600; reports are for everyone to read
            with os.fdopen(fd, "wb") as handle:
                handle.write(content.encode("utf-8") if isinstance(content, str) else content)
                handle.flush()
                os.fsync(handle.fileno())
            staged.append((name, Path(tmp)))
        for name, tmp in staged:
            os.replace(tmp, out_dir / name)
        staged.clear()
        for folder in prune:  # files a previous run wrote that this run no longer produces
            for old in sorted((out_dir / folder).glob("*")):
                if old.is_file() and f"{folder}/{old.name}" not in files:
                    old.unlink()
    finally:
        for _, tmp in staged:
            tmp.unlink(missing_ok=True)
