"""Tests of the BD85 figures (experiments/figures_bd85.py).

Each figure must belong to a BD85 section and name an existing claim (in that
section) or none (that it draws what is committed: tests/test_figure_comparison.py). The ``*_data``
functions behind the figures are checked against what the captions say, using
routes independent of the drawing (e.g. the spline evaluated at the renderer's
parameters, the joint formula of E6 at u = 0).
"""

from __future__ import annotations

import numpy as np
import pytest

from betaverify.claims import collect, load_paper
from betaverify.numeric import UniformBetaSpline
from betaverify.report.figures import collect_figures

from .conftest import ROOT

FIGURES = [f for f in collect_figures(ROOT) if f.module.endswith("figures_bd85.py")]
BY_NAME = {f.name: f for f in FIGURES}
EXPECTED = {
    "bd85-fig4-tension-curves",
    "bd85-fig5-tension-surfaces",
    "bd85-fig6-bezier-conversion",
    "bd85-fig7-curve-flatness",
    "bd85-fig8-surface-flatness",
    "bd85-fig9-goblets",
}


@pytest.fixture(scope="module")
def fb():
    """The figure module as collected (its data functions and constants)."""
    import sys

    return sys.modules["betaverify_figures.figures_bd85"]


def test_the_bd85_figures_are_registered():
    assert set(BY_NAME) == EXPECTED
    assert all(f.paper == "BD85" and f.caption.startswith("Paper (Figure ") and "Here:" in f.caption
               for f in FIGURES)


def test_every_figure_is_in_a_bd85_section_and_names_an_existing_claim_or_none():
    sections = set(load_paper(ROOT / "papers", "BD85").sections)
    claims = {c.id: c for c in collect(ROOT) if c.paper == "BD85"}
    for f in FIGURES:
        assert f.section in sections, f"{f.name}: section {f.section!r} not in papers/bd85.toml"
        if f.claim:
            assert f.claim in claims, f"{f.name}: claim {f.claim!r} is not registered"
            assert claims[f.claim].section == f.section, f"{f.name}: claim {f.claim} is in another section"


def test_fig4_tension_pulls_the_curve_to_the_polygon(fb):
    data = fb.tension_curves_data()
    assert [d["beta2"] for d in data] == [0.0, 5.0, 20.0]
    gaps = [d["polygon_gap"] for d in data]
    assert gaps[0] > gaps[1] > gaps[2] > 0
    # joint Q_i(0) = V_{i-1} + 2 (V_{i-2} - 2 V_{i-1} + V_i) / (beta2 + 12) (E6, E12 at u = 0)
    v = fb.CURVE_POLYGON
    second_difference = np.linalg.norm(v[:-2] - 2 * v[1:-1] + v[2:], axis=1)
    for d in data:
        np.testing.assert_allclose(d["joint_gap"], 2 * second_difference / (d["beta2"] + 12), rtol=1e-12)


def test_fig5_surfaces_approach_the_interior_panels(fb):
    data = fb.tension_surfaces_data()
    assert [d["beta2"] for d in data] == [0.0, 5.0, 10.0, 50.0]
    gaps = [d["panel_gap"] for d in data]
    assert all(a > b for a, b in zip(gaps, gaps[1:]))
    assert gaps[-1] < gaps[0] / 4
    assert all(d["mesh"].max_bound <= fb.SURFACE_EPS for d in data)


def test_fig6_bezier_polygon_and_split_match_the_segment(fb):
    d = fb.conversion_data()
    k = fb.FIG6_SEGMENT
    spline = UniformBetaSpline(fb.CURVE_POLYGON, 1.0, fb.FIG6_BETA2)
    q0, q1 = np.asarray(spline(np.array([k, k + 1.0])))
    w, left, right = d["bezier"], d["left"], d["right"]
    np.testing.assert_allclose(w[0], q0, atol=1e-12)  # a Bezier curve interpolates its end vertices
    np.testing.assert_allclose(w[3], q1, atol=1e-12)
    np.testing.assert_allclose(left[0], w[0])
    np.testing.assert_allclose(right[3], w[3])
    np.testing.assert_allclose(left[3], d["midpoint"], atol=1e-12)
    np.testing.assert_allclose(right[0], d["midpoint"], atol=1e-12)
    np.testing.assert_array_equal(d["beta2_polygon"], fb.CURVE_POLYGON[k : k + 4])


def test_fig7_flatness_and_adaptive_polylines(fb):
    d = fb.curve_flatness_data()
    w, feet = d["polygon"], d["feet"]
    np.testing.assert_allclose(d["delta"], np.linalg.norm(w[1:3] - feet, axis=1).max(), rtol=1e-12)
    coarse, fine = d["polylines"]
    assert (coarse.eps, fine.eps) == fb.FIG7_EPS
    assert fine.segments > coarse.segments
    spline = UniformBetaSpline(fb.CURVE_POLYGON, 1.0, fb.FIG7_BETA2)
    for line in (coarse, fine):
        assert line.max_bound <= line.eps
        np.testing.assert_allclose(line.points, np.asarray(spline(line.params)), atol=1e-10)


def test_fig8_plane_test_and_adaptive_meshes(fb):
    d = fb.surface_flatness_data()
    h = d["height"]
    assert h[0, 0] == 0 and abs(h[3, 0]) < 1e-12 and abs(h[0, 3]) < 1e-12
    np.testing.assert_allclose(d["delta"], np.abs(h).max(), rtol=1e-12)
    np.testing.assert_allclose(np.einsum("ijx,x->ij", d["feet"] - d["graph"][0, 0], d["normal"]), 0, atol=1e-12)
    coarse, fine = d["meshes"]
    assert len(fine.pieces) > len(coarse.pieces)
    assert coarse.max_bound <= coarse.eps and fine.max_bound <= fine.eps


def test_fig9_goblets_share_one_graph_and_refine_with_tension(fb):
    meshes = fb.goblet_meshes()
    assert [m.beta2 for m in meshes] == [0.0, 5.0, 10.0, 20.0, 50.0]
    counts = [len(m.triangles) for m in meshes]
    assert all(a < b for a, b in zip(counts, counts[1:])), counts  # the caption says so
    assert all(m.max_bound <= fb.GOBLET_EPS for m in meshes)
    assert max(counts) < 20_000  # modest meshes keep the figure fast
