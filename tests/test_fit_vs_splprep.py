"""experiments/fit_vs_splprep.py: the distance code measures distances, both fits of a
small case are close to the samples, and the baseline has as many control points as ours."""

import numpy as np
import pytest

from .conftest import experiment_module


@pytest.fixture(scope="module")
def exp():
    yield from experiment_module("fit_vs_splprep")


@pytest.fixture(scope="module")
def arc_case(exp):
    """The noise-free 3/4 arc, 8 control points: both fits and their distance functions."""
    samples, closed = exp.shape("arc", 0.0)
    result = exp.fit_shape(8, samples, options=exp.FitOptions(closed=closed))
    tck, _, coefficients = exp.fit_scipy(samples, closed, 8)
    return samples, closed, result, tck, coefficients


def test_distance_code_on_an_analytic_circle(exp):
    def circle(t):
        return np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t)], axis=1)

    angle = np.random.default_rng(3).uniform(0, 2 * np.pi, 40)
    unit = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    for radius in (1.0, 1.03, 0.9):
        d = exp.orthogonal_distances(circle, 0.0, 1.0, True, radius * unit)
        np.testing.assert_allclose(d, abs(radius - 1.0), atol=1e-10)


def test_both_fits_are_close_and_the_baseline_has_our_control_point_count(exp, arc_case):
    samples, closed, result, tck, coefficients = arc_case
    assert not closed
    size = float(np.max(samples.max(axis=0) - samples.min(axis=0)))
    assert coefficients.shape == result.vertices.shape == (8, 2)
    assert len(tck[1][0]) == 8  # splprep's own coefficient count (open: no wrapped copies)
    for evaluate, lo, hi in (exp.ours_evaluator(result), exp.scipy_evaluator(tck)):
        rms, worst = exp.stats(exp.orthogonal_distances(evaluate, lo, hi, closed, samples))
        assert 0 < rms < 1e-2 * size and worst < 1e-2 * size


def test_distances_are_zero_on_each_fitted_curve_and_positive_off_it(exp, arc_case):
    _, closed, result, tck, _ = arc_case
    rng = np.random.default_rng(0)
    for evaluate, lo, hi in (exp.ours_evaluator(result), exp.scipy_evaluator(tck)):
        t = np.sort(rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo), 30))
        on = evaluate(t)
        assert exp.orthogonal_distances(evaluate, lo, hi, closed, on).max() < 1e-9
        # off the curve: along the normal by 0.01 (small against the curvature radius ~1)
        step = 1e-6 * (hi - lo)
        tangent = evaluate(t + step) - evaluate(t - step)
        normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        off = exp.orthogonal_distances(evaluate, lo, hi, closed, on + 0.01 * normal)
        np.testing.assert_allclose(off, 0.01, rtol=1e-3)


def test_periodic_baseline_has_our_control_point_count(exp):
    samples, closed = exp.shape("circle", 0.0)
    assert closed
    tck, _, coefficients = exp.fit_scipy(samples, closed, 10)
    assert coefficients.shape == (10, 2) and len(tck[1][0]) == 10 + 3
