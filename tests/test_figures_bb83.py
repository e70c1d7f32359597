"""The BB83 figures (experiments/figures_bb83.py): each belongs to a section of the
paper and names a registered claim; a few captions are checked against what the
engine computes for the figure's own data. (That each draws what is committed:
tests/test_figure_comparison.py.)"""

import re
import sys

import numpy as np
import pytest

from betaverify.claims import Context, collect
from betaverify.report.figures import Figure, collect_figures

from .conftest import ROOT

FIGURES = [f for f in collect_figures(ROOT) if f.module.endswith("figures_bb83.py")]
BY_NAME = {f.name: f for f in FIGURES}
CLAIM_IDS = {c.id for c in collect(ROOT)}
SECTIONS = set(Context(ROOT / "papers").paper("BB83").sections)
MODULE = sys.modules["betaverify_figures.figures_bb83"]


def test_the_set_is_complete():
    expected = {
        "bb83-bspline-curve", "bb83-bspline-basis", "bb83-bspline-four-basis",
        "bb83-bias-curves", "bb83-bias-basis", "bb83-tension-curves", "bb83-tension-basis",
        "bb83-limit-beta2-inf", "bb83-limit-beta1-inf", "bb83-limit-beta1-0",
        "bb83-surfaces-uniform", "bb83-surfaces-continuous",
        "bb83-alpha-effects", "bb83-bias-kink", "bb83-tension-kink", "bb83-continuous-basis",
        "bb83-convex-hull", "bb83-double-vertex", "bb83-triple-vertex", "bb83-triple-interior-cusp",
        "bb83-closed-curve", "bb83-naive-translation", "bb83-naive-position", "bb83-naive-basis",
        "bb83-p5-tangents", "bb83-curvature-e26-vs-p5",
    }
    assert set(BY_NAME) == expected


@pytest.mark.parametrize("fig", FIGURES, ids=[f.name for f in FIGURES])
def test_figure_metadata_names_the_paper_a_section_and_a_registered_claim(fig: Figure):
    assert fig.name.startswith("bb83-") and fig.paper == "BB83"
    assert fig.section in SECTIONS, f"{fig.section!r} is not a BB83 section"
    assert fig.claim == "" or fig.claim in CLAIM_IDS, f"{fig.claim!r} is not a registered claim"
    # A caption says what the paper showed and what this figure shows.
    assert fig.caption.startswith(("Paper", "Beyond the paper")) and "Here" in fig.caption


# ----------------------------------------------------------------------------- captions vs engine


def test_p5_tangents_caption_matches_the_engine():
    """The caption quotes P5's printed unit tangents; the figure's curve must produce them."""
    from betaverify.numeric import ContinuousBetaSpline

    quoted = [tuple(map(float, m)) for m in re.findall(r"\((-?\d\.\d+), (-?\d\.\d+)\)", BY_NAME["bb83-p5-tangents"].caption)]
    assert len(quoted) == 3
    got = []
    for h in (MODULE.P5_INTERPOLANT, None):
        curve = ContinuousBetaSpline(MODULE.P5_VERTICES, np.full(5, 5.0), np.full(5, 2.0), interpolant=h)
        for seg, u in ((1, 1.0), (2, 0.0)):
            d = np.asarray(curve.derivatives_at(np.array([seg]), np.array([u]), 1)[1])[0]
            got.append(d / np.linalg.norm(d))
    p5_left, p5_right, e26_left, e26_right = got
    np.testing.assert_allclose(p5_left, quoted[0], atol=1e-5)
    np.testing.assert_allclose(p5_right, quoted[1], atol=1e-5)
    np.testing.assert_allclose(e26_left, quoted[2], atol=1e-5)
    np.testing.assert_allclose(e26_right, e26_left, atol=1e-12)


def test_tension_joint_moves_on_a_line_through_the_vertex_it_approaches():
    """bb83-tension-curves: joint t = 2 stays on the line through V_3 (not V_4, the E10 'V_i')."""
    from betaverify.numeric import UniformBetaSpline

    v = MODULE.POLYGON
    joints = np.array([np.asarray(UniformBetaSpline(v, 1.0, b2)(np.array([2.0])))[0] for b2 in (0.0, 3.0, 40.0, 1e4)])

    def off_line(p):
        d = joints[0] - p
        return np.abs((joints - p) @ np.array([-d[1], d[0]])) / np.linalg.norm(d)

    assert off_line(v[3]).max() < 1e-12
    assert off_line(v[4]).max() > 1e-2
    assert np.linalg.norm(joints[-1] - v[3]) < 1e-3 < np.linalg.norm(joints[0] - v[3])


def test_alpha_effects_change_only_the_two_segments_at_the_joint():
    from betaverify.numeric import ContinuousBetaSpline

    v = MODULE.WAVE
    base = ContinuousBetaSpline(v, np.ones(5), np.zeros(5))
    alpha1 = np.ones(5)
    alpha1[2] = 4.0
    moved = ContinuousBetaSpline(v, alpha1, np.zeros(5))
    change = np.linalg.norm(MODULE._points(moved) - MODULE._points(base), axis=1)
    per = np.array([change[s * MODULE.K : (s + 1) * MODULE.K + 1].max() for s in range(base.num_segments)])
    assert per[1] > 1e-2 and per[2] > 1e-2
    assert per[0] < 1e-12 and per[3] < 1e-12


def test_curvature_figure_shows_a_jump_for_p5_and_none_for_e26():
    from betaverify.numeric import ContinuousBetaSpline, joint_continuity

    alpha1 = np.array([3.0, 5.0, 4.0, 6.0, 3.0])
    alpha2 = np.array([2.0, 0.0, 6.0, 1.0, 3.0])
    jumps = {}
    for name, h in (("E26", None), ("P5", MODULE.P5_INTERPOLANT)):
        curve = ContinuousBetaSpline(MODULE.CURV_POLYGON, alpha1, alpha2, interpolant=h)
        jumps[name] = np.linalg.norm(np.asarray(joint_continuity(curve).curvature_jump), axis=-1)
    assert jumps["E26"].max() < 1e-10
    assert jumps["P5"].min() > 1e-2


def test_naive_translation_figure_data_differs_only_for_the_naive_scheme():
    from betaverify.numeric import ContinuousBetaSpline, NaiveBetaSpline

    shift = np.array([6.0, 4.0])
    alpha1, alpha2 = np.ones(5), np.array([0.0, 0.0, 3.0, 0.0, 0.0])
    gaps = {}
    for cls in (NaiveBetaSpline, ContinuousBetaSpline):
        q = MODULE._points(cls(MODULE.NAIVE_POLYGON, alpha1, alpha2))
        back = MODULE._points(cls(MODULE.NAIVE_POLYGON + shift, alpha1, alpha2)) - shift
        gaps[cls.__name__] = np.abs(back - q).max()
    assert gaps["NaiveBetaSpline"] > 1e-2
    assert gaps["ContinuousBetaSpline"] < 1e-12


def test_basis_function_helper_gives_every_basis_function():
    """The identity-vertex trick: the columns are B_0..B_{n-1}; uniform ones sum to one."""
    from betaverify.numeric import UniformBetaSpline

    t, basis = MODULE._basis_functions(UniformBetaSpline, 7, 2.0, 3.0)
    assert basis.shape == (len(t), 7)
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-13)
    # On segment s only B_s .. B_{s+3} are nonzero.
    inside = (t > 1.0) & (t < 2.0)
    assert np.abs(basis[inside][:, [0, 5, 6]]).max() < 1e-14
    assert basis[inside][:, 1:5].min() > 0
