"""Reports: Markdown per paper, the index, and the lock file, written atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..claims.engine import Context, Result
from ..claims.lock import lock_json
from .markdown import PAPER_REPORTS, render_index, render_paper

__all__ = ["render_reports", "write_reports"]


def render_reports(results: Sequence[Result], context: Context) -> dict[str, str]:
    """Every report file's text, by name relative to the reports folder."""
    papers = sorted({r.claim.paper for r in results}, key=list(PAPER_REPORTS).index)
    transcriptions = {p: context.paper(p) for p in papers if p in ("BB83", "BD85")}
    files = {"index.md": render_index(results, {p: t.title for p, t in transcriptions.items()})}
    for paper in papers:
        files[PAPER_REPORTS[paper]] = render_paper(paper, results, transcriptions.get(paper))
    files["claims.json"] = lock_json(results)
    return files


def write_reports(out_dir: Path, files: Mapping[str, str | bytes]) -> None:
    """Write ``files`` into ``out_dir`` so that an interruption leaves each file
    either as it was or complete: each is written to a temporary file in the
    same folder, flushed, and renamed over the old one.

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
            with os.fdopen(fd, "wb") as handle:
                handle.write(content.encode("utf-8") if isinstance(content, str) else content)
                handle.flush()
                os.fsync(handle.fileno())
            staged.append((name, Path(tmp)))
        for name, tmp in staged:
            os.replace(tmp, out_dir / name)
        staged.clear()
    finally:
        for _, tmp in staged:
            tmp.unlink(missing_ok=True)
