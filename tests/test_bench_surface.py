"""experiments/bench_surface.py: its scipy baseline is the same surface as betaverify's
(else the ratios in reports/bench.md compare different work), and a small run writes its
section of the report, keeping the notes and the other sections."""

import numpy as np
import pytest

from .conftest import experiment_module


@pytest.fixture(scope="module")
def bench_surface():
    yield from experiment_module("bench_surface")


def test_scipy_baseline_is_the_surface_with_betas_one_and_zero(bench_surface):
    import betaverify.numeric as bn

    rng = np.random.default_rng(5)
    mesh = rng.normal(size=(7, 9, 3))
    spline = bench_surface.scipy_surface(mesh)
    tu, tv = rng.uniform(0, 4, 300), rng.uniform(0, 6, 300)
    xi = np.stack([tu, tv], axis=-1)
    ours = bn.UniformBetaSplineSurface(mesh, 1.0, 0.0)
    np.testing.assert_allclose(spline(xi), np.asarray(ours(tu, tv)), rtol=0, atol=1e-13)
    np.testing.assert_allclose(spline(xi, nu=(1, 0)), np.asarray(ours.partial(tu, tv, 1, 0)), rtol=0, atol=1e-12)
    # Not vacuous: another shape is another surface.
    other = bn.UniformBetaSplineSurface(mesh, 1.5, 2.0)
    assert np.abs(spline(xi) - np.asarray(other(tu, tv))).max() > 1e-3


def test_a_small_run_writes_its_section_and_keeps_the_rest(bench_surface, tmp_path, monkeypatch):
    # A small mesh: the continuous surface checks delta on 33 x 33 points per patch when built.
    monkeypatch.setattr(bench_surface, "MESH", 8)
    report = tmp_path / "bench.md"
    report.write_text("# Evaluation benchmark\n\nkept above\n" + bench_surface.HEAD + "old table\n"
                      + f"\nNotes ({bench_surface.NOTES}): kept notes\n\n## Fitting\n\nkept below\n")
    assert bench_surface.main(["--sizes", "300", "--quantities", "values", "--repeat", "1", "--write", "--out", str(report)]) == 0
    text = report.read_text()
    assert "old table" not in text
    assert "kept above" in text and "Notes (surfaces): kept notes" in text and "kept below" in text
    rows = [line for line in text.splitlines() if line.startswith("| 3e+02 |")]
    assert [row.split(" | ")[1:3] for row in rows] == [["uniform (1, 0)", "values"], ["continuous", "values"]]
    # the uniform row's difference from scipy is measured and small
    assert float(rows[0].rstrip(" |").split(" | ")[-1]) < 1e-12


def test_bad_arguments_are_rejected_with_a_message(bench_surface, capsys):
    with pytest.raises(SystemExit):
        bench_surface.main(["--quantities", "curvature"])
    assert "unknown quantities ['curvature']" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        bench_surface.main(["--sizes", "1.5"])
    assert "whole numbers >= 1" in capsys.readouterr().err
