"""The figures of BD85 (Barsky & DeRose, "The Beta2-spline"), redrawn from the toolkit.

The paper's figures were lost in transcription; their captions and the text say
what they showed. Each figure here is computed, not drawn by hand:

* curves are evaluated with :class:`betaverify.numeric.UniformBetaSpline`
  (``beta1 = 1``: the Beta2-spline ``Q_i(u) = sum_r V_{i+r} b_r(beta2; u)``, BD85 E6);
* Bezier polygons, midpoint splits, flatness measures, polylines and meshes come
  from :mod:`betaverify.render` (``W = D^{-1} C V``, de Casteljau at ``u = 1/2``,
  adaptive subdivision within ``eps``).

The ``*_data`` functions return the numbers a figure draws, so that tests can
check that a figure shows what its caption says (e.g. joints approach the control
polygon as ``beta2`` grows) without looking at pixels.

Determinism: fixed control data, fixed figure sizes and views, no randomness;
:func:`betaverify.report.figures.render_png` strips varying PNG metadata.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sympy  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

from betaverify.numeric import UniformBetaSpline  # noqa: E402
from betaverify.render import (  # noqa: E402
    chord_flatness,
    curve_to_bezier,
    goblet,
    plane_flatness,
    render_curve,
    render_surface,
    split_half,
    surface_to_bezier,
)
from betaverify.report.figures import figure  # noqa: E402
from betaverify.symbolic import beta2_basis  # noqa: E402

__all__ = [
    "CURVE_POLYGON",
    "SURFACE_GRAPH",
    "tension_curves_data",
    "tension_surfaces_data",
    "conversion_data",
    "curve_flatness_data",
    "surface_flatness_data",
    "goblet_meshes",
]

#: Control polygon of Figures 4, 6 and 7 (a zig-zag with turns of varying sharpness).
CURVE_POLYGON = np.array(
    [[0.0, 0.0], [1.0, 2.0], [2.1, 0.3], [3.0, 2.3], [4.3, 1.6], [5.0, 0.0], [6.3, 0.5], [7.0, 2.1]]
)

#: Heights of the 6 x 6 control graph of Figures 5 and 8 over the grid (i, j), 0 <= i, j <= 5;
#: first index along u. The border is flat so the 3 x 3 interior panels stand out.
SURFACE_HEIGHTS = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 1.6, 1.0, 0.4, 0.0],
        [0.0, 1.6, 3.0, 2.0, 1.0, 0.0],
        [0.0, 0.8, 2.2, 2.8, 1.2, 0.0],
        [0.0, 0.3, 1.0, 1.2, 0.6, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ]
)
_I, _J = np.meshgrid(np.arange(6.0), np.arange(6.0), indexing="ij")
SURFACE_GRAPH = np.stack([_I, _J, SURFACE_HEIGHTS], axis=-1)

FIG4_BETA2 = (0.0, 5.0, 20.0)
FIG5_BETA2 = (0.0, 5.0, 10.0, 50.0)
FIG9_BETA2 = (0.0, 5.0, 10.0, 20.0, 50.0)
FIG6_BETA2 = 2.0
FIG6_SEGMENT = 2  # segment Q_2 uses V_2 .. V_5 (0-based rows of CURVE_POLYGON)
FIG7_BETA2 = 20.0
FIG7_EPS = (0.05, 0.005)
FIG8_BETA2 = 5.0
FIG8_PATCH = (1, 1)
FIG8_EPS = (0.1, 0.02)
SURFACE_EPS = 0.02
GOBLET_SIDES = 12
GOBLET_EPS = 0.05
SAMPLES_PER_SEGMENT = 64

_LIGHT = np.array([-0.45, -0.65, 0.62]) / np.linalg.norm([-0.45, -0.65, 0.62])


# ----------------------------------------------------------------------------- data


def _curve(vertices: np.ndarray, beta2: float, per_segment: int = SAMPLES_PER_SEGMENT):
    """Dense points and joints ``Q(t)``, ``t = 0 .. n - 3``, of the Beta2-spline (beta1 = 1)."""
    spline = UniformBetaSpline(vertices, 1.0, beta2)
    segments = len(vertices) - 3
    t = np.linspace(0.0, segments, segments * per_segment + 1)
    return np.asarray(spline(t)), np.asarray(spline(np.arange(segments + 1.0)))


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points ``p`` (..., d) to the segment ``[a, b]``."""
    ab = b - a
    s = np.clip(np.sum((p - a) * ab, axis=-1) / np.dot(ab, ab), 0.0, 1.0)
    return np.linalg.norm(p - (a + s[..., None] * ab), axis=-1)


def _polygon_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline through ``polygon``."""
    return np.min([_segment_distance(points, a, b) for a, b in zip(polygon[:-1], polygon[1:])], axis=0)


def tension_curves_data() -> list[dict]:
    """Figure 4: for each ``beta2``, the curve, its joints and their distance to the polygon.

    As ``beta2 -> inf`` a segment tends to the line piece ``[V_{i-1}, V_i]`` between its
    interior vertices (BB83, BD85 "Behavior of beta2"), so each joint tends to a vertex.
    """
    out = []
    for beta2 in FIG4_BETA2:
        points, joints = _curve(CURVE_POLYGON, beta2)
        out.append(dict(
            beta2=beta2, points=points, joints=joints,
            joint_gap=np.linalg.norm(joints - CURVE_POLYGON[1:-1], axis=1),
            polygon_gap=float(_polygon_distance(points, CURVE_POLYGON).max()),
        ))
    return out


def _limit_blend():
    """``h(s) = lim_{beta2 -> inf} b_0(beta2; s)``, from the derived basis (``b_-2, b_1 -> 0``,
    ``b_-1 -> 1 - h``): the limit segment runs along ``[V_{i-1}, V_i]`` as ``(1 - h) V_{i-1} + h V_i``."""
    u, beta2 = sympy.Symbol("u"), sympy.Symbol("beta2")
    return sympy.lambdify(u, sympy.limit(beta2_basis()[0], beta2, sympy.oo), modules="numpy")


_H = _limit_blend()


def _interior_panels(graph: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The ``beta2 -> inf`` limit of the surface at global patch parameters ``(u, v)``.

    Patch ``(i, j)`` tends to the bilinear interior panel on ``V[i+1 .. i+2, j+1 .. j+2]``,
    reached at the reparametrized point ``(h(s), h(t))`` (see :func:`_limit_blend`).
    """
    i = np.clip(np.floor(u).astype(int), 0, graph.shape[0] - 4)
    j = np.clip(np.floor(v).astype(int), 0, graph.shape[1] - 4)
    s = np.asarray(_H(u - i), dtype=np.float64)[..., None] * np.ones_like(u)[..., None]
    t = np.asarray(_H(v - j), dtype=np.float64)[..., None] * np.ones_like(v)[..., None]
    return ((1 - s) * (1 - t) * graph[i + 1, j + 1] + s * (1 - t) * graph[i + 2, j + 1]
            + (1 - s) * t * graph[i + 1, j + 2] + s * t * graph[i + 2, j + 2])


def tension_surfaces_data() -> list[dict]:
    """Figure 5: for each ``beta2``, the adaptive mesh and the largest distance of its vertices
    (surface points) to their limit points on the interior panels."""
    out = []
    for beta2 in FIG5_BETA2:
        mesh = render_surface(SURFACE_GRAPH, beta2, SURFACE_EPS)
        panels = _interior_panels(SURFACE_GRAPH, mesh.params[:, 0], mesh.params[:, 1])
        out.append(dict(beta2=beta2, mesh=mesh,
                        panel_gap=float(np.linalg.norm(mesh.vertices - panels, axis=1).max())))
    return out


def conversion_data() -> dict:
    """Figure 6: one Beta2 segment, its Beta2 polygon, its Bezier polygon and the midpoint split."""
    k = FIG6_SEGMENT
    points, joints = _curve(CURVE_POLYGON, FIG6_BETA2)
    spline = UniformBetaSpline(CURVE_POLYGON, 1.0, FIG6_BETA2)
    u = np.linspace(0.0, 1.0, SAMPLES_PER_SEGMENT + 1)
    w = curve_to_bezier(CURVE_POLYGON, FIG6_BETA2)[k]
    left, right = split_half(w, axis=0)
    return dict(
        points=points, joints=joints, segment=np.asarray(spline(k + u)),
        midpoint=np.asarray(spline(np.array(k + 0.5))),
        beta2_polygon=CURVE_POLYGON[k : k + 4], bezier=w, left=left, right=right,
    )


def curve_flatness_data() -> dict:
    """Figure 7: the flatness measure of one Bezier polygon and adaptive polylines at two eps."""
    w = curve_to_bezier(CURVE_POLYGON, FIG6_BETA2)[FIG6_SEGMENT]
    a, b = w[0], w[3]
    ab = b - a
    feet = [a + np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0) * ab for p in w[1:3]]
    points, joints = _curve(CURVE_POLYGON, FIG7_BETA2)
    lines = [render_curve(CURVE_POLYGON, FIG7_BETA2, eps) for eps in FIG7_EPS]
    return dict(polygon=w, feet=np.array(feet), delta=float(chord_flatness(w)), points=points,
                joints=joints, polylines=lines)


def surface_flatness_data() -> dict:
    """Figure 8: the plane test on one Bezier graph and adaptive meshes at two eps."""
    i, j = FIG8_PATCH
    w = surface_to_bezier(SURFACE_GRAPH, FIG8_BETA2)[i, j]
    o = w[0, 0]
    normal = np.cross(w[3, 0] - o, w[0, 3] - o)
    normal = normal / np.linalg.norm(normal)
    height = np.einsum("ijx,x->ij", w - o, normal)
    meshes = [render_surface(SURFACE_GRAPH, FIG8_BETA2, eps) for eps in FIG8_EPS]
    return dict(graph=w, normal=normal, height=height, feet=w - height[..., None] * normal,
                delta=float(plane_flatness(w)), meshes=meshes)


def goblet_meshes() -> list:
    """Figure 9: one goblet control graph rendered at each ``beta2`` of the paper."""
    graph = goblet(GOBLET_SIDES)
    return [render_surface(graph, beta2, GOBLET_EPS) for beta2 in FIG9_BETA2]


# ----------------------------------------------------------------------------- drawing helpers


def _shade(triangles: np.ndarray, base, ambient: float = 0.35) -> np.ndarray:
    """Lambert shading (two-sided) of (T, 3, 3) triangles under a fixed light; degenerate ones get ambient."""
    n = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    size = np.linalg.norm(n, axis=1)
    cos = np.abs(n @ _LIGHT) / np.where(size > 0, size, 1.0)
    level = ambient + (1 - ambient) * np.where(size > 0, cos, 0.0)
    rgb = np.clip(np.asarray(base)[None, :] * level[:, None], 0, 1)
    return np.concatenate([rgb, np.ones((len(rgb), 1))], axis=1)


def _draw_mesh(ax, mesh, base=(0.55, 0.7, 0.9), alpha: float = 1.0) -> None:
    tri = mesh.vertices[mesh.triangles]
    colors = _shade(tri, base)
    colors[:, 3] = alpha
    # edges in the face colour hide the anti-aliasing seams between adjacent triangles
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolors=colors, linewidths=0.25))


def _draw_graph(ax, graph: np.ndarray, color="k", lw: float = 0.7, **kw) -> None:
    lines = [graph[i] for i in range(graph.shape[0])] + [graph[:, j] for j in range(graph.shape[1])]
    ax.add_collection3d(Line3DCollection(lines, colors=color, linewidths=lw, **kw))


def _frame3d(ax, lo, hi, elev: float, azim: float, zoom: float = 1.0) -> None:
    """Equal scale on all axes over the box ``[lo, hi]``, fixed view, no axes."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo, zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()


def _oblique_view(normal: np.ndarray, degrees: float) -> tuple[float, float]:
    """``(elev, azim)`` of a camera ``degrees`` off ``normal`` (tilted about a horizontal axis),
    so a plane with that normal is seen neither face-on nor edge-on."""
    n = normal if normal[2] >= 0 else -normal
    h = np.array([-n[1], n[0], 0.0])
    h = h / np.linalg.norm(h)
    a = np.radians(degrees)
    c = np.cos(a) * n + np.sin(a) * h
    return float(np.degrees(np.arcsin(c[2]))), float(np.degrees(np.arctan2(c[1], c[0])))


def _polygon(ax, v, **kw):
    ax.plot(v[:, 0], v[:, 1], **kw)


# ----------------------------------------------------------------------------- figures


@figure(
    "bd85-fig4-tension-curves",
    paper="BD85",
    section="Behavior of beta2",
    claim="BD85:tension-curve",
    caption=(
        "Paper (Figure 4): three Beta2-spline curves with the same control polygon and beta2 = 0 "
        "(top), 5 (middle) and 20 (bottom); plus signs mark control vertices, triangles joints; as "
        "beta2 grows the curve approaches the control polygon uniformly. Here: the same experiment "
        "on an 8-vertex polygon (5 segments), evaluated with UniformBetaSpline(V, 1, beta2); each "
        "panel gives the largest distance from the curve to the polygon and from a joint to its "
        "control vertex, both shrinking as beta2 increases (the joint distance exactly like "
        "2 |V_{i-1} - 2 V_i + V_{i+1}| / (beta2 + 12))."
    ),
)
def tension_curves():
    data = tension_curves_data()
    fig, axes = plt.subplots(3, 1, figsize=(6.4, 7.2), sharex=True)
    for ax, d in zip(axes, data):
        _polygon(ax, CURVE_POLYGON, color="0.55", lw=0.9, ls="--", zorder=1)
        ax.plot(CURVE_POLYGON[:, 0], CURVE_POLYGON[:, 1], "+", color="k", ms=10, mew=1.6, zorder=3)
        ax.plot(d["points"][:, 0], d["points"][:, 1], color="C0", lw=1.8, zorder=2)
        ax.plot(d["joints"][:, 0], d["joints"][:, 1], "^", color="C3", ms=6, zorder=4)
        ax.set_title(f"beta2 = {d['beta2']:g}: max curve-polygon distance {d['polygon_gap']:.3f}, "
                     f"max joint-vertex distance {d['joint_gap'].max():.3f}", fontsize=9)
        ax.set_aspect("equal")
        ax.set_ylim(-0.3, 2.6)
        ax.tick_params(labelsize=8)
    axes[0].plot([], [], "+", color="k", label="control vertex")
    axes[0].plot([], [], "^", color="C3", label="joint")
    axes[0].plot([], [], color="C0", label="Beta2-spline curve")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper center", fontsize=8, ncol=3, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.965))
    return fig


@figure(
    "bd85-fig5-tension-surfaces",
    paper="BD85",
    section="Behavior of beta2",
    claim="BD85:tension-surface",
    caption=(
        "Paper (Figure 5): Beta2-spline surfaces with their control graphs for beta2 = 0 (top left), "
        "5 (top right), 10 (bottom left) and 50 (bottom right); with growing beta2 the surface "
        "approaches the interior panels of the control graph, and coincides with them in the limit. "
        "Here: a 6 x 6 control graph (3 x 3 patches, flat border) rendered by adaptive subdivision "
        f"(eps = {SURFACE_EPS:g}) at the same beta2 values, the graph drawn as a wireframe; each "
        "panel gives the largest distance of a mesh vertex (a surface point) to its limit point on "
        "the bilinear interior panel of its patch (at parameters (h(s), h(t)), h the beta2 -> inf "
        "limit of b_0), which decreases towards 0 (roughly like 1/(beta2 + 12))."
    ),
)
def tension_surfaces():
    data = tension_surfaces_data()
    fig = plt.figure(figsize=(8.0, 7.0))
    for k, d in enumerate(data):
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        _draw_mesh(ax, d["mesh"], alpha=0.9)
        _draw_graph(ax, SURFACE_GRAPH, color="k", lw=0.6)
        ax.scatter(*SURFACE_GRAPH.reshape(-1, 3).T, color="k", s=4, depthshade=False)
        _frame3d(ax, (0, 0, 0), (5, 5, 3), elev=32, azim=-58, zoom=1.05)
        ax.set_title(f"beta2 = {d['beta2']:g}: max distance to limit panels {d['panel_gap']:.3f}",
                     fontsize=9)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95, wspace=0, hspace=0.05)
    return fig


@figure(
    "bd85-fig6-bezier-conversion",
    paper="BD85",
    section="Subdivision of Beta2-spline curves",
    claim="BD85:E20",
    caption=(
        "Paper (Figure 6): left, a curve and its control polygon; right, the equivalent Bezier curve, "
        "its control polygon, and the left and right subpolygons of a midpoint subdivision. Here: "
        f"left, a Beta2-spline curve (beta2 = {FIG6_BETA2:g}) with one segment Q_2 and its four "
        "Beta2 vertices highlighted; right, that segment (evaluated by UniformBetaSpline), its Beta2 "
        "polygon (grey), its Bezier polygon W = D^-1 C V from the derived map (black; W_0 and W_3 lie "
        "on the curve), and the left/right subpolygons of the midpoint split (de Casteljau at u = 1/2, "
        "meeting at Q(1/2))."
    ),
)
def bezier_conversion():
    d = conversion_data()
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11.0, 4.4), gridspec_kw=dict(width_ratios=[1.7, 1]))
    _polygon(ax0, CURVE_POLYGON, color="0.55", lw=0.9, ls="--", marker="+", ms=9, mec="k")
    ax0.plot(d["points"][:, 0], d["points"][:, 1], color="C0", lw=1.3)
    ax0.plot(d["segment"][:, 0], d["segment"][:, 1], color="C3", lw=3)
    ax0.plot(d["joints"][:, 0], d["joints"][:, 1], "^", color="C3", ms=5)
    for r, p in enumerate(d["beta2_polygon"]):
        ax0.annotate(f"V{r}", p, xytext=(5, 4), textcoords="offset points", fontsize=9, color="C3")
    ax0.set_title(f"Beta2-spline curve and control polygon (beta2 = {FIG6_BETA2:g}); segment Q_2 in red",
                  fontsize=9)

    v, w, left, right = d["beta2_polygon"], d["bezier"], d["left"], d["right"]
    _polygon(ax1, v, color="0.6", lw=1.0, ls="--", marker="+", ms=9, label="Beta2 polygon V")
    ax1.plot(d["segment"][:, 0], d["segment"][:, 1], color="C3", lw=2.2, label="segment Q_2(u)")
    _polygon(ax1, w, color="k", lw=1.2, marker="o", ms=5, label="Bezier polygon W")
    _polygon(ax1, left, color="C0", lw=1.2, ls=":", marker="s", ms=4, label="left subpolygon")
    _polygon(ax1, right, color="C2", lw=1.2, ls=":", marker="D", ms=4, label="right subpolygon")
    ax1.plot(*d["midpoint"], "*", color="C1", ms=12, label="Q(1/2)")
    for r, p in enumerate(w):
        ax1.annotate(f"W{r}", p, xytext=(5, -11), textcoords="offset points", fontsize=9)
    ax1.set_title("Bezier form and midpoint subdivision of Q_2 (close-up)", fontsize=9)
    # close-up on the Bezier polygon and the interior Beta2 vertices V1, V2
    box = np.concatenate([w, v[1:3]])
    pad = 0.12
    ax1.set_xlim(box[:, 0].min() - pad, box[:, 0].max() + pad)
    ax1.set_ylim(box[:, 1].min() - 2.2 * pad, box[:, 1].max() + pad)
    ax1.legend(fontsize=7, loc="lower left", ncol=2)
    for ax in (ax0, ax1):
        ax.set_aspect("equal")
        ax.tick_params(labelsize=8)
    fig.tight_layout()
    return fig


@figure(
    "bd85-fig7-curve-flatness",
    paper="BD85",
    section="Subdivision",
    caption=(
        "Paper (Figure 7): a control polygon is flat if the largest perpendicular distance (dashed) "
        "of its interior vertices to the segment joining its end vertices (dotted) is below eps. "
        "Here: left, the test on the Bezier polygon of Figure 6 (distances to the chord segment, "
        "the sound reading used by render_curve with flatness='chord'); right, the adaptive "
        f"polylines (dots: their vertices) of the Figure 4 curve with beta2 = {FIG7_BETA2:g} at "
        f"eps = {FIG7_EPS[0]:g} and {FIG7_EPS[1]:g}, with their numbers of line segments and "
        "largest certified piece bound: pieces concentrate where the curve turns sharply, near the "
        "control vertices."
    ),
)
def curve_flatness():
    d = curve_flatness_data()
    fig = plt.figure(figsize=(11.0, 5.2))
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.45])
    axes = [fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])]
    ax = axes[0]
    w = d["polygon"]
    _polygon(ax, w, color="k", lw=1.2, marker="o", ms=5)
    ax.plot(w[[0, 3], 0], w[[0, 3], 1], color="C0", ls=":", lw=1.6)
    for p, f in zip(w[1:3], d["feet"]):
        ax.plot([p[0], f[0]], [p[1], f[1]], color="C3", ls="--", lw=1.2)
        dist = np.linalg.norm(p - f)
        ax.annotate(f"{dist:.3f}", (p + f) / 2, xytext=(4, 0), textcoords="offset points", fontsize=8, color="C3")
    for r, p in enumerate(w):
        ax.annotate(f"W{r}", p, xytext=(4, 4), textcoords="offset points", fontsize=9)
    ax.set_title(f"Bezier polygon W of Figure 6: delta = {d['delta']:.3f}", fontsize=9)
    ax.set_aspect("equal")
    for ax, line in zip(axes[1:], d["polylines"]):
        ax.plot(d["points"][:, 0], d["points"][:, 1], color="0.7", lw=3)
        _polygon(ax, CURVE_POLYGON, color="0.6", lw=0.7, ls="--")
        ax.plot(line.points[:, 0], line.points[:, 1], color="C0", lw=0.9, marker="o", ms=2.5)
        ax.set_title(f"eps = {line.eps:g}: {line.segments} line segments (max bound {line.max_bound:.4f})",
                     fontsize=9)
        ax.set_aspect("equal")
    for ax in axes:
        ax.tick_params(labelsize=8)
    fig.tight_layout()
    return fig


@figure(
    "bd85-fig8-surface-flatness",
    paper="BD85",
    section="Subdivision",
    caption=(
        "Paper (Figure 8): a control graph is flat if the largest perpendicular distance (dashed) of "
        "its vertices to the plane through three of its corners (dotted area) is below eps. Here: left, "
        f"that test on the Bezier graph of one patch of the Figure 5 surface (beta2 = {FIG8_BETA2:g}); "
        "middle and right, the adaptive meshes of the whole surface at two eps in the parameter "
        "domain, with their numbers of pieces and triangles. render_surface does not use the "
        "plane test (it does not bound the error of the triangles in the plane); it uses the "
        "certificate of betaverify.render.subdivision."
    ),
)
def surface_flatness():
    d = surface_flatness_data()
    fig = plt.figure(figsize=(12.0, 4.2))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    w = d["graph"]
    plane = np.array([w[0, 0], w[3, 0], w[3, 0] + w[0, 3] - w[0, 0], w[0, 3]])
    ax.add_collection3d(Poly3DCollection([plane], facecolors=(0.3, 0.5, 0.9, 0.25), edgecolors="C0",
                                         linestyles=":", linewidths=1.2))
    _draw_graph(ax, w, color="k", lw=0.9)
    ax.scatter(*w.reshape(-1, 3).T, color="k", s=6, depthshade=False)
    for c in (w[0, 0], w[3, 0], w[0, 3]):
        ax.scatter(*c, color="C0", s=30, depthshade=False)
    gaps = [np.stack([p, f]) for p, f in zip(w.reshape(-1, 3), d["feet"].reshape(-1, 3))
            if np.linalg.norm(p - f) > 1e-9]
    ax.add_collection3d(Line3DCollection(gaps, colors="C3", linestyles="--", linewidths=1.0))
    pts = np.concatenate([w.reshape(-1, 3), d["feet"].reshape(-1, 3)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    elev, azim = _oblique_view(d["normal"], degrees=57.0)
    _frame3d(ax, lo, hi, elev=elev, azim=azim, zoom=0.9)
    ax.set_title(f"plane through W00, W30, W03: max distance {d['delta']:.3f}", fontsize=9)
    for k, mesh in enumerate(d["meshes"]):
        ax = fig.add_subplot(1, 3, k + 2)
        ax.triplot(mesh.params[:, 0], mesh.params[:, 1], mesh.triangles, color="C0", lw=0.4)
        for u0, u1, v0, v1 in mesh.pieces:
            ax.plot([u0, u1, u1, u0, u0], [v0, v0, v1, v1, v0], color="k", lw=0.6)
        ax.set_aspect("equal")
        ax.set_xlabel("u", fontsize=8)
        ax.set_ylabel("v", fontsize=8)
        ax.tick_params(labelsize=8)
        ax.set_title(f"eps = {mesh.eps:g}: {len(mesh.pieces)} pieces, {len(mesh.triangles)} triangles",
                     fontsize=9)
    fig.tight_layout()
    return fig


@figure(
    "bd85-fig9-goblets",
    paper="BD85",
    section="Subdivision of Beta2-spline surfaces",
    caption=(
        "Paper (Figure 9): pewter goblets, all defined by the same control graph, with beta2 = 0, 5, "
        "10, 20 and 50 from left to right. Here: one goblet control graph (a surface of revolution, "
        f"betaverify.render.goblet with {GOBLET_SIDES} sides) rendered by adaptive subdivision "
        f"(eps = {GOBLET_EPS:g}) at the same five beta2 values, flat-shaded triangle meshes under a "
        "fixed light and view; higher tension pulls the surface towards the control graph (sharper "
        "rim, stem and foot edges) and needs more triangles."
    ),
)
def goblets():
    meshes = goblet_meshes()
    fig = plt.figure(figsize=(12.5, 3.4))
    pewter = (0.78, 0.79, 0.82)
    for k, mesh in enumerate(meshes):
        ax = fig.add_subplot(1, len(meshes), k + 1, projection="3d")
        _draw_mesh(ax, mesh, base=pewter)
        _frame3d(ax, (-1.3, -1.3, 0.0), (1.3, 1.3, 3.3), elev=14, azim=-60, zoom=1.3)
        ax.set_title(f"beta2 = {mesh.beta2:g} ({len(mesh.triangles)} triangles)", fontsize=9)
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.95, wspace=0)
    return fig

