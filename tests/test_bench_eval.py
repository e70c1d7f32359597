"""experiments/bench_eval.py: its baselines compute the same curve as betaverify (else the
ratios in reports/bench.md compare different work), it runs end to end, and rewriting the
report keeps the hand-written reading and the other sections."""

import json

import numpy as np
import pytest


def test_numpy_twin_computes_the_continuous_curve_and_its_derivative(bench):
    import betaverify.numeric as bn

    rng = np.random.default_rng(3)
    n = 23
    vertices = rng.normal(size=(n, 2)).cumsum(axis=0)
    alpha1, alpha2 = rng.uniform(0.5, 3.0, n - 2), rng.uniform(0.0, 5.0, n - 2)
    t = np.concatenate([rng.uniform(0, n - 3, 500), np.arange(n - 2.0)])
    q, dq = bench.NumpyContinuous(vertices, alpha1, alpha2)(t, derivative=True)
    want_q, want_dq = (np.asarray(x) for x in bn.ContinuousBetaSpline(vertices, alpha1, alpha2).derivatives(t, 1))
    np.testing.assert_allclose(q, want_q, rtol=0, atol=1e-12 * np.abs(want_q).max())
    np.testing.assert_allclose(dq, want_dq, rtol=0, atol=1e-11 * np.abs(want_dq).max())
    # Not vacuous: the twin with alpha2 of another joint is another curve.
    other = bench.NumpyContinuous(vertices, alpha1, np.roll(alpha2, 1))(t)
    assert np.abs(other - want_q).max() > 1e-3


def test_scipy_baseline_is_the_curve_with_alphas_one_and_zero(bench):
    import betaverify.numeric as bn

    rng = np.random.default_rng(4)
    n = 20
    vertices = rng.normal(size=(n, 2))
    t = rng.uniform(0, n - 3, 400)
    baseline = bench.scipy_cubic(vertices)
    q, dq = (np.asarray(x) for x in bn.ContinuousBetaSpline(vertices, np.ones(n - 2), np.zeros(n - 2)).derivatives(t, 1))
    np.testing.assert_allclose(baseline(t), q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(baseline.derivative()(t), dq, rtol=0, atol=1e-12)


READING = "## Reading the numbers\n\nWritten by hand.\n"
LATER = "# Fit benchmark\n\nKept as it is.\n"


def test_replace_section_keeps_the_reading_and_later_sections(bench):
    old = "# Evaluation benchmark\n\n| old table |\n\n" + READING + "\n" + LATER
    new = bench.replace_section(old, "# Evaluation benchmark\n\n| new table |\n")
    assert new == "# Evaluation benchmark\n\n| new table |\n\n" + READING + "\n" + LATER
    # Without a reading, the generated part ends at the next section.
    new = bench.replace_section("# Evaluation benchmark\n\n| old |\n" + LATER, "# Evaluation benchmark\n\n| new |\n")
    assert new == "# Evaluation benchmark\n\n| new |\n\n" + LATER
    # Without an evaluation section, the generated part goes first.
    assert bench.replace_section(LATER, "# Evaluation benchmark\n") == "# Evaluation benchmark\n\n" + LATER


@pytest.mark.parametrize("text", ["1e6,x", "0", "1.5", "inf"])
def test_bad_sizes_are_refused_naming_the_rule(bench, text, capsys):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--sizes", text])
    assert exit_info.value.code == 2
    assert "sizes must be" in capsys.readouterr().err


def test_a_small_run_writes_every_row_and_keeps_the_reading(bench, tmp_path, capsys):
    report = tmp_path / "bench.md"
    report.write_text("# Evaluation benchmark\n\n| stale |\n\n" + READING + "\n" + LATER)
    rows_path = tmp_path / "rows.json"
    assert bench.main(["--sizes", "300", "--no-numpy", "--no-reuse", "--json", str(rows_path), "--out", str(report)]) == 0
    rows = json.loads(rows_path.read_text())
    assert {(r["N"], r["order"], r["kind"]) for r in rows} == {(300, o, k) for o in (0, 1) for k in ("random", "sorted")}
    for r in rows:
        timed = [r[k] for k in ("jax", "jax out=", "jax+check", "scipy", "copy", "copy out=", "bound")]
        assert all(np.isfinite(x) and x > 0 for x in timed), r
        assert np.isnan(r["numpy"])
    text = report.read_text()
    assert "| stale |" not in text and text.count("| 3e+02 | ") == 4
    assert text.endswith(READING + "\n" + LATER)
    assert "max |numpy - jax|" in capsys.readouterr().out


def test_goal_verdicts_follow_the_ratios(bench):
    assert bench.goal_verdict(10.0, 12.0, 30.0) == "met"
    assert bench.goal_verdict(9.9, 12.0, 30.0) == "met with `out=` only"
    assert bench.goal_verdict(6.4, 12.4, 9.7) == "met with `out=`; fresh outputs cannot be (copy kernel 9.7x)"
    assert bench.goal_verdict(6.6, 6.7, 32.0) == "not met"
    assert bench.goal_verdict(6.0, 12.0, 30.0, 10.5) == "met with `out=` or `retain_freed_memory()`"
    assert bench.goal_verdict(6.0, 12.0, 9.0, 9.5) == "met with `out=`; fresh outputs cannot be (copy kernel 9.0x)"
    assert bench.goal_verdict(6.0, 9.0, 30.0, 10.5) == "not met"
    assert bench.flatness_verdict(4.0e8, 3.7e8, 1.0e9, 4.0e8) == "flat"
    assert bench.flatness_verdict(4.0e8, 2.9e8, 1.0e9, 4.6e8) == "falls, less than the copy kernel"
    assert bench.flatness_verdict(4.0e8, 2.9e8, 1.0e9, 9.0e8) == "falls"


def _row(n, order, kind, jax, scipy, copy=1e9, out=None, copy_out=None):
    return {"N": n, "order": order, "kind": kind, "jax": jax, "jax out=": out or jax, "scipy": scipy, "copy": copy,
            "copy out=": copy_out or copy}


def test_goal_tables_judge_every_large_row_and_only_those(bench):
    rows = [_row(10**5, 0, "random", 1.0, 1.0)]
    assert bench._goal_tables(rows) == []
    rows += [_row(10**6, 0, "sorted", 4.0e8, 2.4e7, copy_out=1.0e9), _row(10**6 + 3, 1, "sorted", 1.0e8, 1.5e7),
             _row(10**7, 0, "sorted", 1.5e8, 2.3e7, copy=2.2e8, out=2.9e8, copy_out=4.6e8)]
    text = "\n".join(bench._goal_tables(rows))
    assert "| 1e+05 |" not in text
    assert "| 1e+06 | Q | sorted | 16.67 | - | - | 16.67 | 41.67 | met |" in text
    assert "| 1000003 | Q, Q1 | sorted | 6.67 | - | - | 6.67 | 66.67 | not met |" in text
    assert "| 1e+07 | Q | sorted | 6.52 | - | - | 12.61 | 9.57 | met with `out=`; fresh outputs cannot be (copy kernel 9.6x) |" in text
    assert "| Q | sorted | 4.000e+08 | 2.900e+08 | 0.72 | 0.46 | falls, less than the copy kernel |" in text
    # Not fixed text: slower at 10^6 the same row is met by nothing but out=, and flat.
    rows[1] = _row(10**6, 0, "sorted", 2.0e8, 2.4e7, out=3.0e8, copy_out=1.0e9)
    text = "\n".join(bench._goal_tables(rows))
    assert "| 1e+06 | Q | sorted | 8.33 | - | - | 12.50 | 41.67 | met with `out=` only |" in text
    assert "| 0.97 | 0.46 | flat |" in text


def _loop_row(n, order, kind, retain, jax, out=None):
    return {"N": n, "order": order, "kind": kind, "retain": retain, "jax": jax, "faulted": 3.5 * 2**20 if not retain else 0.0,
            "jax out=": out or jax, "faulted out=": 0.0}


def test_a_slower_loop_in_a_new_process_lowers_the_verdict(bench):
    rows = [_row(10**6, 1, "sorted", 2.1e8, 1.45e7)]
    loops = [_loop_row(10**6, 1, "sorted", False, 2.0e8), _loop_row(10**6, 1, "sorted", True, 2.1e8)]
    text = "\n".join(bench._goal_tables(rows, loops))
    assert "| 1e+06 | Q, Q1 | sorted | 14.48 | 13.79 | 14.48 | 14.48 | 68.97 | met |" in text
    # Fresh outputs count with the slower measurement: faulting in a new process, the row is
    # met with out= or with freed memory retained, and without that by out= alone.
    loops[0] = _loop_row(10**6, 1, "sorted", False, 7.0e7)
    text = "\n".join(bench._goal_tables(rows, loops))
    assert "| 14.48 | 4.83 | 14.48 | 14.48 | 68.97 | met with `out=` or `retain_freed_memory()` |" in text
    loops[1] = _loop_row(10**6, 1, "sorted", True, 1.2e8)
    assert "| 4.83 | 8.28 | 14.48 | 68.97 | met with `out=` only |" in "\n".join(bench._goal_tables(rows, loops))
    table = "\n".join(bench._loop_table(loops, rows))
    assert "| 1e+06 | Q, Q1 | sorted | defaults | 7.000e+07 | 3.5 MiB | 7.000e+07 | 0.0 MiB | 4.83 | 4.83 |" in table


def test_one_loop_runs_in_this_process(bench, tmp_path):
    path = tmp_path / "loop.json"
    assert bench.main(["--loop", "300,1,sorted", "--json", str(path)]) == 0
    (row,) = json.loads(path.read_text())
    assert (row["N"], row["order"], row["kind"], row["retain"]) == (300, 1, "sorted", False)
    assert all(np.isfinite(row[k]) and row[k] > 0 for k in ("jax", "jax out="))
    assert row["faulted"] >= 0 and row["faulted out="] >= 0
    assert bench.main(["--loop", "300,1,sorted", "--fresh-only", "--json", str(path)]) == 0
    (row,) = json.loads(path.read_text())
    assert row["jax"] > 0 and row["jax out="] is None and row["faulted out="] is None


@pytest.mark.parametrize("argv", [["--loop", "1e6,2,sorted"], ["--loop", "1e6,1,shuffled"], ["--loop", "1e6"], ["--retain"],
                                  ["--fresh-only"]])
def test_bad_loop_arguments_are_refused(bench, argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(argv)
    assert exit_info.value.code == 2
    assert "--loop" in capsys.readouterr().err


def test_cpu_description_names_the_model_and_its_vector_extensions(bench, tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nmodel name\t: Example CPU 9000\nflags\t\t: fpu sse4_2 avx avx2 fma\n\n"
                       "processor\t: 1\nmodel name\t: Example CPU 9000\nflags\t\t: fpu sse4_2 avx avx2 fma\n")
    text = bench.cpu_description(cpuinfo)
    assert text.startswith("Example CPU 9000, ") and text.endswith(", sse4_2 avx avx2 fma")
    assert "avx512f" not in text
    assert "logical cores" in bench.cpu_description(tmp_path / "missing")
