"""betaverify.numeric.memory: retain_freed_memory() and GLIBC_REUSE_TUNABLES make fresh
outputs reuse freed memory, measured by the pages the operating system faults in per call
(not by time) in the benchmark's own loop (``experiments/bench_eval.py --loop``), each in a
new process; under glibc's defaults an output over 32 MB is new pages on every call."""

import platform

import pytest

pytestmark = pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc malloc settings")

#: Points per evaluation: a 2-D output of 40 MB, over glibc's largest dynamic mmap
#: threshold (32 MB), so that under the defaults every call maps it afresh.
POINTS = 2_500_000
OUTPUT_BYTES = POINTS * 2 * 8


def _loop(bench, retain: bool = False, tunables: str | None = None) -> dict:
    """The benchmark's loop of fresh evaluations of the curve at random points, values only,
    in a new process (``tunables``: its ``GLIBC_TUNABLES``, ``None`` unset)."""
    args = ["--loop", f"{POINTS},0,random", "--fresh-only"] + (["--retain"] if retain else [])
    (row,) = bench.in_new_process(args, tunables)
    return row


def test_fresh_outputs_are_new_pages_under_glibc_defaults(bench):
    # The contrast the two tests below rely on: without a setting, each call's output is
    # faulted in anew.
    assert _loop(bench)["faulted"] >= 0.9 * OUTPUT_BYTES


def test_retain_freed_memory_has_fresh_outputs_reuse_freed_pages(bench):
    row = _loop(bench, retain=True)
    assert row["retain"] is True  # the loop refuses to run when the call does not take effect
    assert row["faulted"] < 0.05 * OUTPUT_BYTES


def test_reuse_tunables_make_the_same_choice_at_process_start(bench):
    from betaverify.numeric import GLIBC_REUSE_TUNABLES

    assert _loop(bench, tunables=GLIBC_REUSE_TUNABLES)["faulted"] < 0.05 * OUTPUT_BYTES
    # A misspelt tunable is ignored by glibc, silently: the loop is back to new pages.
    misspelt = GLIBC_REUSE_TUNABLES.replace("mmap_max", "mmap_mx")
    assert _loop(bench, tunables=misspelt)["faulted"] >= 0.9 * OUTPUT_BYTES
