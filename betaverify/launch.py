"""The ``betaverify`` console script and ``python -m betaverify``.

Kept apart from :mod:`betaverify.cli` and free of heavy imports: the SIGINT handler must be in
place before the command line imports JAX, SciPy and the fit, which on a loaded machine takes
seconds, or a Ctrl-C in those seconds prints a traceback of the import it cut short.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys

from .interrupt import exit_at_once

__all__ = ["entry"]


def entry() -> None:
    """:func:`betaverify.cli.main`, then the process's exit.

    Ctrl-C ends the process at once with exit 130 and one line, from start-up on: until a
    command other than ``fit`` starts (``fit`` keeps it: it writes a file only when a curve is
    done), SIGINT exits without raising :class:`KeyboardInterrupt`, which was seen lost in a
    garbage-collector callback of JAX (the fit then ran on) and, raised in an import that it
    cut short (JAX, SciPy's BLAS), making the interpreter's shutdown hang, segfault or die by
    the signal. After a :class:`KeyboardInterrupt` (130) the process also ends without that
    shutdown.
    """
    signal.signal(signal.SIGINT, exit_at_once)
    from .cli import main  # after the handler: this import is the slow part of start-up

    status = main()
    if status == 130:
        with contextlib.suppress(OSError, ValueError):
            sys.stdout.flush()
            sys.stderr.flush()
        if "multiprocessing.util" in sys.modules:
            # The one part of the shutdown that os._exit must not skip after a --jobs run: the
            # worker pools' finalizers (semaphores unlinked), else multiprocessing's resource
            # tracker prints a warning of leaked semaphores after the one line.
            sys.modules["multiprocessing.util"]._run_finalizers(0)
        os._exit(130)
    sys.exit(status)
