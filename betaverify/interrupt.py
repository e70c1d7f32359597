"""The SIGINT handler of start-up (:func:`betaverify.launch.entry`), in a module of its own so
that both the launcher and :mod:`betaverify.cli` can name it without importing each other."""

from __future__ import annotations

import os
import sys

__all__ = ["exit_at_once"]


def exit_at_once(signum, frame) -> None:
    """SIGINT while nothing is being written: the one line, exit 130, no shutdown (:func:`betaverify.launch.entry`)."""
    os.write(2, (("\r\x1b[K" if sys.stderr.isatty() else "") + "betaverify: interrupted\n").encode())
    os._exit(130)
