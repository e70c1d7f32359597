"""Progress of the long stages of a command (claims checked, figures drawn, mutants run).

On a terminal, a ``tqdm`` bar on stderr, cleared when the stage ends. Elsewhere (a log, a
pipe, CI) a plain line each tenth of the way, ``betaverify: claims 40/194 (21 s)``, so a
run of minutes shows that it moves without a bar's carriage returns in the log.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["PLAIN_LINES", "Progress", "progress"]

#: Plain lines a stage prints when not on a terminal (the last at ``total/total``).
PLAIN_LINES = 10


class Progress:
    """``total`` items of a stage named ``stage``; :meth:`step` after each one is done."""

    def __init__(self, stage: str, total: int, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.stage, self.total, self.done = stage, int(total), 0
        self.started = time.monotonic()
        self.bar = None
        if self.total > 0 and self.stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, desc=stage, file=self.stream, leave=False, dynamic_ncols=True)

    def step(self, label: str = "") -> None:
        """One more item done; ``label`` names it on the bar."""
        self.done += 1
        if self.bar is not None:
            self.bar.set_postfix_str(label, refresh=False)
            self.bar.update(1)
        elif self.done * PLAIN_LINES // self.total > (self.done - 1) * PLAIN_LINES // self.total:
            seconds = time.monotonic() - self.started
            self.stream.write(f"betaverify: {self.stage} {self.done}/{self.total} ({seconds:.0f} s)\n")
            self.stream.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


@contextmanager
def progress(stage: str, total: int, stream=None) -> Iterator[Progress]:
    """A :class:`Progress` for the ``with`` block, closed (its bar cleared) when it ends."""
    shown = Progress(stage, total, stream)
    try:
        yield shown
    finally:
        shown.close()
