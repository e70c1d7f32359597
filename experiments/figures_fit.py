"""Report figures: continuously-shaped Beta-splines fitted to real glyph outlines and to samples alone.

The outer contour of the letter "S" of DejaVu Sans (shipped with matplotlib) is
taken from ``matplotlib.textpath.TextPath`` (its quadratic Béziers flattened to a
polyline), resampled at equal arc length, with chord-length parameters. The control
vertices are the linear least-squares fit of a uniform cubic B-spline
(``beta1 = 1, beta2 = 0``: :func:`betaverify.fit.initial_polygon`), and
:func:`betaverify.fit.fit_shape` then fits the per-joint alphas on those
vertices: bias and tension move each span towards or away from its polygon. (Fitting the
vertices and the parameters as well is supported but slow to settle on this
shape, see the fitting notes in the report.) Deterministic: no randomness, fixed
font and sizes.
"""

from __future__ import annotations

import string

import numpy as np
from matplotlib.font_manager import FontProperties
from matplotlib.textpath import TextPath

from betaverify.fit import FitOptions, draw_fit, fit_many, fit_shape, initial_polygon
from betaverify.report.figures import figure

GLYPH, SAMPLES, VERTICES = "S", 240, 22


def glyph_outline(char: str = GLYPH, count: int = SAMPLES) -> np.ndarray:
    """``count`` points at equal arc length along the longest contour of ``char``."""
    path = TextPath((0, 0), char, size=10.0, prop=FontProperties(family="DejaVu Sans"))
    contour = max(path.to_polygons(closed_only=False), key=len)
    steps = np.linalg.norm(np.diff(contour, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    target = np.linspace(0.0, s[-1], count)
    return np.stack([np.interp(target, s, contour[:, k]) for k in range(2)], axis=1)


#: The printable ASCII glyphs but the space (the workload of ``experiments/bench_fit_glyphs.py``).
PRINTABLE = "".join(c for c in string.printable if c.isprintable() and not c.isspace())
#: The glyph sheet's glyphs, its samples per contour and cyclic vertices per contour.
SHEET, SHEET_SAMPLES, SHEET_VERTICES = string.ascii_uppercase + string.digits, 120, 10


def glyph_contours(chars: str, count: int) -> list[tuple[str, np.ndarray]]:
    """``(glyph, (count, 2) samples)`` of every contour of every glyph of ``chars`` (DejaVu Sans),
    at equal arc length around the closed contour."""
    out = []
    font = FontProperties(family="DejaVu Sans")
    for char in chars:
        for polygon in TextPath((0, 0), char, size=10.0, prop=font).to_polygons():
            closed = np.vstack([polygon, polygon[:1]]) if not np.allclose(polygon[0], polygon[-1]) else polygon
            steps = np.linalg.norm(np.diff(closed, axis=0), axis=1)
            s = np.concatenate([[0.0], np.cumsum(steps)])
            if s[-1] <= 0:
                continue
            target = np.linspace(0.0, s[-1], count, endpoint=False)
            out.append((char, np.stack([np.interp(target, s, closed[:, k]) for k in range(2)], axis=1)))
    return out


@figure(
    "fit-glyph-sheet",
    paper="BB83",
    section="5.5",
    caption=(
        f"Paper: §5.5 closes a curve by wrapping its vertex list. Here: every contour of the glyphs A-Z, 0-9 "
        f"of DejaVu Sans (matplotlib.textpath), {SHEET_SAMPLES} samples at equal arc length each, fitted as closed "
        f"continuously-shaped Beta-splines with {SHEET_VERTICES} cyclic vertices (the least-squares closed cubic "
        "B-spline at chord-length parameters), then the per-joint alphas on those vertices and parameters, all "
        "contours in one process (betaverify.fit.fit_many: one compile for the size bucket); samples grey, fitted "
        "curves blue; a contour that did not converge is drawn red."
    ),
)
def glyph_sheet_figure():
    import matplotlib.pyplot as plt

    shapes = glyph_contours(SHEET, SHEET_SAMPLES)
    starts = [initial_polygon(p, SHEET_VERTICES, closed=True) for _, p in shapes]
    problems = [(v, p, t) for (_, p), (v, t) in zip(shapes, starts)]
    results = [r for _, r in fit_many(problems, options=FitOptions(closed=True))]
    fig, ax = plt.subplots(figsize=(12, 3.6))
    columns, pitch = 12, (9.0, 12.0)
    for glyph_index, char in enumerate(SHEET):
        offset = np.array([glyph_index % columns * pitch[0], -(glyph_index // columns) * pitch[1]])
        for (owner, samples), result in zip(shapes, results):
            if owner != char:
                continue
            curve = result.curve()
            t = np.linspace(0.0, curve.num_segments, 24 * curve.num_segments + 1)
            q = np.asarray(curve(t)) + offset
            ax.plot(*(samples + offset).T, ".", color="0.65", ms=1.0)
            ax.plot(*q.T, "-", color="tab:blue" if result.converged else "tab:red", lw=0.9)
    ax.set_aspect("equal")
    ax.set_axis_off()
    rms = np.array([r.rms for r in results])
    converged = sum(r.converged for r in results)
    ax.set_title(f"{len(results)} contours of {len(SHEET)} glyphs: {converged} converged; RMS median {np.median(rms):.1e}, "
                 f"max {rms.max():.1e} (font units, glyph height about 7)", fontsize=9)
    fig.tight_layout()
    return fig


def fit_glyph():
    samples = glyph_outline()
    vertices, params = initial_polygon(samples, VERTICES)
    options = FitOptions(smooth=1e-3, rtol=1e-9, atol=1e-9, max_steps=100)
    return fit_shape(vertices, samples, params, options=options), samples


@figure(
    "fit-glyph-outline",
    paper="BB83",
    section="5.2",
    caption=(
        "Paper: §5.2 varies the shape parameters locally, joint by joint. Here: the alphas (and the control "
        "vertices) of a continuously-shaped Beta-spline are fitted with optimistix Levenberg-Marquardt to "
        f"{SAMPLES} points of the outline of the glyph '{GLYPH}' (DejaVu Sans, matplotlib.textpath), chord-length "
        "parameters, vertices from a least-squares cubic B-spline (beta1 = 1, beta2 = 0), then the alphas fitted; left: samples, fitted curve and control polygon; right: the fitted alpha1, alpha2 per joint."
    ),
)
def glyph_fit_figure():
    result, samples = fit_glyph()
    state = "converged" if result.converged else result.status
    if result.at_bound:
        state += f", {len(result.at_bound)} tensions on their bound 0"
    title = f"glyph '{GLYPH}': RMS {result.rms:.2g}, max {result.max_residual:.2g} (font units), {state}"
    # Not the step count: the path of Levenberg-Marquardt to the same minimum, and so the
    # count, changes with the last bits the CPU's SIMD code rounds (seen: 168 and 186).
    return draw_fit(result, samples, title=title, show_iterations=False)


def _test_shapes(count: int = 300, sigma: float = 0.02):
    """The curves of the fitting issue: a closed circle, a 3/4 arc and a two-arc "S" (unit radius),
    and the S with Gaussian noise of ``sigma`` per coordinate (fixed seed)."""
    full = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    arc = np.linspace(0.0, 1.5 * np.pi, count)
    half = np.linspace(0.0, np.pi, count // 2)
    top = np.c_[np.cos(np.pi / 2 + half), 1 + np.sin(np.pi / 2 + half)]
    bottom = np.c_[np.sin(half), -1 + np.cos(half)][1:]
    s_curve = np.r_[top, bottom]
    noisy = s_curve + np.random.default_rng(2026).normal(scale=sigma, size=s_curve.shape)
    return [
        ("circle, closed", np.c_[np.cos(full), np.sin(full)], True),
        ("3/4 arc", np.c_[np.cos(arc), np.sin(arc)], False),
        ("S (two arcs)", s_curve, False),
        (f"S, noise sigma = {sigma:g}", noisy, False),
    ]


@figure(
    "fit-from-samples",
    paper="BB83",
    section="5.5",
    caption=(
        "Paper: §5.2 varies the shape per joint, §5.5 closes a curve by wrapping its vertex list. Here: "
        "continuously-shaped Beta-splines fitted by `betaverify fit --vertices 10` from the samples alone "
        "(start: the least-squares cubic B-spline at chord length; then per-joint alphas and the sample "
        "parameters by Levenberg-Marquardt): a closed circle (no gap at the seam), a 3/4 arc, an S of two "
        "arcs, and the S with noise; RMS of the sample distances relative to the curve's size."
    ),
)
def fit_from_samples_figure():
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(12, 3.4))
    for ax, (name, samples, closed) in zip(axes, _test_shapes()):
        result = fit_shape(10, samples, options=FitOptions(closed=closed))
        curve = result.curve()
        t = np.linspace(0.0, curve.num_segments, 60 * curve.num_segments + 1)
        q = np.asarray(curve(t))
        polygon = np.concatenate([result.vertices, result.vertices[:1]]) if closed else result.vertices
        size = float(np.ptp(samples, axis=0).max())
        ax.plot(polygon[:, 0], polygon[:, 1], "o--", color="0.6", lw=0.7, ms=2.5)
        ax.plot(samples[:, 0], samples[:, 1], ".", color="tab:orange", ms=1.5)
        ax.plot(q[:, 0], q[:, 1], "-", color="tab:blue", lw=1.0)
        ax.set_aspect("equal")
        # Not which convergence test fired: near two thresholds it changes with the last bits
        # that the CPU's SIMD code rounds (seen: "gradient" and "solver-tolerance").
        state = "converged" if result.converged else "NOT converged"
        ax.set_title(f"{name}\nRMS {result.rms / size:.1e} of size, {state}", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    return fig
