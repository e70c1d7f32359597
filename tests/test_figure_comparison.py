"""Every committed figure shows what its code draws now (each figure drawn once);
rendering_difference: rendering noise is no difference, a changed figure is one;
render_figures keeps a previous PNG only when it shows the same figure."""

import numpy as np
import pytest

from betaverify.report import collect_figures, render_figures
from betaverify.report.figures import NOISE_LEVELS, Figure, render_png, rendering_difference

import matplotlib.pyplot as plt  # noqa: E402  (after betaverify chose the Agg backend)

from .conftest import ROOT

FIGURES = collect_figures(ROOT)


@pytest.mark.parametrize("fig", FIGURES, ids=[f.name for f in FIGURES])
def test_committed_figure_is_what_its_code_draws(fig: Figure):
    """Drawn in this process, compared with the PNG an earlier run committed: the same
    figure up to rendering noise (which also shows that drawing is deterministic:
    seeded, no timestamps)."""
    drawn = fig.draw()
    assert isinstance(drawn, plt.Figure)
    axes = drawn.get_axes()
    assert axes and all(ax.lines or ax.collections or ax.patches or ax.images for ax in axes), "an empty panel"
    fresh = render_png(drawn)
    assert fresh[:8] == b"\x89PNG\r\n\x1a\n" and b"tIME" not in fresh and b"Software" not in fresh
    committed = ROOT / "reports" / fig.file
    assert committed.exists(), f"reports/{fig.file} is not committed: run 'betaverify report'"
    difference = rendering_difference(committed.read_bytes(), fresh)
    assert not difference, f"reports/{fig.file} is stale ({difference}): run 'betaverify report'"


def _curve_figure(shift: float = 0.0, title: str = "a curve"):
    """A smooth curve on fixed axes, moved up by ``shift`` (data units: the axes are
    1 unit over about 250 pixels)."""
    x = np.linspace(0.0, 1.0, 400)
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot(x, 0.5 + 0.3 * np.sin(7 * x) + shift, lw=1.2)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title(title)
    return fig


def _curve_png(shift: float = 0.0, title: str = "a curve") -> bytes:
    return render_png(_curve_figure(shift, title))


def test_identical_bytes_and_antialiasing_noise_are_no_difference():
    png = _curve_png()
    assert rendering_difference(png, png) == ""
    # Moved by a four-thousandth of a pixel: other bytes, antialiasing levels off by one.
    noisy = _curve_png(shift=1e-6)
    assert noisy != png and rendering_difference(png, noisy) == ""


@pytest.mark.parametrize("shift", [1e-4, 0.004, 0.05], ids=["a fortieth of a pixel", "one pixel", "far"])
def test_a_moved_curve_is_a_difference(shift):
    difference = rendering_difference(_curve_png(), _curve_png(shift=shift))
    assert "pixels differ" in difference


def test_a_changed_text_is_named():
    assert rendering_difference(_curve_png(title="angle 0°"), _curve_png(title="angle 3.2e-15°")) \
        == "text 'angle 0°' -> 'angle 3.2e-15°'"


def test_faint_noise_on_many_pixels_is_a_difference():
    """Shading noise is bounded in extent too: a figure that is faintly different
    everywhere (here the background) is a different figure."""
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1])
    old = render_png(fig)
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1])
    fig.patch.set_facecolor((1, 1, 1 - (NOISE_LEVELS // 2) / 255))
    assert "pixels differ" in rendering_difference(old, render_png(fig))


def test_size_and_unreadable_files_are_differences():
    fig, ax = plt.subplots(figsize=(4, 2))
    ax.plot([0, 1], [0, 1])
    assert rendering_difference(_curve_png(), render_png(fig)).startswith("size 440x330 -> 440x220")
    assert rendering_difference(b"not a png", _curve_png()).startswith("the old file is not a readable PNG")


def test_render_figures_keeps_the_previous_png_only_when_it_shows_the_same_figure():
    def figures(shift):
        return [Figure("tiny", "BB83", "4", "", "Paper: none. Here: a curve.", lambda: _curve_figure(shift))]

    first = render_figures(figures(0.0))["figures/tiny.png"]
    # Rendering noise keeps the previous bytes (and so the committed PNG); a change replaces them.
    assert render_figures(figures(1e-6), {"figures/tiny.png": first})["figures/tiny.png"] is first
    assert first != _curve_png(shift=1e-6)
    moved = render_figures(figures(0.01), {"figures/tiny.png": first})["figures/tiny.png"]
    assert moved != first and rendering_difference(first, moved)
    assert render_figures(figures(0.0), {"figures/other.png": first})["figures/tiny.png"] == first
