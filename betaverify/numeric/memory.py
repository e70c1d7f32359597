"""Keeping freed memory in the process (glibc), so that fresh outputs are not new pages.

Every evaluation without ``out=`` has XLA allocate its output arrays (and temporaries)
with ``malloc``. Under glibc's defaults a block over the dynamic mmap threshold (at most
32 MB) is mapped afresh and unmapped when freed, and freed memory at the top of a heap
over twice that threshold is given back to the operating system. Either way the next
call's blocks are new pages, faulted in and zeroed one 4 KB page at a time as they are
written. Measured here (``reports/bench.md``, one loop per new process): a loop of
``curve.derivatives(t, 1)`` on 10^6 points can fault in all of its 35 MiB (two 16 MB
outputs and a 5 MB temporary) on every call, depending on what the process allocated
before; at 10^7 points every call does, and sorted ``t`` ran at less than half the speed it
has with freed memory retained.

:func:`retain_freed_memory` changes glibc's policy for the rest of the process, and
:data:`GLIBC_REUSE_TUNABLES` makes the same change at process start through the
environment; nothing in :mod:`betaverify` does either.
"""

from __future__ import annotations

import ctypes
import platform
from typing import NamedTuple


class MallocSetting(NamedTuple):
    """One glibc malloc parameter: its ``GLIBC_TUNABLES`` name, its ``mallopt(3)`` number
    (glibc's ``<malloc.h>``) and the value set."""

    tunable: str
    param: int
    value: int


#: What :func:`retain_freed_memory` sets, in this order: one arena (every thread allocates
#: from the main heap), no blocks served by ``mmap``, no trimming of the heap (-1).
RETAIN_SETTINGS = (
    MallocSetting("arena_max", -8, 1),
    MallocSetting("mmap_max", -4, 0),
    MallocSetting("trim_threshold", -1, -1),
)

#: ``GLIBC_TUNABLES`` making the choice of :func:`retain_freed_memory` at process start, for
#: processes that cannot call it first (glibc reads it before any code runs). The tunable
#: is unsigned: ``mallopt``'s -1 is its largest value.
GLIBC_REUSE_TUNABLES = ":".join(f"glibc.malloc.{s.tunable}={s.value % 2**64}" for s in RETAIN_SETTINGS)

#: ``GLIBC_TUNABLES`` under which glibc advises transparent huge pages for the blocks it
#: maps (glibc 2.35 and later, with the kernel's THP mode ``madvise`` or ``always``): fresh
#: outputs stay new memory, given back when freed, but are faulted in 2 MB at a time rather
#: than 4 KB. Read at process start; measured in ``experiments/bench_eval.py``.
GLIBC_HUGEPAGE_TUNABLES = "glibc.malloc.hugetlb=1"


def retain_freed_memory() -> bool:
    """Have glibc keep freed memory for reuse, for the rest of the process.

    Sets, with ``mallopt(3)``: one arena (``M_ARENA_MAX = 1``), no blocks served by ``mmap``
    (``M_MMAP_MAX = 0``) and no trimming of the heap (``M_TRIM_THRESHOLD = -1``). A freed
    output then serves the next call's output of the same size from pages already faulted
    in. The arena setting applies to threads that have not allocated yet: call this before
    the first JAX computation of the process (XLA allocates outputs on its worker threads,
    whose own arenas cannot hold blocks over 64 MB); called later, blocks up to 64 MB are
    still reused. :data:`GLIBC_REUSE_TUNABLES` is the same choice through the environment.

    The price: the process keeps its peak heap; freed memory is reused but not given back
    to the operating system until the process ends.

    Returns:
        ``True`` when every setting took effect; ``False`` where the C library is not
        glibc (nothing is changed) or ``mallopt`` refused a setting.
    """
    if platform.libc_ver()[0] != "glibc":
        return False
    mallopt = ctypes.CDLL(None).mallopt
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    # A list, not a generator: every setting is tried, also after one is refused.
    return all([mallopt(s.param, s.value) == 1 for s in RETAIN_SETTINGS])
