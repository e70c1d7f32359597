"""Writing the commands' output files: checked before the work, written whole or not at all.

Only the standard library is imported here: starting the CLI must not import JAX.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path

__all__ = ["check_destination", "write_atomic"]


def check_destination(option: str, path: str | os.PathLike, suffixes: Sequence[str]) -> Path:
    """``path`` as a file the command can write, checked before a long computation so
    that a typo in the folder does not cost the run: its suffix one of ``suffixes``, its
    folder an existing folder, and not itself a folder.

    Raises:
        ValueError: naming ``option``, the path and what is wrong.
    """
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise ValueError(f"{option} {path}: the file is written as {' or '.join(suffixes)}, not {path.suffix or 'no suffix'!r}")
    folder = path.parent
    if not folder.exists():
        raise ValueError(f"cannot write {path}: No such file or directory")
    if not folder.is_dir():
        raise ValueError(f"cannot write {path}: Not a directory")
    if path.is_dir():
        raise ValueError(f"cannot write {path}: Is a directory")
    return path


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via a temporary file in the same folder and a rename,
    so a failure (disk full, interruption) leaves no half-written file behind.

    Raises:
        OSError: if the folder cannot be written.
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; an output file is for everyone to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
