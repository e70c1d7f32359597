"""The SIGINT handler of start-up (:func:`betaverify.launch.entry`), in a module of its own so
that both the launcher and :mod:`betaverify.cli` can name it without importing each other; and
the set-up of a worker process (``--jobs``), which leaves the interrupt to its parent."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["exit_at_once", "follow_parent", "worker_pool"]


def exit_at_once(signum, frame) -> None:
    """SIGINT while nothing is being written: the one line, exit 130, no shutdown (:func:`betaverify.launch.entry`)."""
    os.write(2, (("\r\x1b[K" if sys.stderr.isatty() else "") + "betaverify: interrupted\n").encode())
    os._exit(130)


def follow_parent(poll: float = 0.5) -> None:
    """In a worker process: ignore SIGINT (a Ctrl-C reaches the whole foreground process
    group; the parent prints the one line and exits, the workers would print tracebacks) and
    exit as soon as the parent is gone (the parent's ``os._exit`` on an interrupt leaves its
    pool behind, and the workers went on checking claims with no one to read them)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll)
        os._exit(130)

    threading.Thread(target=watch, name="follow-parent", daemon=True).start()


def _follow_then(initializer: Callable, initargs: tuple) -> None:
    follow_parent()
    initializer(*initargs)


@contextmanager
def worker_pool(jobs: int, initializer: Callable, initargs: tuple = ()) -> Iterator:
    """A ``multiprocessing`` pool of ``jobs`` ``spawn`` workers that :func:`follow_parent`
    and then run ``initializer(*initargs)``. Leaving the block by an exception (a Ctrl-C's
    ``KeyboardInterrupt`` included) terminates the workers instead of waiting for the work
    queued in them, so an interrupted ``--jobs`` run stops at once."""
    import multiprocessing

    pool = multiprocessing.get_context("spawn").Pool(jobs, initializer=_follow_then, initargs=(initializer, initargs))
    try:
        yield pool
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()
