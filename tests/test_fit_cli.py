"""`betaverify fit` end to end as a user meets it: from samples alone, closed curves, exit codes,
pipes, bad input with no file left behind, and the fit -> render round trip."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from betaverify.cli import main

COUNT = 120


@pytest.fixture(scope="module")
def circle_file(tmp_path_factory):
    folder = tmp_path_factory.mktemp("circle")
    angle = np.linspace(0, 2 * np.pi, COUNT, endpoint=False)
    path = folder / "circle.txt"
    np.savetxt(path, np.c_[np.cos(angle), np.sin(angle)], header="a circle, numpy.savetxt's default layout")
    return path


def run_cli(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "betaverify", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=600)


def test_closed_fit_from_samples_alone_writes_json_and_plot_then_render_draws_that_curve(circle_file, tmp_path, capsys):
    out, plot, svg, csv = (tmp_path / name for name in ("fit.json", "fit.png", "fit.svg", "fit.csv"))
    assert main(["fit", str(circle_file), "--vertices", "10", "--closed", "--out", str(out), "--plot", str(plot)]) == 0
    summary = capsys.readouterr().out
    assert summary.startswith("fit continuous, closed: converged")
    result = json.loads(out.read_text())
    assert result["closed"] is True and result["converged"] is True and result["vertex_count"] == 10
    assert result["termination"] in ("solver-tolerance", "gradient", "cost-decrease", "noise-floor", "stalled")
    assert len(result["vertices"]) == 10 and len(result["alpha1"]) == 10
    assert result["rms"] < 1e-3 * 2 and plot.stat().st_size > 1000
    # fit -> render: the polyline is the fitted curve (its points at their parameters), closed without a gap.
    assert main(["render", str(out), "--eps", "1e-4", "--out", str(csv)]) == 0
    assert main(["render", str(out), "--eps", "1e-4", "--out", str(svg)]) == 0
    assert "Z" in svg.read_text()
    from betaverify.numeric import closed_curve

    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    curve = closed_curve(np.array(result["vertices"]), alpha1=np.array(result["alpha1"]), alpha2=np.array(result["alpha2"]))
    params, points = rows[:, 0], rows[:, 1:3]
    np.testing.assert_allclose(points, np.asarray(curve(params)), atol=1e-12)
    np.testing.assert_allclose(points[0], points[-1], atol=1e-12)
    # And render draws the alphas in the file, not a uniform curve on its vertices: a circle's
    # fit may end at alpha1 = 1, alpha2 = 0 (the symmetric stationary point: reversing the
    # circle maps alpha1 to 1 / alpha1), so the file's alphas are changed to tell them apart.
    from betaverify.numeric import UniformBetaSpline

    result["alpha1"][3], result["alpha2"][6] = 1.8, 2.5
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(result))
    assert main(["render", str(edited), "--eps", "1e-4", "--out", str(csv)]) == 0
    rows = np.loadtxt(csv, delimiter=",", skiprows=1)
    params, points = rows[:, 0], rows[:, 1:3]
    shaped = closed_curve(np.array(result["vertices"]), alpha1=np.array(result["alpha1"]), alpha2=np.array(result["alpha2"]))
    np.testing.assert_allclose(points, np.asarray(shaped(params)), atol=1e-12)
    plain = closed_curve(np.array(result["vertices"]), beta1=1.0, beta2=0.0)
    assert np.abs(np.asarray(plain(params)) - points).max() > 1e-3
    assert isinstance(plain, UniformBetaSpline)


def test_a_closed_pipe_loses_no_file_and_prints_no_traceback(circle_file, tmp_path):
    out, plot = tmp_path / "f.json", tmp_path / "f.png"
    command = [sys.executable, "-m", "betaverify", "fit", str(circle_file), "--vertices", "10", "--closed",
               "--out", str(out), "--plot", str(plot)]
    # `| true`: the reader is gone before anything is printed.
    reader = subprocess.Popen(["true"], stdin=subprocess.PIPE)
    reader.wait()
    proc = subprocess.run(command, stdout=reader.stdin, stderr=subprocess.PIPE, text=True, timeout=600)
    reader.stdin.close()
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr
    assert json.loads(out.read_text())["converged"] is True and plot.stat().st_size > 1000


@pytest.mark.parametrize("content, message", [
    pytest.param("1e300 0\n0 1\n1 1\n1 0\n", "magnitude 1e+300", id="vertices of magnitude 1e300"),
    pytest.param("0 0\n1 1\n", "at least 4 control vertices", id="two vertices"),
    pytest.param("0 0\n1;1\n", "mixed separators", id="mixed separators"),
])
def test_bad_vertices_exit_2_with_one_line_and_leave_no_file(circle_file, tmp_path, content, message):
    vertices = tmp_path / "v.txt"
    vertices.write_text(content)
    out, plot = tmp_path / "f.json", tmp_path / "f.png"
    proc = run_cli("fit", circle_file, "--vertices", vertices, "--out", out, "--plot", plot)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "betaverify: error:" in lines[0], lines
    assert not out.exists() and not plot.exists() and list(tmp_path.iterdir()) == [vertices]


@pytest.mark.parametrize("argv, message", [
    pytest.param(["--vertices", "2"], "needs at least 4 control vertices; got 2", id="a count below 4"),
    pytest.param(["--vertices", "2", "--closed"], "needs at least 3 control vertices; got 2", id="a closed count below 3"),
    pytest.param(["--vertices", "500"], "cannot determine 500 control vertices", id="more vertices than samples"),
    pytest.param(["--vertices", "10", "--vertex-anchor", "-1"], "--vertex-anchor must be finite and >= 0", id="negative anchor"),
    pytest.param(["--vertices", "10", "--svg-samples", "1"], "--svg-samples must be >= 2", id="one svg sample"),
])
def test_bad_options_exit_2_before_any_work(circle_file, tmp_path, capsys, argv, message):
    out = tmp_path / "f.json"
    assert main(["fit", str(circle_file), *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()


def test_a_fit_that_runs_out_of_steps_while_improving_exits_1_and_says_what_to_change(circle_file, tmp_path, capsys):
    out = tmp_path / "f.json"
    assert main(["fit", str(circle_file), "--vertices", "10", "--closed", "--max-steps", "2", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    assert "NOT converged (step-limit" in captured.out and "--max-steps" in captured.err
    assert json.loads(out.read_text())["termination"] == "step-limit"


def test_ctrl_c_during_a_fit_exits_130_at_once_and_writes_nothing(circle_file, tmp_path):
    """SIGINT while the fit runs (here: while it traces and compiles, in a cold cache, when
    no Python code of the main thread runs for seconds): exit 130 within a second, one
    line on stderr, no output file."""
    import signal
    import time

    out = tmp_path / "fit.json"
    env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(tmp_path / "cold-cache"))
    process = subprocess.Popen([sys.executable, "-m", "betaverify", "fit", str(circle_file), "--vertices", "9",
                                "--closed", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=env)
    # Into the fit: the cache folder is made just before it starts (imports take 2 s or, on a
    # loaded machine, many more), then the fit traces and compiles in the cold cache.
    cache, deadline = tmp_path / "cold-cache", time.perf_counter() + 120
    while not cache.exists() and process.poll() is None and time.perf_counter() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)
    assert process.poll() is None, "the fit ended before the interrupt; the test needs a longer fit"
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=30)
    assert time.perf_counter() - sent < 1.0
    assert process.returncode == 130
    assert err.strip().splitlines() == ["betaverify: interrupted"]
    assert not out.exists()


def test_ctrl_c_during_start_up_exits_130_with_one_line(circle_file, tmp_path):
    """SIGINT while the process still imports (JAX, SciPy, the fit): exit 130 at once with the
    one line (launch.entry sets the handler before it imports the CLI). Seen before it, at
    0.5-0.75 s on this machine: the interrupt lost in a JAX garbage-collector callback (the
    fit ran on and exited 0), and after an interrupted import a shutdown that hung,
    segfaulted or died by the signal; with the handler set inside the CLI module, on a loaded
    machine, a traceback of the import at 0.6 s. (No handler can cover the interpreter's own
    start, before launch runs: the delays stay past it even on a loaded machine.)"""
    import signal
    import time

    for delay in (0.6, 0.9, 1.2):
        env = dict(os.environ, BETAVERIFY_JAX_CACHE=str(tmp_path / f"cache-{delay}"))
        process = subprocess.Popen([sys.executable, "-m", "betaverify", "fit", str(circle_file), "--vertices", "9",
                                    "--closed", "--out", str(tmp_path / "fit.json")], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, env=env)
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=30)
        assert (process.returncode, err.strip().splitlines()) == (130, ["betaverify: interrupted"]), (delay, err[-800:])
        assert not (tmp_path / "fit.json").exists()


def test_many_sample_files_fit_one_curve_each_and_a_bad_file_is_named(tmp_path):
    """A folder of samples: one result per file in --out-dir, one summary line each; a
    malformed file stops the run naming it (exit 2, results before it kept), or with
    --keep-going is skipped (exit 1, every other result written)."""
    folder = tmp_path / "samples"
    folder.mkdir()
    # One size bucket (128), and the shapes of circle_file's fit (10 closed vertices, 120 samples), so
    # the programs come from the test run's cache when that test ran first.
    for k, count in enumerate((100, 110, 120)):
        angle = np.linspace(0, 2 * np.pi, count, endpoint=False)
        np.savetxt(folder / f"c{k}.txt", (1 + 0.1 * k) * np.c_[np.cos(angle + 0.3 * k), np.sin(angle + 0.3 * k)])
    (folder / "c1b.csv").write_text("x,y\n1,2\n3,oops\n")  # between c1 and c2 in name order
    out = tmp_path / "fits"

    stopped = run_cli("fit", folder, "--vertices", "10", "--closed", "--out-dir", out)
    assert stopped.returncode == 2, stopped.stderr
    assert "c1b.csv" in stopped.stderr and stopped.stderr.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == ["c0.txt.fit.json", "c1.txt.fit.json"]

    for p in out.iterdir():
        p.unlink()
    kept = run_cli("fit", folder, "--vertices", "10", "--closed", "--out-dir", out, "--keep-going")
    assert kept.returncode == 1
    assert "skipped" in kept.stderr and "c1b.csv" in kept.stderr
    assert sorted(p.name for p in out.iterdir()) == ["c0.txt.fit.json", "c1.txt.fit.json", "c2.txt.fit.json"]
    lines = kept.stdout.strip().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("fitted 3 of 4 files")
    fits = [json.loads((out / f"c{k}.txt.fit.json").read_text()) for k in range(3)]
    assert all(f["closed"] and f["converged"] and f["rms"] < 1e-2 for f in fits)

    # `| true`: a closed standard output stops the summary lines, not the fits.
    for p in out.iterdir():
        p.unlink()
    reader = subprocess.Popen(["true"], stdin=subprocess.PIPE)
    reader.wait()
    piped = subprocess.run([sys.executable, "-m", "betaverify", "fit", str(folder), "--vertices", "10", "--closed",
                            "--out-dir", str(out), "--keep-going"], stdout=reader.stdin, stderr=subprocess.PIPE,
                           text=True, timeout=600)
    reader.stdin.close()
    assert piped.returncode == 1 and "Traceback" not in piped.stderr, piped.stderr
    assert sorted(p.name for p in out.iterdir()) == ["c0.txt.fit.json", "c1.txt.fit.json", "c2.txt.fit.json"]


def test_many_sample_files_refuse_one_file_options(tmp_path):
    files = []
    for k in range(2):
        path = tmp_path / f"s{k}.txt"
        angle = np.linspace(0, 2 * np.pi, 60, endpoint=False)
        np.savetxt(path, np.c_[np.cos(angle), np.sin(angle)])
        files.append(path)
    for extra, message in ((["--out", tmp_path / "a.json"], "--out takes one file"),
                           ([], "need --out-dir"),
                           (["--out-dir", tmp_path / "no" / "such"], "does not exist")):
        done = run_cli("fit", *files, "--vertices", "6", "--closed", *extra)
        assert done.returncode == 2 and message in done.stderr and done.stderr.count("\n") == 1, done.stderr
    single = run_cli("fit", files[0], "--vertices", "6", "--closed", "--out-dir", tmp_path)
    assert single.returncode == 2 and "for one, use --out" in single.stderr
    nothing = run_cli("fit", tmp_path / "*.nothing", "--vertices", "6")
    assert nothing.returncode == 2 and "matches no file" in nothing.stderr
