"""betaverify.numeric.memory: retain_freed_memory() and GLIBC_REUSE_TUNABLES make fresh
outputs reuse freed memory, measured by the pages the operating system faults in per call
(not by time); under glibc's defaults an output over 32 MB is new pages on every call."""

import json
import os
import platform
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc malloc settings")

#: Points per evaluation: a 2-D output of 40 MB, over glibc's largest dynamic mmap
#: threshold (32 MB), so that under the defaults every call maps it afresh.
POINTS = 2_500_000

LOOP = f"""
import json, resource, sys
import numpy as np
import betaverify.numeric as bn
retained = bn.retain_freed_memory() if sys.argv[1] == "call" else None
curve = bn.ContinuousBetaSpline(np.random.default_rng(0).normal(size=(13, 2)), np.full(11, 2.0), np.full(11, 1.0))
t = np.random.default_rng(1).uniform(0, curve.num_segments, {POINTS})
faults = []
for _ in range(12):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    curve(t, check=False).block_until_ready()
    faults.append((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) * resource.getpagesize())
# The median of the last 8 calls: until the heap has grown to what the calls' outputs and
# temporaries need side by side, a retained heap still takes new pages now and then.
print(json.dumps({{"retained": retained, "faulted": float(np.median(faults[4:]))}}))
"""


def _loop(how: str, tunables: str | None = None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
    if tunables is not None:
        env["GLIBC_TUNABLES"] = tunables
    done = subprocess.run([sys.executable, "-c", LOOP, how], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


OUTPUT_BYTES = POINTS * 2 * 8


def test_fresh_outputs_are_new_pages_under_glibc_defaults():
    # The contrast the two tests below rely on: without a setting, each call's output is
    # faulted in anew.
    assert _loop("defaults")["faulted"] >= 0.9 * OUTPUT_BYTES


def test_retain_freed_memory_has_fresh_outputs_reuse_freed_pages():
    got = _loop("call")
    assert got["retained"] is True
    assert got["faulted"] < 0.05 * OUTPUT_BYTES


def test_reuse_tunables_make_the_same_choice_at_process_start():
    from betaverify.numeric import GLIBC_REUSE_TUNABLES

    assert _loop("defaults", GLIBC_REUSE_TUNABLES)["faulted"] < 0.05 * OUTPUT_BYTES
    # A misspelt tunable is ignored by glibc, silently: the loop is back to new pages.
    misspelt = GLIBC_REUSE_TUNABLES.replace("mmap_max", "mmap_mx")
    assert _loop("defaults", misspelt)["faulted"] >= 0.9 * OUTPUT_BYTES

