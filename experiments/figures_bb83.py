"""The figures of BB83 (Barsky & Beatty, "Varying the Betas in Beta-splines"), redrawn.

The paper's figures were lost in transcription; the text around each one says what
it showed, and every figure here is drawn from the numeric engine
(:mod:`betaverify.numeric`) so that it shows what the engine computes, not a sketch.

Conventions of the engine (DESIGN.md): ``n`` control vertices give ``n - 3`` segments;
segment ``s`` is ``V_s b_{-2} + V_{s+1} b_{-1} + V_{s+2} b_0 + V_{s+3} b_1`` on
``t in [s, s + 1]``, and joint ``j`` (at ``t = j``) lies near ``V_{j+1}``. In the
paper's E10 indexing segment ``s`` is ``Q_{s+2}``.

Basis functions are never evaluated by hand: a curve whose control vertices are the
rows of the identity matrix ``I_n`` has ``Q(t) = sum_k e_k B_k(t)``, so coordinate
``k`` of the curve *is* the basis function ``B_k(t)`` of that scheme (uniform,
continuously-shaped or naive), whatever its shape parameters.

Curvature is ``kappa = |K|`` with ``K`` from E12 (:meth:`curvature`). Plots of
``kappa(t)`` draw each segment separately, sampled on ``[s, s + 1 - 1e-9]``, so a
jump at a joint shows as a gap between the left and the right limit instead of being
bridged by a line.

Determinism: every figure has a fixed size, no randomness (control polygons are
fixed tables) and no timestamps; :func:`betaverify.report.figures.render_png`
strips the PNG metadata.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from mpl_toolkits.mplot3d import Axes3D  # noqa: E402,F401  (registers the 3-D projection)

from betaverify.numeric import (  # noqa: E402
    ContinuousBetaSpline,
    ContinuousBetaSplineSurface,
    Interpolant,
    NaiveBetaSpline,
    UniformBetaSpline,
    UniformBetaSplineSurface,
    closed_curve,
    double_end,
    joint_continuity,
    triple_end,
)
from betaverify.report.figures import figure  # noqa: E402

#: Samples per segment: enough for smooth lines at the report's size, few enough that
#: the whole set draws in seconds.
K = 48
#: Left limits at a joint are taken this far before it (the derivatives are smooth
#: on the closed segment, so the error is of this order).
EPS = 1e-9

#: The control polygon used by most curve figures (seven vertices, four segments).
POLYGON = np.array([[0.0, 0.0], [1.0, 2.2], [3.0, 3.0], [4.2, 1.0], [6.0, 0.4], [7.0, 2.4], [8.6, 3.0]])

#: Quintic Hermite with constant nonzero end derivatives, as in program P5 (d1u = 5, d2u = 3).
P5_INTERPOLANT = Interpolant.hermite(2, 5, 3)

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]

#: What float64 evaluation of these curves cannot tell from zero. A printed or plotted
#: value under it would be rounding noise, which differs between CPUs (SIMD code paths),
#: so a figure shows "< ROUNDING" or draws it at ROUNDING instead.
ROUNDING = 1e-12


# ----------------------------------------------------------------------------- helpers


def _t(curve, k: int = K) -> np.ndarray:
    """Global parameters covering the whole curve, ``k`` per segment (ends included)."""
    return np.linspace(0.0, float(curve.num_segments), curve.num_segments * k + 1)


def _at_least_rounding(x: float, floor: float = ROUNDING) -> str:
    """``x`` to two digits, or ``"< floor"`` if it is below it (rounding noise); NaN stays NaN."""
    return f"< {floor:.0e}" if x < floor else f"{x:.1e}"


def _rounding_floor(ax) -> None:
    """The log-scaled bar panel ``ax`` with bars under ROUNDING drawn at it, and the line that says so."""
    ax.axhline(ROUNDING, color="k", ls=":", lw=0.8, label=f"rounding floor {ROUNDING:.0e}")
    ax.set_yscale("log")
    ax.set_ylim(ROUNDING / 100, 10)


def _points(curve, k: int = K) -> np.ndarray:
    return np.asarray(curve(_t(curve, k)))


def _segment_t(curve, k: int = K) -> np.ndarray:
    """``(segments, k)`` parameters: segment ``s`` on ``[s, s + 1 - EPS]`` (last one to ``s + 1``)."""
    u = np.linspace(0.0, 1.0 - EPS, k)
    t = np.arange(curve.num_segments)[:, None] + u[None, :]
    t[-1, -1] = float(curve.num_segments)
    return t


def _curvature_by_segment(curve, k: int = K) -> tuple[np.ndarray, np.ndarray]:
    t = _segment_t(curve, k)
    return t, np.asarray(curve.curvature(t))


def _joints(points: np.ndarray, k: int = K) -> np.ndarray:
    """The joints ``Q(j)``, ``j = 0 .. n - 3``, picked from points sampled by :func:`_points`."""
    return points[::k]


def _polygon(ax, v, label: str | None = "control polygon", **kw) -> None:
    v = np.asarray(v)
    style = dict(color="0.55", lw=0.9, ls="--", marker="o", ms=3.5, zorder=1)
    style.update(kw)
    ax.plot(v[:, 0], v[:, 1], label=label, **style)


def _label_vertices(ax, v, names=None, offset=(0.08, 0.1), fontsize=7) -> None:
    v = np.asarray(v)
    for k, p in enumerate(v):
        name = names[k] if names is not None else f"$V_{{{k}}}$"
        ax.annotate(name, p, xytext=offset, textcoords="offset fontsize", fontsize=fontsize, color="0.3")


def _equal(ax) -> None:
    ax.set_aspect("equal", adjustable="datalim")
    ax.tick_params(labelsize=7)


def _basis_functions(cls, n: int, *args, k: int = K, **kw) -> tuple[np.ndarray, np.ndarray]:
    """``(t, B)`` with ``B[:, i] = B_i(t)`` of the scheme ``cls(V, *args, **kw)``.

    The vertices are pairs of columns of the identity ``I_n``, so each curve gives two
    basis functions; using ``(n, 2)`` vertices (the shape of the plane curves) lets JAX
    reuse the compiled evaluation of the plane curves with ``n`` vertices.
    """
    eye = np.eye(n)
    out = []
    for first in range(0, n, 2):
        cols = [first, min(first + 1, n - 1)]
        curve = cls(eye[:, cols], *args, **kw)
        t = _t(curve, k)
        out.append(np.asarray(curve(t)))
    return t, np.concatenate(out, axis=1)[:, :n]


def _hull(ax, pts, **kw) -> None:
    """Shade the convex hull of a few 2-D points (gift wrapping; at most four points here)."""
    pts = np.unique(np.asarray(pts), axis=0)
    start = pts[np.lexsort((pts[:, 1], pts[:, 0]))[0]]
    hull, p = [], start
    while True:
        hull.append(p)
        q = pts[0] if not np.array_equal(pts[0], p) else pts[1]
        for r in pts:
            cross = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
            if cross < 0 or (cross == 0 and np.linalg.norm(r - p) > np.linalg.norm(q - p)):
                q = r
        p = q
        if np.array_equal(p, start) or len(hull) > len(pts):
            break
    style = dict(alpha=0.15, lw=0.8)
    style.update(kw)
    ax.add_patch(Polygon(np.array(hull), closed=True, **style))


def _distance_to_polyline(points, poly) -> np.ndarray:
    """Distance of each point to the polyline ``poly`` (for the beta2 -> oo limit)."""
    a, b = poly[:-1][None], poly[1:][None]
    p = points[:, None]
    ab = b - a
    lam = np.clip(np.sum((p - a) * ab, -1) / np.sum(ab * ab, -1), 0.0, 1.0)
    return np.min(np.linalg.norm(p - (a + lam[..., None] * ab), axis=-1), axis=1)


# ----------------------------------------------------------------------------- §2-3


@figure(
    "bb83-bspline-curve",
    paper="BB83",
    section="2",
    caption=(
        "Paper (§2): a control polygon with the curve it defines, then the coordinate Y(u) of that curve "
        "plotted against u, and Y(u) as the sum of the basis functions weighted by the y-coordinates "
        "(with V_0 and V_6 appearing twice). Here: the uniform cubic B-spline (beta1 = 1, beta2 = 0) of a "
        "seven-vertex polygon with doubled end vertices; middle, Y(t); right, the weighted basis functions "
        "y_k B_k(t) (thin) and their sum, which is Y(t) (thick)."
    ),
)
def bspline_curve():
    curve = double_end(UniformBetaSpline(POLYGON, 1.0, 0.0))
    names = ["$V_0$", "$V_0$"] + [f"$V_{{{k}}}$" for k in range(1, 7)] + ["$V_6$"]
    t = _t(curve)
    q = np.asarray(curve(t))
    _, basis = _basis_functions(UniformBetaSpline, curve.vertices.shape[0], 1.0, 0.0)
    y = np.asarray(curve.vertices)[:, 1]
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.3), constrained_layout=True)
    _polygon(axs[0], POLYGON)
    axs[0].plot(q[:, 0], q[:, 1], color=COLORS[0], lw=1.8, label="Q(t)")
    _label_vertices(axs[0], POLYGON)
    axs[0].set_title("curve and control polygon", fontsize=9)
    axs[0].legend(fontsize=7, loc="lower right")
    _equal(axs[0])
    axs[1].plot(t, q[:, 1], color=COLORS[0], lw=1.8)
    axs[1].set_xlabel("t", fontsize=8)
    axs[1].set_ylabel("Y(t)", fontsize=8)
    axs[1].set_title("Y plotted against the parameter", fontsize=9)
    for k in range(basis.shape[1]):
        axs[2].plot(t, y[k] * basis[:, k], lw=0.9, color=COLORS[k % len(COLORS)])
        peak = np.argmax(basis[:, k])
        if y[k] * basis[peak, k] > 0.05:
            axs[2].annotate(names[k], (t[peak], y[k] * basis[peak, k]), fontsize=6, ha="center", va="bottom")
    axs[2].plot(t, basis @ y, color="k", lw=2.0, alpha=0.6, label="sum = Y(t)")
    axs[2].set_xlabel("t", fontsize=8)
    axs[2].set_title("$y_k B_k(t)$ and their sum", fontsize=9)
    axs[2].legend(fontsize=7)
    for ax in axs[1:]:
        ax.tick_params(labelsize=7)
        for j in range(curve.num_segments + 1):
            ax.axvline(j, color="0.85", lw=0.6, zorder=0)
    return fig


@figure(
    "bb83-bspline-basis",
    paper="BB83",
    section="3",
    claim="BB83:E7",
    caption=(
        "Paper (§3): the uniform cubic B-spline basis function, made of the four segments b_1, b_0, b_-1, "
        "b_-2 (numbered right to left), zero outside four intervals. Here: the basis function B_3 of the "
        "engine's uniform cubic B-spline (beta1 = 1, beta2 = 0), obtained as one coordinate of a curve whose "
        "control vertices are the unit vectors; each knot interval is coloured by the basis segment that "
        "lives there. It is C2, peaks at 2/3 at its centre knot and is 1/6 at the neighbouring knots."
    ),
)
def bspline_basis():
    t, basis = _basis_functions(UniformBetaSpline, 7, 1.0, 0.0)
    b = basis[:, 3]
    fig, ax = plt.subplots(figsize=(6.2, 3.0), constrained_layout=True)
    names = ["$b_1$", "$b_0$", "$b_{-1}$", "$b_{-2}$"]
    for s in range(4):
        m = (t >= s) & (t <= s + 1)
        ax.plot(t[m], b[m], color=COLORS[s], lw=2.2, label=names[s])
    ax.set_xticks(range(5), ["$u_{i-2}$", "$u_{i-1}$", "$u_i$", "$u_{i+1}$", "$u_{i+2}$"], fontsize=8)
    for j in range(5):
        ax.axvline(j, color="0.88", lw=0.6, zorder=0)
    for j in (1, 2, 3):
        ax.annotate(f"{b[np.argmin(abs(t - j))]:.4f}", (j, b[np.argmin(abs(t - j))]), xytext=(4, 4),
                    textcoords="offset points", fontsize=7)
    ax.set_ylabel("B(u)", fontsize=8)
    ax.set_xlim(0, 4)
    ax.legend(fontsize=7, title="segment", title_fontsize=7)
    ax.tick_params(labelsize=7)
    return fig


@figure(
    "bb83-bspline-four-basis",
    paper="BB83",
    section="3",
    claim="BB83:E9",
    caption=(
        "Paper (§3): the four basis functions that are nonzero on the i-th interval. Here: B_{i-2}, B_{i-1}, "
        "B_i and B_{i+1} of the uniform cubic B-spline over their supports, with the shaded interval "
        "[u_{i-1}, u_i] where exactly these four are nonzero (so E8 reduces to E9); on it each contributes one "
        "of its segments (b_-2, b_-1, b_0, b_1, drawn thick) and the four sum to one (black)."
    ),
)
def bspline_four_basis():
    t, basis = _basis_functions(UniformBetaSpline, 10, 1.0, 0.0)
    # Interval [u_{i-1}, u_i] = segment 3 (t in [3, 4]); it uses V_3 .. V_6.
    fig, ax = plt.subplots(figsize=(6.6, 3.0), constrained_layout=True)
    ax.axvspan(3, 4, color="0.9", zorder=0)
    names = ["$B_{i-2}$", "$B_{i-1}$", "$B_i$", "$B_{i+1}$"]
    seg = ["$b_{-2}$", "$b_{-1}$", "$b_0$", "$b_1$"]
    inside = (t >= 3) & (t <= 4)
    for r, k in enumerate(range(3, 7)):
        ax.plot(t, basis[:, k], color=COLORS[r], lw=1.0)
        ax.plot(t[inside], basis[inside, k], color=COLORS[r], lw=2.6, label=f"{names[r]} ({seg[r]} there)")
    ax.plot(t[inside], basis[inside].sum(axis=1), color="k", lw=1.4, label="sum on the interval")
    ax.set_xlim(0, 7)
    ax.set_xticks([3, 4], ["$u_{i-1}$", "$u_i$"], fontsize=8)
    ax.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, 1.2))
    ax.tick_params(labelsize=7)
    return fig


# ----------------------------------------------------------------------------- §4


BIAS = (0.25, 0.5, 1.0, 2.0, 4.0)
TENSION = (0.0, 2.0, 10.0, 50.0, 200.0)


@figure(
    "bb83-bias-curves",
    paper="BB83",
    section="4",
    claim="BB83:4-bias",
    caption=(
        "Paper (§4): uniformly-shaped Beta-spline curves of one control polygon for several values of the "
        "bias beta1 (beta2 = 0). Here: beta1 = 0.25, 0.5, 1, 2, 4, joints marked. For beta1 > 1 each segment "
        "follows the tangent at its left joint longer (the curve is pulled to the right of every joint), for "
        "beta1 < 1 the reverse; beta1 = 1 is the B-spline."
    ),
)
def bias_curves():
    fig, ax = plt.subplots(figsize=(7.0, 3.3), constrained_layout=True)
    _polygon(ax, POLYGON)
    for c, b1 in zip(COLORS, BIAS):
        curve = UniformBetaSpline(POLYGON, b1, 0.0)
        q = _points(curve)
        j = _joints(q)
        ax.plot(q[:, 0], q[:, 1], color=c, lw=1.4, label=f"$\\beta_1$ = {b1:g}")
        ax.plot(j[:, 0], j[:, 1], "o", color=c, ms=3)
    _label_vertices(ax, POLYGON)
    ax.legend(fontsize=7, loc="lower right")
    _equal(ax)
    return fig


@figure(
    "bb83-bias-basis",
    paper="BB83",
    section="4",
    claim="BB83:4-bias",
    caption=(
        "Paper (§4): the basis functions for several beta1, each with a jump in slope at the knots set by "
        "beta1. Here: the Beta-spline basis function (beta2 = 0) for beta1 = 0.25, 0.5, 1, 2, 4, drawn from "
        "the engine; the legend gives the measured ratio right/left of its slopes at the knot u_{i-1} "
        "(one-sided autodiff derivatives), which equals beta1 as E14 requires."
    ),
)
def bias_basis():
    fig, ax = plt.subplots(figsize=(6.6, 3.2), constrained_layout=True)
    for c, b1 in zip(COLORS, BIAS):
        # Coordinate 0 of this curve is B_3 (peak at t = 2); t = 1 is the knot u_{i-1}.
        curve = UniformBetaSpline(np.eye(7)[:, [3, 4]], b1, 0.0)
        t = _t(curve)
        b = np.asarray(curve(t))[:, 0]
        left = np.asarray(curve.derivatives_at(np.array([0]), np.array([1.0]), 1)[1])[0, 0]
        right = np.asarray(curve.derivatives_at(np.array([1]), np.array([0.0]), 1)[1])[0, 0]
        ax.plot(t, b, color=c, lw=1.4, label=f"$\\beta_1$ = {b1:g}  (slope ratio {right / left:.3g})")
    ax.set_xlim(0, 4)
    ax.set_xticks(range(5), ["$u_{i-2}$", "$u_{i-1}$", "$u_i$", "$u_{i+1}$", "$u_{i+2}$"], fontsize=8)
    for j in range(5):
        ax.axvline(j, color="0.88", lw=0.6, zorder=0)
    ax.legend(fontsize=7)
    ax.tick_params(labelsize=7)
    return fig


@figure(
    "bb83-tension-curves",
    paper="BB83",
    section="4",
    claim="BB83:4-tension-joint",
    caption=(
        "Paper (§4): curves for increasing tension beta2; the text says each joint moves along a vector "
        "through a control vertex, towards it as beta2 grows, flattening the curve. Here (beta1 = 1): left, "
        "the curves for beta2 = 0, 2, 10, 50, 200; right, the joint near V_3 for a sweep of beta2 from 0 to "
        "1000 (dots) lies on the dashed line through that vertex and approaches it. The vertex the joint "
        "moves towards is the one it lies next to: V_{i-1} for the joint of Q_{i-1} and Q_i in E10's "
        "indexing, not V_i as printed (see the erratum)."
    ),
)
def tension_curves():
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.4), constrained_layout=True, gridspec_kw={"width_ratios": [1.6, 1]})
    for ax in axs:
        _polygon(ax, POLYGON, label="control polygon" if ax is axs[0] else None)
    for c, b2 in zip(COLORS, TENSION):
        curve = UniformBetaSpline(POLYGON, 1.0, b2)
        q = _points(curve)
        j = _joints(q)
        axs[0].plot(q[:, 0], q[:, 1], color=c, lw=1.3, label=f"$\\beta_2$ = {b2:g}")
        axs[0].plot(j[:, 0], j[:, 1], "o", color=c, ms=3)
        axs[1].plot(q[:, 0], q[:, 1], color=c, lw=1.0)
    # Joint t = 2 lies next to V_3.
    sweep = np.concatenate([[0.0], np.geomspace(0.05, 1000.0, 30)])
    joint = np.array([_points(UniformBetaSpline(POLYGON, 1.0, b2))[2 * K] for b2 in sweep])
    v = POLYGON[3]
    d = joint[0] - v
    line = v + np.linspace(-0.3, 1.4, 2)[:, None] * d
    axs[1].plot(line[:, 0], line[:, 1], "k--", lw=0.8, label="line through $V_3$ and the joint at $\\beta_2 = 0$")
    axs[1].scatter(joint[:, 0], joint[:, 1], c=np.log1p(sweep), cmap="viridis", s=10, zorder=3,
                   label="joint, $\\beta_2$ = 0 .. 1000")
    off = np.abs((joint - v) @ np.array([-d[1], d[0]])) / np.linalg.norm(d)
    axs[1].set_title(f"largest distance of a joint from the line: {_at_least_rounding(off.max())}", fontsize=8)
    lo, hi = np.minimum(joint.min(0), v) - 0.35, np.maximum(joint.max(0), v) + 0.35
    axs[1].set_xlim(lo[0], hi[0])
    axs[1].set_ylim(lo[1], hi[1])
    _label_vertices(axs[0], POLYGON)
    _label_vertices(axs[1], POLYGON[3:4], names=["$V_3$"], fontsize=8)
    axs[0].legend(fontsize=7, loc="lower right")
    axs[1].legend(fontsize=7, loc="lower left")
    _equal(axs[0])
    axs[1].set_aspect("equal")
    axs[1].tick_params(labelsize=7)
    return fig


@figure(
    "bb83-tension-basis",
    paper="BB83",
    section="4",
    claim="BB83:4-beta2-basis",
    caption=(
        "Paper (§4): the basis functions for increasing beta2; the peak approaches one and the tails in the "
        "outer intervals approach zero. Here: the Beta-spline basis function (beta1 = 1) for beta2 = 0, 2, "
        "10, 50, 200; the legend gives its value at the centre knot, tending to 1."
    ),
)
def tension_basis():
    fig, ax = plt.subplots(figsize=(6.6, 3.2), constrained_layout=True)
    for c, b2 in zip(COLORS, TENSION):
        t, basis = _basis_functions(UniformBetaSpline, 7, 1.0, b2)
        b = basis[:, 3]
        ax.plot(t, b, color=c, lw=1.4, label=f"$\\beta_2$ = {b2:g}  (peak {b[np.argmin(abs(t - 2))]:.3f})")
    ax.set_xlim(0, 4)
    ax.set_xticks(range(5), ["$u_{i-2}$", "$u_{i-1}$", "$u_i$", "$u_{i+1}$", "$u_{i+2}$"], fontsize=8)
    for j in range(5):
        ax.axvline(j, color="0.88", lw=0.6, zorder=0)
    ax.legend(fontsize=7)
    ax.tick_params(labelsize=7)
    return fig


@figure(
    "bb83-limit-beta2-inf",
    paper="BB83",
    section="4",
    claim="BB83:4-limit-beta2-inf",
    caption=(
        "Paper (§4, text): as beta2 -> infinity the curve converges to the control polygon and interpolates "
        "the vertices. Here (beta1 = 1, large finite beta2): left, curves for beta2 = 0, 10, 100, 1000, "
        "10^4 closing in on the polygon; right, the largest distance from the curve to the polygon against "
        "beta2, falling like 1/beta2."
    ),
)
def limit_beta2_inf():
    values = (0.0, 10.0, 100.0, 1e3, 1e4)
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.3), constrained_layout=True, gridspec_kw={"width_ratios": [1.6, 1]})
    _polygon(axs[0], POLYGON)
    for c, b2 in zip(COLORS, values):
        q = _points(UniformBetaSpline(POLYGON, 1.0, b2))
        axs[0].plot(q[:, 0], q[:, 1], color=c, lw=1.2, label=f"$\\beta_2$ = {b2:g}")
    axs[0].legend(fontsize=7, loc="lower right")
    _equal(axs[0])
    # Interior segments only: the end segments of an open curve do not reach V_0, V_6.
    sweep = np.geomspace(1.0, 1e5, 21)
    dist = [_distance_to_polyline(_points(UniformBetaSpline(POLYGON, 1.0, b2)), POLYGON).max() for b2 in sweep]
    axs[1].loglog(sweep, dist, "o-", ms=3, color=COLORS[0], label="max distance to the polygon")
    axs[1].loglog(sweep, dist[-1] * sweep[-1] / sweep, "k--", lw=0.8, label="$\\propto 1/\\beta_2$")
    axs[1].set_xlabel("$\\beta_2$", fontsize=8)
    axs[1].legend(fontsize=7)
    axs[1].tick_params(labelsize=7)
    return fig


def _limit_panel(ax, b1_values, b2: float, target, title: str) -> None:
    """Curves for several beta1 at fixed beta2, segment 1 drawn thick, ``target`` the limit line."""
    _polygon(ax, POLYGON, label=None)
    for c, b1 in zip(COLORS, b1_values):
        curve = UniformBetaSpline(POLYGON, b1, b2)
        q = _points(curve)
        ax.plot(q[:, 0], q[:, 1], color=c, lw=0.8, alpha=0.45)
        seg = q[K : 2 * K + 1]
        ax.plot(seg[:, 0], seg[:, 1], color=c, lw=2.6, alpha=0.85, label=f"$\\beta_1$ = {b1:g}")
    if target is not None:
        a, b = POLYGON[target[0]], POLYGON[target[1]]
        ax.plot([a[0], b[0]], [a[1], b[1]], color="k", lw=3.5, alpha=0.18,
                label=f"limit of $Q_3$: $V_{target[0]}V_{target[1]}$")
    ax.set_title(title, fontsize=8)
    _label_vertices(ax, POLYGON)
    ax.legend(fontsize=6.5, loc="lower right")
    _equal(ax)


@figure(
    "bb83-limit-beta1-inf",
    paper="BB83",
    section="4",
    claim="BB83:4-limit-beta1-inf",
    caption=(
        "Paper (§4, text): for any beta2, as beta1 -> infinity segment Q_i tends to the straight line from "
        "V_{i-2} to V_{i-1}. Here: beta1 = 1, 4, 16, 64 with beta2 = 0 (left) and beta2 = 10 (right); the "
        "thick piece is the segment Q_3 (vertices V_1..V_4), which straightens onto V_1V_2 (grey band) in "
        "both cases."
    ),
)
def limit_beta1_inf():
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.2), constrained_layout=True)
    for ax, b2 in zip(axs, (0.0, 10.0)):
        _limit_panel(ax, (1.0, 4.0, 16.0, 64.0), b2, (1, 2), f"$\\beta_2$ = {b2:g}")
    return fig


@figure(
    "bb83-limit-beta1-0",
    paper="BB83",
    section="4",
    claim="BB83:4-limit-beta1-0",
    caption=(
        "Paper (§4, text): as beta1 -> 0 with beta2 = 0, Q_i tends to the straight line from V_i to V_{i+1}; "
        "with beta2 != 0 the limit segment is in general not straight. Here: beta1 = 1, 0.25, 0.05, 0.01 "
        "with beta2 = 0 (left: the thick segment Q_3, vertices V_1..V_4, straightens onto V_3V_4) and "
        "beta2 = 10 (right: it stays curved)."
    ),
)
def limit_beta1_0():
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.2), constrained_layout=True)
    _limit_panel(axs[0], (1.0, 0.25, 0.05, 0.01), 0.0, (3, 4), "$\\beta_2$ = 0")
    _limit_panel(axs[1], (1.0, 0.25, 0.05, 0.01), 10.0, (3, 4), "$\\beta_2$ = 10")
    return fig


# ----------------------------------------------------------------------------- §4.1 and §5.7 surfaces

#: A 6 x 6 control mesh (four 3 x 3 patches... of 3 x 3 = 9 patches): a raised block in a flat sheet.
MESH_HEIGHT = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.4, 0.8, 0.6, 0.2, 0.0],
        [0.0, 0.9, 2.0, 1.6, 0.6, 0.0],
        [0.0, 0.7, 1.8, 2.2, 0.9, 0.0],
        [0.0, 0.2, 0.6, 0.9, 0.3, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ]
)


def _mesh() -> np.ndarray:
    i, j = np.meshgrid(np.arange(6.0), np.arange(6.0), indexing="ij")
    return np.stack([i, j, MESH_HEIGHT], axis=-1)


def _surface_panel(ax, surface, title: str, grid: int = 25) -> np.ndarray:
    """Draw the control mesh (dashed) and the surface on a ``grid x grid`` parameter grid; return the grid points."""
    mu, mv = surface.num_patches
    tu, tv = np.meshgrid(np.linspace(0, mu, grid), np.linspace(0, mv, grid), indexing="ij")
    p = np.asarray(surface(tu, tv))
    mesh = np.asarray(surface.vertices)
    ax.plot_wireframe(mesh[..., 0], mesh[..., 1], mesh[..., 2], color="0.6", lw=0.5, linestyle="--")
    ax.plot_surface(p[..., 0], p[..., 1], p[..., 2], cmap="viridis", lw=0.2, edgecolor="k", alpha=0.85,
                    rstride=1, cstride=1, antialiased=False)
    ax.set_title(title, fontsize=8)
    ax.view_init(elev=28, azim=-58)
    ax.set_zlim(0, 2.3)
    ax.tick_params(labelsize=6)
    return p


@figure(
    "bb83-surfaces-uniform",
    paper="BB83",
    section="4.1",
    claim="BB83:4.1-G2",
    caption=(
        "Paper (§4.1): uniformly-shaped Beta-spline surfaces of one control mesh with beta2 = 0 and "
        "beta2 = 25. Here: the tensor-product surface (E20) of a 6 x 6 control mesh (dashed), beta1 = 1, "
        "with beta2 = 0 (left) and 25 (right); the higher tension pulls the surface towards the mesh. The "
        "G2 across the patch boundaries is the claim's exact check; the figure only shows the shapes."
    ),
)
def surfaces_uniform():
    fig = plt.figure(figsize=(10, 4.0), constrained_layout=True)
    for k, b2 in enumerate((0.0, 25.0)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        _surface_panel(ax, UniformBetaSplineSurface(_mesh(), 1.0, b2), f"$\\beta_2$ = {b2:g}")
    return fig


@figure(
    "bb83-surfaces-continuous",
    paper="BB83",
    section="5.7",
    claim="BB83:5.7-G2",
    caption=(
        "Paper (§5.7): continuously-shaped surfaces, beta2 = 0 except at the indicated mesh points. Here: "
        "the same 6 x 6 mesh with corner values alpha1 = 1 everywhere and alpha2 = 0 except 40 at one patch "
        "corner and 15 at another (marked), interpolated inside each patch by E28; the surface is pulled "
        "towards the mesh only near those corners. Left, all alpha2 = 0 for comparison."
    ),
)
def surfaces_continuous():
    fig = plt.figure(figsize=(10, 4.0), constrained_layout=True)
    a1 = np.ones((4, 4))
    a2 = np.zeros((4, 4))
    a2[1, 1], a2[2, 2] = 15.0, 40.0
    for k, alpha2 in enumerate((np.zeros((4, 4)), a2)):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        s = ContinuousBetaSplineSurface(_mesh(), a1, alpha2)
        title = "all $\\alpha_2$ = 0" if k == 0 else "$\\alpha_2$ = 15 and 40 at the marked corners"
        grid = _surface_panel(ax, s, title)
        if k == 1:
            for (p, q) in ((1, 1), (2, 2)):
                x = grid[8 * p, 8 * q]  # the 25-point grid over [0, 3] has t = 1, 2 at indices 8, 16
                ax.scatter([x[0]], [x[1]], [x[2]], color="r", s=18, depthshade=False)
                ax.text(x[0], x[1], x[2] + 0.25, f"{a2[p, q]:g}", color="r", fontsize=8)
    return fig


# ----------------------------------------------------------------------------- §5.1-5.3


WAVE = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0], [3.0, 2.0], [4.0, 0.0], [5.0, 2.0], [6.0, 0.0]])


@figure(
    "bb83-alpha-effects",
    paper="BB83",
    section="5.2",
    claim="BB83:5.1-alpha-locality",
    caption=(
        "Paper (§5.2): a few of the effects of altering the alphas of a continuously-shaped Beta-spline. "
        "Here: a zig-zag polygon with all alpha1 = 1, alpha2 = 0 (black), then alpha1 = 4 or 0.25, or "
        "alpha2 = 10, at the single joint near V_3 only. Right: the largest change of each segment Q(t), "
        "t in [s, s+1]: only the two segments meeting at that joint move (the others are unchanged to "
        "rounding: changes under 1e-12 are drawn at 1e-12), the locality of §5.1."
    ),
)
def alpha_effects():
    n = len(WAVE)
    base = ContinuousBetaSpline(WAVE, np.ones(n - 2), np.zeros(n - 2))
    variants = []
    for name, a1, a2 in (("$\\alpha_1$ = 4", 4.0, 0.0), ("$\\alpha_1$ = 0.25", 0.25, 0.0), ("$\\alpha_2$ = 10", 1.0, 10.0)):
        alpha1, alpha2 = np.ones(n - 2), np.zeros(n - 2)
        alpha1[2], alpha2[2] = a1, a2  # joint t = 2 lies next to V_3
        variants.append((name, ContinuousBetaSpline(WAVE, alpha1, alpha2)))
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.2), constrained_layout=True, gridspec_kw={"width_ratios": [1.7, 1]})
    _polygon(axs[0], WAVE)
    q0 = _points(base)
    axs[0].plot(q0[:, 0], q0[:, 1], color="k", lw=1.6, label="all $\\alpha_1$ = 1, $\\alpha_2$ = 0")
    width = 0.8 / len(variants)
    for k, (name, curve) in enumerate(variants):
        q = _points(curve)
        axs[0].plot(q[:, 0], q[:, 1], color=COLORS[k + 1], lw=1.2, label=name + " at the joint near $V_3$")
        change = np.linalg.norm(q - q0, axis=1)
        per = [change[s * K : (s + 1) * K + 1].max() for s in range(base.num_segments)]
        axs[1].bar(np.arange(base.num_segments) + (k - 1) * width, np.maximum(per, ROUNDING), width,
                   color=COLORS[k + 1], label=name)
    j = _joints(q0)[2]
    axs[0].plot(*j, "ks", ms=4)
    _label_vertices(axs[0], WAVE)
    axs[0].legend(fontsize=6.5, loc="upper center", ncol=2, bbox_to_anchor=(0.5, 1.22))
    _equal(axs[0])
    _rounding_floor(axs[1])
    axs[1].set_xlabel("segment s (t in [s, s+1]); the joint is t = 2", fontsize=8)
    axs[1].set_ylabel("max |change of Q|", fontsize=8)
    axs[1].legend(fontsize=6.5, loc="center left")
    axs[1].tick_params(labelsize=7)
    return fig


def _kink_figure(title_left: str, variants, polygon=WAVE):
    """Curves (left) and curvature against t (right) of continuously-shaped variants."""
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.2), constrained_layout=True, gridspec_kw={"width_ratios": [1.5, 1]})
    _polygon(axs[0], polygon)
    for c, (name, alpha1, alpha2) in zip(COLORS, variants):
        curve = ContinuousBetaSpline(polygon, alpha1, alpha2)
        q = _points(curve)
        axs[0].plot(q[:, 0], q[:, 1], color=c, lw=1.3, label=name)
        t, kappa = _curvature_by_segment(curve)
        for s in range(curve.num_segments):
            axs[1].plot(t[s], kappa[s], color=c, lw=1.1, label=name if s == 0 else None)
    axs[0].set_title(title_left, fontsize=8)
    _label_vertices(axs[0], polygon)
    axs[0].legend(fontsize=6.5, loc="lower center", ncol=1, bbox_to_anchor=(0.5, -0.02))
    _equal(axs[0])
    axs[1].set_yscale("log")
    axs[1].set_xlabel("t", fontsize=8)
    axs[1].set_ylabel("curvature $\\kappa$", fontsize=8)
    axs[1].tick_params(labelsize=7)
    return fig


ZIGZAG = np.array([[0.0, 0.0], [1.0, 2.5], [3.0, 3.2], [4.5, 1.2], [6.0, 3.2], [8.0, 2.5], [9.0, 0.0]])


@figure(
    "bb83-bias-kink",
    paper="BB83",
    section="5.2",
    caption=(
        "Paper (§5.2): large differences between the alpha1 of consecutive joints can force 'kinks'; a "
        "modest reduction of the jumps ameliorates them. Here: alpha1 = 1 everywhere except 12 at the "
        "middle joint (blue), which bends the curve sharply within the segments beside it (the curvature "
        "spikes, right); raising the neighbouring joints to 3.5 (red) spreads the change and lowers the "
        "spike. The curves stay G2 at every joint."
    ),
)
def bias_kink():
    n = len(ZIGZAG)
    jump = np.ones(n - 2)
    jump[2] = 12.0
    eased = jump.copy()
    eased[1] = eased[3] = 3.5
    return _kink_figure(
        "continuously-shaped, $\\alpha_2$ = 0",
        (("$\\alpha_1$ = 1, 1, 12, 1, 1", jump, np.zeros(n - 2)), ("$\\alpha_1$ = 1, 3.5, 12, 3.5, 1", eased, np.zeros(n - 2))),
        ZIGZAG,
    )


@figure(
    "bb83-tension-kink",
    paper="BB83",
    section="5.3",
    claim="BB83:5.3-alpha2-large",
    caption=(
        "Paper (§5.3): a large alpha2 draws its joint towards the vertex; wildly disparate alpha2 at adjacent "
        "joints give unsightly kinks, removed by smaller adjustments of the neighbouring values. Here: "
        "alpha2 = 0 except 60 at the middle joint (blue): that joint is pulled almost onto V_3 (the "
        "curvature spike at t = 2), and the abrupt change of tension dents the curve inside the "
        "neighbouring segments (near V_2 and V_4, the wiggles in the curvature near t = 1.2 and 2.8); "
        "alpha2 = 15 at the two neighbouring joints (red) removes the dents."
    ),
)
def tension_kink():
    n = len(ZIGZAG)
    jump = np.zeros(n - 2)
    jump[2] = 60.0
    eased = jump.copy()
    eased[1] = eased[3] = 15.0
    return _kink_figure(
        "continuously-shaped, $\\alpha_1$ = 1",
        (("$\\alpha_2$ = 0, 0, 60, 0, 0", np.ones(n - 2), jump), ("$\\alpha_2$ = 0, 15, 60, 15, 0", np.ones(n - 2), eased)),
        ZIGZAG,
    )


@figure(
    "bb83-continuous-basis",
    paper="BB83",
    section="5.3",
    caption=(
        "Paper (§5.3): examples of continuously-varying basis functions, for comparison with the uniform "
        "ones. Here: all basis functions of a continuously-shaped Beta-spline with seven vertices "
        "(coordinates of curves whose vertices are unit vectors), left with alpha1 = 1, 2, 4, 2, 1 and "
        "alpha2 = 0, right with alpha1 = 1 and alpha2 = 0, 5, 25, 5, 0 (values at the joints t = 0..4, "
        "dotted; the basis functions of the end vertices are cut off by the curve's ends). Neighbouring basis functions now differ in shape; they still sum to one (black)."
    ),
)
def continuous_basis():
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.0), constrained_layout=True, sharey=True)
    alpha1 = np.array([1.0, 2.0, 4.0, 2.0, 1.0])
    alpha2 = np.array([0.0, 5.0, 25.0, 5.0, 0.0])
    cases = ((alpha1, np.zeros(5), "$\\alpha_1$ = " + ", ".join(f"{a:g}" for a in alpha1)),
             (np.ones(5), alpha2, "$\\alpha_2$ = " + ", ".join(f"{a:g}" for a in alpha2)))
    for ax, (a1, a2, title) in zip(axs, cases):
        t, basis = _basis_functions(ContinuousBetaSpline, 7, a1, a2)
        for k in range(basis.shape[1]):
            ax.plot(t, basis[:, k], color=COLORS[k % len(COLORS)], lw=1.2)
        ax.plot(t, basis.sum(axis=1), color="k", lw=1.0, label="sum")
        for j in range(5):
            ax.axvline(j, color="0.85", lw=0.6, ls=":", zorder=0)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("t", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, loc="center right")
    return fig


# ----------------------------------------------------------------------------- §5.4


HULL_POLYGON = np.array([[0.0, 0.0], [1.0, 3.0], [3.5, 3.4], [4.0, 0.6], [6.5, 0.0], [7.5, 2.8], [9.0, 3.2]])


@figure(
    "bb83-convex-hull",
    paper="BB83",
    section="5.4",
    claim="BB83:5.4-hull",
    caption=(
        "Paper (§5.4): the i-th segment lies within the convex hull of V_{i-2}..V_{i+1} when the shape "
        "parameters are nonnegative. Here: continuously-shaped curves of one polygon with nonnegative "
        "alphas of three kinds (B-spline values; alpha1 = 0.2, 5, 0.5, 3, 1 and alpha2 = 0, 8, 0, 30, 2; "
        "strong bias alpha1 = 20); in each panel two segments are drawn thick, each inside the shaded hull "
        "of its own four control vertices."
    ),
)
def convex_hull():
    cases = (
        ("$\\alpha_1$ = 1, $\\alpha_2$ = 0", np.ones(5), np.zeros(5)),
        ("mixed nonnegative alphas", np.array([0.2, 5.0, 0.5, 3.0, 1.0]), np.array([0.0, 8.0, 0.0, 30.0, 2.0])),
        ("$\\alpha_1$ = 20, $\\alpha_2$ = 0", np.full(5, 20.0), np.zeros(5)),
    )
    fig, axs = plt.subplots(1, 3, figsize=(11, 2.9), constrained_layout=True)
    for ax, (title, a1, a2) in zip(axs, cases):
        curve = ContinuousBetaSpline(HULL_POLYGON, a1, a2)
        q = _points(curve)
        _polygon(ax, HULL_POLYGON, label=None)
        ax.plot(q[:, 0], q[:, 1], color="0.3", lw=0.9)
        for c, s in zip((COLORS[0], COLORS[1]), (1, 3)):
            _hull(ax, HULL_POLYGON[s : s + 4], color=c)
            seg = q[s * K : (s + 1) * K + 1]
            ax.plot(seg[:, 0], seg[:, 1], color=c, lw=2.6)
        ax.set_title(title, fontsize=8)
        _equal(ax)
    return fig


# ----------------------------------------------------------------------------- §5.5


END_POLYGON = np.array([[0.0, 0.0], [1.0, 2.5], [3.0, 3.0], [4.5, 1.0], [6.5, 1.5], [7.5, 3.0]])


def _end_figure(curve, extended, title: str, extra_segments: int):
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.2), constrained_layout=True, gridspec_kw={"width_ratios": [1.4, 1]})
    _polygon(axs[0], END_POLYGON)
    q0, q = _points(curve), _points(extended)
    axs[0].plot(q0[:, 0], q0[:, 1], color="0.5", lw=1.0, label="no end condition")
    axs[0].plot(q[:, 0], q[:, 1], color=COLORS[0], lw=1.4, label=title)
    added = q[: extra_segments * K + 1]
    axs[0].plot(added[:, 0], added[:, 1], color=COLORS[1], lw=2.6, label="added segment(s)")
    axs[0].plot(*q[0], "o", color=COLORS[1], ms=5, zorder=5)
    _label_vertices(axs[0], END_POLYGON)
    axs[0].legend(fontsize=7, loc="lower right")
    _equal(axs[0])
    t, kappa = _curvature_by_segment(extended)
    for s in range(extended.num_segments):
        axs[1].plot(t[s], kappa[s], color=COLORS[1] if s < extra_segments else COLORS[0], lw=1.3)
    axs[1].set_xlabel("t (added segments in red)", fontsize=8)
    axs[1].set_ylabel("curvature $\\kappa$", fontsize=8)
    if extra_segments == 1:
        axs[1].set_title(f"$\\kappa$ at the start: {_at_least_rounding(abs(kappa[0, 0]))}", fontsize=8)
    else:
        # Q'(0) = 0 at V_0 itself, so kappa is 0/0 there; the straight segment has kappa = 0 after it,
        # computed as a ratio of small numbers next to u = 0, hence a coarser floor.
        axs[1].set_title(f"largest $\\kappa$ on the first (straight) segment after $u = 0$: "
                         f"{_at_least_rounding(np.abs(kappa[0, 1:]).max(), 1e-9)}", fontsize=8)
    axs[1].tick_params(labelsize=7)
    return fig, axs


@figure(
    "bb83-double-vertex",
    paper="BB83",
    section="5.5",
    claim="BB83:5.5-double-vertex",
    caption=(
        "Paper (§5.5, text): with a doubled first vertex the extra segment begins on the line V_0V_1, "
        "tangent to it, with zero curvature. Here: a uniformly-shaped curve (beta1 = 1.5, beta2 = 2) "
        "without (grey) and with a doubled V_0 (engine's double_end); the added segment (red) starts on "
        "V_0V_1 along that line, and its curvature starts at zero (right)."
    ),
)
def double_vertex():
    # The end analysis holds for continuously-shaped curves too (BB83 §5.5: Q and R agree to second
    # order at the joint); a uniformly-shaped curve keeps the set fast.
    curve = UniformBetaSpline(END_POLYGON, 1.5, 2.0)
    fig, axs = _end_figure(curve, double_end(curve, "start"), "doubled $V_0$", 1)
    return fig


@figure(
    "bb83-triple-vertex",
    paper="BB83",
    section="5.5",
    claim="BB83:5.5-triple-vertex",
    caption=(
        "Paper (§5.5, text): with a tripled first vertex the curve begins at V_0 with a short straight "
        "segment, followed by the double-vertex segment. Here: the same curve with V_0 tripled "
        "(triple_end): it starts exactly at V_0, the first added segment is straight (zero curvature, "
        "right) and lies on V_0V_1. This is the derived Q_0 (weights on V_0 and V_1 only); the printed Q_0 "
        "weights V_2 instead of V_1 and would not start the next segment (see the erratum)."
    ),
)
def triple_vertex():
    curve = UniformBetaSpline(END_POLYGON, 1.5, 2.0)
    fig, axs = _end_figure(curve, triple_end(curve, "start"), "tripled $V_0$", 2)
    return fig


CUSP_POLYGON = np.array([[0.0, 0.0], [1.5, 2.0], [3.5, 2.4], [5.0, 0.5], [6.5, 2.4], [8.5, 2.0], [10.0, 0.0]])


@figure(
    "bb83-triple-interior-cusp",
    paper="BB83",
    section="5.5",
    claim="BB83:5.5-triple-interior-cusp",
    caption=(
        "Paper (§5.5): a triple interior vertex gives a cusp, interpolating the vertex with a zero first "
        "derivative there; repeating a vertex has a tension-like effect, to be compared with raising beta2 "
        "there. Here (beta1 = 1, beta2 = 0): left, the interior vertex V_3 single, doubled and tripled; "
        "the tripled curve passes through V_3 in a cusp (the legend gives |Q'| at that joint). Right, V_3 "
        "single with alpha2 = 5, 25, 100 at its joint (continuously shaped): the joint approaches V_3 but "
        "the curve stays smooth."
    ),
)
def triple_interior_cusp():
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.1), constrained_layout=True)
    for ax in axs:
        _polygon(ax, CUSP_POLYGON, label=None)
        _label_vertices(ax, CUSP_POLYGON)
    for c, copies, style in zip(COLORS, (1, 2, 3), ("-", "--", "-")):
        v = np.concatenate([CUSP_POLYGON[:3], np.repeat(CUSP_POLYGON[3:4], copies, axis=0), CUSP_POLYGON[4:]])
        curve = UniformBetaSpline(v, 1.0, 0.0)
        q = _points(curve)
        label = ["single", "double", "triple"][copies - 1] + " $V_3$"
        if copies == 3:
            # The joint t = 3 has V_3 = V_4 = V_5 (all three copies of the original V_3).
            speed = np.linalg.norm(np.asarray(curve.derivative(np.array([3.0]), 1))[0])
            label += f"  (|Q'| at the joint = {speed:.0e})"
        axs[0].plot(q[:, 0], q[:, 1], color=c, lw=1.4, ls=style, label=label, zorder=3 if copies == 2 else 2)
    axs[0].legend(fontsize=7, loc="upper center")
    for c, a in zip(COLORS, (0.0, 5.0, 25.0, 100.0)):
        alpha2 = np.zeros(5)
        alpha2[2] = a  # joint t = 2 lies next to V_3
        q = _points(ContinuousBetaSpline(CUSP_POLYGON, np.ones(5), alpha2))
        axs[1].plot(q[:, 0], q[:, 1], color=c, lw=1.4, label=f"$\\alpha_2$ = {a:g} at $V_3$")
    axs[1].legend(fontsize=7, loc="upper center")
    for ax in axs:
        _equal(ax)
    return fig


CLOSED_POINTS = np.array([[0.0, 0.0], [2.0, -0.2], [3.2, 1.0], [2.6, 2.8], [0.6, 3.2], [-1.0, 1.6]])


@figure(
    "bb83-closed-curve",
    paper="BB83",
    section="5.5",
    claim="BB83:5.5-closed",
    caption=(
        "Paper (§5.5): a closed curve (first three vertices repeated at the end, the same betas at the "
        "wrap); the joint near V_1 looks like a cusp, but a zoom shows curvature continuity. Here: a "
        "closed continuously-shaped curve (closed_curve) with alpha2 = 40 and alpha1 = 0.6 at the wrap "
        "joint near V_1, other joints alpha1 = 1, alpha2 = 0; middle, a zoom on that joint (dots mark t = 0 "
        "and t = 6, the same point); right, the curvature on the last segment (t - 6 in [-1, 0]) and the "
        "first (t in [0, 1]): one curve, continuous across the wrap (left limit taken at 1e-9 before the "
        "joint)."
    ),
)
def closed():
    alpha1 = np.array([0.6, 1.0, 1.0, 1.0, 1.0, 1.0])
    alpha2 = np.array([40.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    curve = closed_curve(CLOSED_POINTS, alpha1=alpha1, alpha2=alpha2)
    m = curve.num_segments
    q = _points(curve, 96)
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.4), constrained_layout=True)
    loop = np.vstack([CLOSED_POINTS, CLOSED_POINTS[:1]])
    for ax in axs[:2]:
        _polygon(ax, loop, label=None)
        ax.plot(q[:, 0], q[:, 1], color=COLORS[0], lw=1.5)
    _label_vertices(axs[0], CLOSED_POINTS)
    wrap = q[[0, -1]]
    axs[1].plot(wrap[:, 0], wrap[:, 1], "o", color=COLORS[1], ms=4, mfc="none")
    centre = q[0]
    r = 0.05
    axs[1].set_xlim(centre[0] - r, centre[0] + r)
    axs[1].set_ylim(centre[1] - r, centre[1] + r)
    axs[0].set_title("closed curve", fontsize=8)
    axs[1].set_title("zoom on the wrap joint near $V_1$", fontsize=8)
    for ax in axs[:2]:
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    u = np.linspace(0.0, 1.0 - EPS, 2 * K)
    k_last = np.asarray(curve.curvature(m - 1 + u))
    k_first = np.asarray(curve.curvature(u))
    axs[2].plot(u - 1, k_last, color=COLORS[2], lw=1.4, label="last segment (t - 6)")
    axs[2].plot(u, k_first, color=COLORS[0], lw=1.4, label="first segment")
    axs[2].axvline(0, color="0.8", lw=0.6)
    axs[2].set_xlabel("parameter across the wrap joint", fontsize=8)
    axs[2].set_ylabel("curvature $\\kappa$", fontsize=8)
    axs[2].set_title(f"$\\kappa$ at the wrap: {k_last[-1]:.5g} (left), {k_first[0]:.5g} (right)", fontsize=8)
    axs[2].legend(fontsize=7)
    axs[2].tick_params(labelsize=7)
    return fig


# ----------------------------------------------------------------------------- §6 the naive scheme


NAIVE_POLYGON = np.array([[0.0, 0.0], [0.6, 1.6], [1.8, 2.6], [3.2, 2.8], [4.6, 2.6], [5.8, 1.6], [6.4, 0.0]])


@figure(
    "bb83-naive-translation",
    paper="BB83",
    section="6",
    claim="BB83:6-translation",
    caption=(
        "Paper (§6): the curves of the naive scheme (per-joint alphas put directly into E16, normalised by "
        "E36) are not translation independent. Here: a polygon with alpha2 = 3 at its middle joint "
        "(alpha1 = 1, other alpha2 = 0). Left, naive scheme: the curve of the polygon (blue) and the curve "
        "of the polygon translated by (6, 4), translated back (red dashed), differ. Right, the "
        "continuously-shaped curve with the same alphas: the translated-back curve coincides with the "
        "original (largest difference in the titles)."
    ),
)
def naive_translation():
    shift = np.array([6.0, 4.0])
    alpha1, alpha2 = np.ones(5), np.array([0.0, 0.0, 3.0, 0.0, 0.0])
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.2), constrained_layout=True)
    for ax, cls, name in zip(axs, (NaiveBetaSpline, ContinuousBetaSpline), ("naive scheme (§6)", "continuously shaped (§5)")):
        q = _points(cls(NAIVE_POLYGON, alpha1, alpha2))
        back = _points(cls(NAIVE_POLYGON + shift, alpha1, alpha2)) - shift
        _polygon(ax, NAIVE_POLYGON)
        ax.plot(q[:, 0], q[:, 1], color=COLORS[0], lw=1.6, label="Q(V)")
        ax.plot(back[:, 0], back[:, 1], color=COLORS[1], lw=1.4, ls="--", label="Q(V + t) - t")
        ax.set_title(f"{name}: max |Q(V + t) - t - Q(V)| = {_at_least_rounding(np.abs(back - q).max())}", fontsize=8)
        ax.legend(fontsize=7, loc="lower center")
        _equal(ax)
    return fig


@figure(
    "bb83-naive-position",
    paper="BB83",
    section="6",
    claim="BB83:6-translation",
    caption=(
        "Paper (§6): the effect of altering an alpha in the naive scheme depends on where the joint lies in "
        "the coordinate plane: raising beta2 lowers the weights of the neighbouring vertices and pulls the "
        "joint towards the origin. Here: one polygon placed at two positions (origin marked +); grey, all "
        "alpha2 = 0 (then the naive curve is the uniform B-spline); coloured, alpha2 = 4 at the middle "
        "joint (alpha1 = 1), which changes every segment of this short curve. The joint (dots) moves by different vectors in the two places, towards the "
        "origin in both (arrows)."
    ),
)
def naive_position():
    alpha1 = np.ones(5)
    fig, ax = plt.subplots(figsize=(7.5, 3.6), constrained_layout=True)
    ax.plot([0], [0], "k+", ms=10, mew=1.5)
    ax.annotate("origin", (0, 0), xytext=(4, -10), textcoords="offset points", fontsize=7)
    for c, offset in zip((COLORS[0], COLORS[1]), (np.array([1.0, 0.5]), np.array([-7.0, -3.5]))):
        v = NAIVE_POLYGON + offset
        before = NaiveBetaSpline(v, alpha1, np.zeros(5))
        after = NaiveBetaSpline(v, alpha1, np.array([0.0, 0.0, 4.0, 0.0, 0.0]))
        _polygon(ax, v, label=None)
        qb, qa = _points(before), _points(after)
        ax.plot(qb[:, 0], qb[:, 1], color="0.5", lw=1.2)
        ax.plot(qa[:, 0], qa[:, 1], color=c, lw=1.5)
        jb, ja = _joints(qb)[2], _joints(qa)[2]
        ax.plot(*jb, "o", color="0.5", ms=4)
        ax.plot(*ja, "o", color=c, ms=4)
        ax.annotate("", ja, jb, arrowprops=dict(arrowstyle="->", color=c, lw=1.2))
        move = ja - jb
        ax.annotate(f"joint moved by ({move[0]:+.2f}, {move[1]:+.2f})", v[3], xytext=(0, 12),
                    textcoords="offset points", fontsize=7, color=c, ha="center")
    _equal(ax)
    return fig


@figure(
    "bb83-naive-basis",
    paper="BB83",
    section="6",
    claim="BB83:6-independent-of-alpha2",
    caption=(
        "Paper (§6): raising beta2 at u_i 'pushes' the naive basis functions B_{i-1} and B_{i+1} apart, B_i "
        "being independent of alpha2_i when the alphas at u_{i-1} and u_{i+1} agree, and the sum at u_i "
        "falls below one. Here: B_{i-1}, B_i, B_{i+1} of the naive scheme (all basis functions as the "
        "coordinates of the curve with unit-vector vertices) and the sum of all of them, for alpha2_i = 0, "
        "10, 50 (t in [0, 4], the whole curve; the outer tails of B_{i-1}, B_{i+1} lie beyond it). Left, all alpha1 = 1 and the other alpha2 = 0: B_i does not move, its neighbours are "
        "pushed apart and the sum at u_i drops below one, as the paper says. Right, alpha1_i = 2 and "
        "alpha2 = 1 at u_{i-1} and u_{i+1} (still equal there): B_i does change with alpha2_i, so equal "
        "neighbouring alphas do not suffice (see the erratum)."
    ),
)
def naive_basis():
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.2), constrained_layout=True, sharey=True)
    i = 2  # joint t = 2 of a 7-vertex curve (joints 0..4); B_k peaks at joint k - 1
    for ax, (a1_i, a2_side, title) in zip(
        axs, ((1.0, 0.0, "$\\alpha_1$ = 1 everywhere"), (2.0, 1.0, "$\\alpha_{1,i}$ = 2, $\\alpha_{2,i\\pm1}$ = 1"))
    ):
        for style, a2_i in zip(("-", "--", ":"), (0.0, 10.0, 50.0)):
            alpha1, alpha2 = np.ones(5), np.zeros(5)
            alpha1[i] = a1_i
            alpha2[i - 1] = alpha2[i + 1] = a2_side
            alpha2[i] = a2_i
            # Vertices (e_{i}, e_{i+1}) and (e_{i+2}, 1): B_{i-1}, B_i, B_{i+1} and the sum of all.
            eye = np.eye(7)
            curve = NaiveBetaSpline(eye[:, [i, i + 1]], alpha1, alpha2)
            t = _t(curve)
            first = np.asarray(curve(t))
            second = np.asarray(NaiveBetaSpline(np.stack([eye[:, i + 2], np.ones(7)], axis=1), alpha1, alpha2)(t))
            basis, total = np.column_stack([first, second[:, 0]]), second[:, 1]
            for c, k in zip(COLORS, range(3)):
                ax.plot(t, basis[:, k], color=c, ls=style, lw=1.2)
            ax.plot(t, total, color="k", ls=style, lw=1.0, label=f"$\\alpha_{{2,i}}$ = {a2_i:g}: sum at $u_i$ = "
                    f"{total[np.argmin(abs(t - i))]:.3f}")
        for c, name in zip(COLORS, ("$B_{i-1}$", "$B_i$", "$B_{i+1}$")):
            ax.plot([], [], color=c, label=name)
        ax.set_xlim(0, 4)
        ax.set_xticks([i - 1, i, i + 1], ["$u_{i-1}$", "$u_i$", "$u_{i+1}$"], fontsize=8)
        ax.set_title(title, fontsize=8)
        ax.legend(fontsize=6.5, loc="center right")
        ax.tick_params(labelsize=7)
    return fig


# ----------------------------------------------------------------------------- appendix P5 and beyond


P5_VERTICES = np.array([[-5.0, 3.0], [-4.0, 5.5], [-2.0, 4.0], [-3.0, 2.0], [1.0, 1.0], [3.0, 2.5], [3.5, 4.5]])


@figure(
    "bb83-p5-tangents",
    paper="BB83",
    section="Appendix",
    claim="BB83:P5-tangents",
    caption=(
        "Paper (program P5): with quintic Hermite interpolation of the betas whose end derivatives are the "
        "constants d1u = 5, d2u = 3, the left and right unit tangents at a joint with alpha1 = 5, alpha2 = 2 "
        "and the points (-2,4), (-3,2), (1,1) differ; with zero end derivatives (E26) they agree. Here: the "
        "curve through that joint (the other four vertices chosen freely; they do not enter the "
        "derivatives at the joint; alpha1 = 5, alpha2 = 2 at every joint), drawn by the engine with each interpolant, and the left and "
        "right unit tangents at the joint (arrows). The engine reproduces P5's printed unit tangents "
        "(-0.42244, -0.90639) and (-0.38411, -0.92329) and the E26 tangent (-0.38075, -0.92468)."
    ),
)
def p5_tangents():
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for ax, h, name in zip(axs, (P5_INTERPOLANT, None), ("P5: constant end derivatives (5, 3)", "E26: zero end derivatives")):
        curve = ContinuousBetaSpline(P5_VERTICES, np.full(5, 5.0), np.full(5, 2.0), interpolant=h)
        q = _points(curve)
        # The same (segments, u) shapes as joint_continuity's evaluations, so JAX reuses that compilation.
        d_left = np.asarray(curve.derivatives_at(np.arange(3), np.ones(3), 2)[1])[1]
        d_right = np.asarray(curve.derivatives_at(np.arange(1, 4), np.zeros(3), 2)[1])[1]
        tl, tr = d_left / np.linalg.norm(d_left), d_right / np.linalg.norm(d_right)
        j = _joints(q)[2]
        _polygon(ax, P5_VERTICES, label=None)
        ax.plot(q[:, 0], q[:, 1], color="0.3", lw=1.3)
        angle = np.degrees(abs(np.arctan2(tl[0] * tr[1] - tl[1] * tr[0], tl @ tr)))
        for t, c, side in ((tl, COLORS[0], "left"), (tr, COLORS[1], "right")):
            ax.annotate("", j + 1.6 * t, j, arrowprops=dict(arrowstyle="->", color=c, lw=1.4))
            ax.plot([], [], color=c, label=f"{side} unit tangent ({t[0]:.5f}, {t[1]:.5f})")
        ax.plot(*j, "ko", ms=3)
        # Fixed decimals: a zero angle comes out as rounding noise (~1e-15°) that varies by CPU.
        ax.set_title(f"{name}; angle between them {angle:.4f}°", fontsize=8)
        ax.legend(fontsize=7, loc="upper right")
        _label_vertices(ax, P5_VERTICES, names=["", "", "(-2,4)", "(-3,2)", "(1,1)", "", ""])
        _equal(ax)
    return fig


CURV_POLYGON = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.8], [4.5, 1.0], [6.0, 0.6], [7.0, 2.4], [9.0, 2.6]])


@figure(
    "bb83-curvature-e26-vs-p5",
    paper="BB83",
    section="5",
    claim="BB83:5-quintic-constant-derivative-fails",
    caption=(
        "Beyond the paper (BB83 has no such figure; its program P5 prints only the tangents). Here: "
        "curvature against t of one continuously-shaped curve "
        "(alpha1 = 3, 5, 4, 6, 3 and alpha2 = 2, 0, 6, 1, 3 at joints t = 0..4) with two shape "
        "interpolants. With E26 (blue) the curvature is continuous at every joint. With the quintic Hermite "
        "of constant nonzero end derivatives of program P5 (d1 = 5, d2 = 3; red) the betas are still C2 "
        "in t, yet the curvature jumps at each interior joint (each segment is drawn separately, so a jump "
        "shows as a gap; the P5 curve also overshoots to a curvature spike inside its last segment); right, the size of the curvature-vector jump and of the unit-tangent jump at each "
        "joint (engine's joint_continuity; jumps under 1e-12, rounding, are drawn at 1e-12). C2 shape functions "
        "alone do not give G2."
    ),
)
def curvature_e26_vs_p5():
    alpha1 = np.array([3.0, 5.0, 4.0, 6.0, 3.0])
    alpha2 = np.array([2.0, 0.0, 6.0, 1.0, 3.0])
    fig, axs = plt.subplots(1, 2, figsize=(10.5, 3.3), constrained_layout=True, gridspec_kw={"width_ratios": [1.6, 1]})
    width = 0.2
    for k, (h, name, c) in enumerate(((None, "E26", COLORS[0]), (P5_INTERPOLANT, "P5 (5, 3)", COLORS[1]))):
        curve = ContinuousBetaSpline(CURV_POLYGON, alpha1, alpha2, interpolant=h)
        t, kappa = _curvature_by_segment(curve)
        for s in range(curve.num_segments):
            axs[0].plot(t[s], kappa[s], color=c, lw=1.3, label=name if s == 0 else None)
        res = joint_continuity(curve)
        joints = np.asarray(res.joints)
        kj = np.linalg.norm(np.asarray(res.curvature_jump), axis=-1)
        tj = np.linalg.norm(np.asarray(res.tangent_jump), axis=-1)
        axs[1].bar(joints + (2 * k - 1.5) * width, np.maximum(kj, ROUNDING), width, color=c, label=f"{name}: |K jump|")
        axs[1].bar(joints + (2 * k - 0.5) * width, np.maximum(tj, ROUNDING), width, color=c, alpha=0.45,
                   label=f"{name}: |T jump|")
    for j in range(1, 4):
        axs[0].axvline(j, color="0.85", lw=0.6, zorder=0)
    axs[0].set_xlabel("t (joints at integers)", fontsize=8)
    axs[0].set_ylabel("curvature $\\kappa$", fontsize=8)
    axs[0].set_yscale("log")
    axs[0].legend(fontsize=7)
    _rounding_floor(axs[1])
    axs[1].set_xlabel("joint", fontsize=8)
    axs[1].legend(fontsize=6.5, loc="center right")
    for ax in axs:
        ax.tick_params(labelsize=7)
    return fig
