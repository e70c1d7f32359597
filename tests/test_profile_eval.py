"""experiments/profile_eval.py: a call's time is split over its kernels as the trace says (a
conditional counted by its own time only), and the script runs end to end."""

import pytest

from .conftest import experiment_module


@pytest.fixture(scope="module")
def profile():
    yield from experiment_module("profile_eval")


def _kernel(name, ts, dur, run):
    return {"ph": "X", "name": name, "ts": ts, "dur": dur, "args": {"hlo_op": name, "run_id": run}}


def test_kernel_times_per_call_with_a_conditional_by_its_own_time(profile):
    events = [
        _kernel("reduce", 0, 10, "a"), _kernel("cond", 10, 100, "a"), _kernel("block", 12, 60, "a"),
        _kernel("fix", 75, 30, "a"), _kernel("reduce", 200, 12, "b"), _kernel("cond", 212, 90, "b"),
        _kernel("block", 213, 50, "b"), _kernel("fix", 265, 30, "b"),
        {"ph": "X", "name": "ThunkExecutor::Execute", "ts": 0, "dur": 400, "args": {}},  # no kernel: ignored
    ]
    calls = sorted(profile.kernel_times(events), key=lambda c: c["reduce"])
    assert calls == [{"reduce": 10, "cond": 10, "block": 60, "fix": 30}, {"reduce": 12, "cond": 10, "block": 50, "fix": 30}]
    lines = profile.table(calls, {"block": "f64[4,2]  stack"})
    assert lines[0].startswith("median call: 106 us of kernels (2 calls)")
    assert lines[2].split()[:4] == ["55", "51.9%", "50", "block"] and lines[2].endswith("(f64[4,2]  stack)")


def test_describe_reads_shape_and_operation_from_hlo(profile):
    hlo = ('  %bitcast_reduce_fusion = (f64[8]{0}, f64[8]{0}) fusion(%t.1), kind=kLoop, calls=%c, '
           'metadata={op_name="jit(_eval_flat)/jit(_eval_t)/reduce" stack_frame_id=2}\n'
           '  ROOT %wrapped_scatter.5 = f64[4,64,2]{2,1,0} fusion(%a, %b), kind=kLoop, calls=%d\n')
    assert profile.describe(hlo) == {
        "bitcast_reduce_fusion": "(f64[8]{0}, f64[8]{0})  jit(_eval_flat)/jit(_eval_t)/reduce",
        "wrapped_scatter.5": "f64[4,64,2]{2,1,0}",
    }


def test_runs_end_to_end_naming_the_block_kernels(profile, capsys):
    assert profile.main(["--size", "6e5", "--order", "1", "--kind", "sorted", "--calls", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("N = 600000, order 1, sorted t")
    assert "branch_2_fun/jvp()/stack" in out  # the block kernel of Q' on the sorted path
