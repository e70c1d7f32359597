"""betaverify.fit on closed curves (BB83 §5.5), from samples alone, and 1-D functional splines."""

from __future__ import annotations

import numpy as np
import pytest

from betaverify.fit import FitError, FitOptions, fit_shape, initial_polygon
from betaverify.fit.problem import Problem, interleaved
from betaverify.numeric import closed_curve

M, COUNT = 7, 140


def closed_synthetic(seed: int):
    rng = np.random.default_rng(seed)
    angle = np.sort(rng.uniform(0, 2 * np.pi, M))
    radius = 1.0 + 0.2 * rng.uniform(-1, 1, M)
    points = np.c_[radius * np.cos(angle), radius * np.sin(angle)]
    a1 = np.exp(rng.uniform(-0.4, 0.4, M))
    a2 = rng.uniform(0.2, 3.0, M)
    t = np.sort(rng.uniform(0, M, COUNT))
    return points, np.asarray(closed_curve(points, alpha1=a1, alpha2=a2)(t)), t, a1, a2


def test_interleaved_stations_put_cyclic_neighbours_within_two_positions():
    for n in (3, 4, 7, 10):
        position = interleaved(n)
        assert sorted(position) == list(range(n))
        gaps = np.abs(position - np.roll(position, -1))
        assert gaps.max() <= 2, (n, position)
    # So the closed problem's band does not grow with the curve (an unpermuted cyclic one would be n wide).
    widths = {n: Problem("continuous", True, n, 2, closed=True).bandwidth() for n in (12, 40, 200)}
    assert len(set(widths.values())) == 1 and widths[200] < 40, widths


def test_closed_noise_free_known_t_recovers_the_alphas_at_every_joint_including_the_seam():
    points, p, t, a1, a2 = closed_synthetic(3)
    r = fit_shape(points, p, t, options=FitOptions(closed=True))
    assert r.converged, r.status
    np.testing.assert_allclose(r.alpha1, a1, atol=1e-8)
    np.testing.assert_allclose(r.alpha2, a2, atol=1e-8)
    assert r.rms < 1e-10
    # The seam is a joint like the others: position, tangent and curvature agree across t = 0 = M.
    curve = r.curve()
    q0 = [np.asarray(x) for x in curve.derivatives(np.array([0.0]), 2)]
    q1 = [np.asarray(x) for x in curve.derivatives(np.array([float(M)]), 2)]
    np.testing.assert_allclose(q0[0], q1[0], atol=1e-12)
    k0, k1 = np.asarray(curve.curvature_vector(np.array([0.0]))), np.asarray(curve.curvature_vector(np.array([float(M)])))
    np.testing.assert_allclose(k0, k1, atol=1e-9)


def circle(count: int = COUNT) -> np.ndarray:
    angle = np.linspace(0, 2 * np.pi, count, endpoint=False) + 0.3
    return np.c_[np.cos(angle), np.sin(angle)]


def test_closed_fit_from_samples_alone_with_unknown_params_leaves_no_gap():
    p = circle()
    r = fit_shape(10, p, options=FitOptions(closed=True))
    assert r.converged, r.status
    # 285 steps with each chunk's steps scaled by the Jacobian's column norms, 460 without (#29).
    assert r.iterations <= 350, r.iterations
    size = np.ptp(p, axis=0).max()
    assert r.rms < 1e-3 * size
    curve = r.curve()
    np.testing.assert_allclose(np.asarray(curve(np.array([0.0]))), np.asarray(curve(np.array([10.0]))), atol=1e-12)
    assert r.to_json()["closed"] is True and r.params.min() >= 0 and r.params.max() < 10


def test_an_open_fit_of_closed_data_is_worse_than_the_closed_fit():
    # The closed option is not cosmetic: the open curve cannot close its gap (with t at chord
    # length from each start polygon, known: the test is of the curve, not of the t estimate).
    p = circle()
    fits = []
    for closed in (True, False):
        v, t = initial_polygon(p, 10, closed=closed)
        fits.append(fit_shape(v, p, t, options=FitOptions(closed=closed)))
    closed, opened = fits
    assert closed.converged and opened.rms > 3 * closed.rms, (opened.rms, closed.rms)


def test_initial_polygon_is_the_least_squares_b_spline():
    # Twin: the dense least-squares problem on scipy's B-spline basis (integer knots) at the same parameters.
    from scipy.interpolate import BSpline

    rng = np.random.default_rng(0)
    samples = np.cumsum(rng.normal(size=(150, 2)), axis=0)
    for closed, count in ((False, 9), (True, 8)):
        v, params = initial_polygon(samples, count, closed=closed)
        segments = count if closed else count - 3
        assert params[0] == 0 and params.max() <= segments and np.all(np.diff(params) > 0)
        knots = np.arange(-3.0, count + 4.0 if closed else count + 1.0)
        width = count + 3 if closed else count
        design = BSpline.design_matrix(np.clip(params, 0, segments - 1e-12), knots, 3).toarray()[:, :width]
        if closed:  # the last three basis functions belong to vertices 0, 1, 2 again
            design = design[:, :count] + np.pad(design[:, count:], ((0, 0), (0, count - 3)))
        twin = np.linalg.lstsq(design, samples, rcond=None)[0]
        np.testing.assert_allclose(v, twin, atol=1e-9)
    with pytest.raises(FitError, match="cannot determine 300 control vertices"):
        initial_polygon(samples, 300)
    with pytest.raises(FitError, match="vertex count must be an integer >= 3; got 2"):
        initial_polygon(samples, 2, closed=True)


def test_a_1d_functional_spline_is_fitted_like_scipy_bsplines_values():
    from scipy.interpolate import BSpline

    rng = np.random.default_rng(5)
    y = rng.normal(size=8)
    t = np.linspace(0, 5, 80)
    values = BSpline(np.arange(-3, 8 + 1.0), y, 3)(t)[:, None]
    r = fit_shape(y[:, None] + 0.1, values, t, options=FitOptions(fit_vertices=True, vertex_anchor=0.0, mode="uniform"))
    assert r.converged, r.status
    assert r.rms < 1e-9
    np.testing.assert_allclose(r.vertices[:, 0], y, atol=1e-7)
    np.testing.assert_allclose([r.alpha1[0], r.alpha2[0]], [1.0, 0.0], atol=1e-6)
