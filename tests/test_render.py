"""Tests of the adaptive subdivision renderer (betaverify.render).

The guarantees are checked against an independent route: the true curve/surface is
evaluated in power form with the exact basis (lambdified), never through the
Bezier map or de Casteljau that the renderer uses.
"""

from __future__ import annotations

import argparse
import json
import xml.etree.ElementTree as ET
from collections import Counter

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from betaverify.render import (
    Mesh,
    SubdivisionLimitError,
    bernstein_matrix,
    chord_flatness,
    curve_csv,
    curve_svg,
    curve_to_bezier,
    evaluate_curve,
    evaluate_surface,
    goblet,
    line_flatness,
    map_matrix,
    map_matrix_exact,
    mesh_obj,
    mesh_ply,
    parametric_flatness,
    plane_flatness,
    render_curve,
    render_surface,
    sample_curves,
    split_half,
    surface_certificate,
    surface_to_bezier,
    write,
)
from betaverify.render import command
from betaverify.render.export import weld
from betaverify.render.bezier import bezier_point

u_sym, beta2_sym = sympy.symbols("u beta2")
SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _tol(eps, scale):
    """Float64 slack on a certified bound: relative to eps plus rounding at the coordinate scale."""
    return eps * (1 + 1e-9) + 1e-12 * (1 + scale)


# ----------------------------------------------------------------------------- Bezier map


def test_bernstein_matrix_reproduces_bernstein_polynomials():
    powers = sympy.Matrix([[1, u_sym, u_sym**2, u_sym**3]])
    row = powers * bernstein_matrix()
    for i in range(4):
        assert sympy.expand(row[i] - sympy.binomial(3, i) * u_sym**i * (1 - u_sym) ** (3 - i)) == 0


def test_map_matrix_rows_are_affine_and_nonnegative_for_nonnegative_beta2():
    m = map_matrix_exact()
    for a in range(4):
        assert sympy.cancel(sum(m[a, :]) - 1) == 0
    for b in (0, sympy.Rational(1, 3), 5, 1000):
        assert all(x >= 0 for x in m.subs(beta2_sym, b))


def test_lambdified_map_matches_exact_matrix():
    for b in (0, sympy.Rational(7, 2), 40):
        exact = np.array(map_matrix_exact().subs(beta2_sym, b).evalf(30), dtype=np.float64)
        assert np.allclose(map_matrix(float(b)), exact, rtol=1e-15, atol=1e-16)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0, 100), st.integers(2, 3))
def test_bezier_form_equals_beta2_segment(seed, beta2, d):
    rng = np.random.default_rng(seed)
    v = rng.uniform(-3, 3, size=(6, d))
    w = curve_to_bezier(v, beta2)
    t = rng.uniform(0, 3, size=20)
    k = np.minimum(np.floor(t), 2).astype(int)
    via_bezier = np.array([bezier_point(w[kk], tt - kk, 0) for kk, tt in zip(k, t)])
    assert np.allclose(via_bezier, evaluate_curve(v, beta2, t), rtol=0, atol=1e-12)


def test_surface_bezier_form_equals_tensor_product():
    rng = np.random.default_rng(3)
    g = rng.uniform(-1, 1, size=(6, 5, 3))
    w = surface_to_bezier(g, 4.5)
    u, v = rng.uniform(0, 3, size=30), rng.uniform(0, 2, size=30)
    for uu, vv, want in zip(u, v, evaluate_surface(g, 4.5, u, v)):
        i, j = min(int(uu), 2), min(int(vv), 1)
        got = bezier_point(bezier_point(w[i, j], uu - i, 0), vv - j, 0)
        assert np.allclose(got, want, atol=1e-12)


def test_split_half_reparametrises_the_curve():
    rng = np.random.default_rng(1)
    w = rng.normal(size=(4, 3))
    left, right = split_half(w, 0)
    for s in np.linspace(0, 1, 11):
        assert np.allclose(bezier_point(left, s, 0), bezier_point(w, s / 2, 0), atol=1e-14)
        assert np.allclose(bezier_point(right, s, 0), bezier_point(w, 0.5 + s / 2, 0), atol=1e-14)


# ----------------------------------------------------------------------------- curve guarantees


def _check_curve(v, beta2, eps, flatness):
    poly = render_curve(v, beta2, eps, flatness=flatness)
    scale = float(np.max(np.abs(v)))
    n = len(v)
    assert poly.params[0] == 0 and poly.params[-1] == n - 3
    assert np.all(np.diff(poly.params) > 0)
    assert poly.max_bound <= eps
    # every output vertex is the true curve point at its parameter
    assert np.allclose(poly.points, evaluate_curve(v, beta2, poly.params), rtol=0, atol=1e-12 * (1 + scale))
    # dense sampling of each piece against its chord
    s = np.linspace(0, 1, 41)
    t0, t1 = poly.params[:-1, None], poly.params[1:, None]
    t = t0 + (t1 - t0) * s
    q = evaluate_curve(v, beta2, t)  # (pieces, 41, d)
    a, b = poly.points[:-1, None], poly.points[1:, None]
    ab = b - a
    den = np.maximum(np.sum(ab * ab, -1), 1e-300)
    lam = np.clip(np.sum((q - a) * ab, -1) / den, 0, 1)
    to_chord = np.linalg.norm(q - (a + lam[..., None] * ab), axis=-1)
    assert to_chord.max() <= _tol(eps, scale)
    if flatness == "parametric":
        corresponding = np.linalg.norm(q - (a + s[None, :, None] * ab), axis=-1)
        assert corresponding.max() <= _tol(eps, scale)
    return poly, to_chord


@SLOW
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(4, 8), d=st.sampled_from([2, 3]),
       beta2=st.one_of(st.just(0.0), st.floats(0, 60)), log_eps=st.floats(-4, -0.3),
       flatness=st.sampled_from(["chord", "parametric"]))
def test_curve_output_is_on_the_curve_and_within_eps(seed, n, d, beta2, log_eps, flatness):
    rng = np.random.default_rng(seed)
    v = rng.uniform(-5, 5, size=(n, d))
    if rng.random() < 0.3:  # coincident neighbours
        v[1] = v[2]
    _check_curve(v, beta2, 10**log_eps, flatness)


@pytest.mark.parametrize("flatness", ["chord", "parametric"])
def test_collinear_overshooting_polygon_is_subdivided(flatness):
    # the Bezier polygon of this collinear Beta2 polygon is 16.8, 0.33, 0.67, 17.3 on the x axis:
    # the curve runs from 16.8 down to about 4.6 and back to 17.3, far outside its chord
    # [16.8, 17.3], yet a line-distance test scores 0 and would accept that chord
    v = np.array([[100.0, 0.0], [0.0, 0.0], [1.0, 0.0], [100.0, 0.0]])
    assert line_flatness(curve_to_bezier(v, 0.0))[0] < 1e-12
    poly, _ = _check_curve(v, 0.0, 1e-3, flatness)
    assert poly.segments > 1
    assert poly.points[:, 0].min() < 10.0  # the turning point near x = 4.6 is reached


def test_curve_error_is_measured_against_the_whole_polyline_too():
    v, beta2 = sample_curves()["corners (beta2=20)"]
    poly = render_curve(v, beta2, 1e-3)
    t = np.linspace(0, len(v) - 3, 4001)
    q = evaluate_curve(v, beta2, t)
    a, b = poly.points[:-1], poly.points[1:]
    ab = b - a
    lam = np.clip(np.einsum("tpd,pd->tp", q[:, None] - a, ab) / np.sum(ab * ab, -1), 0, 1)
    dist = np.linalg.norm(q[:, None] - (a + lam[..., None] * ab), axis=-1).min(axis=1)
    assert dist.max() <= 1e-3
    assert dist.max() > 1e-4  # the bound is not vacuous: the approximation uses its budget


def test_adaptive_pieces_concentrate_where_the_curve_bends():
    v, beta2 = sample_curves()["corners (beta2=20)"]
    poly = render_curve(v, beta2, 1e-4)
    widths = np.diff(poly.params)
    assert widths.max() / widths.min() >= 8


def test_all_equal_vertices_give_degenerate_segments():
    v = np.full((6, 3), 2.5)
    poly = render_curve(v, 7.0, 1e-6)
    assert poly.segments == 3 and np.allclose(poly.points, 2.5)
    assert list(poly.params) == [0.0, 1.0, 2.0, 3.0]


def test_output_is_deterministic():
    v, beta2 = sample_curves()["helix 3-D (beta2=2)"]
    assert curve_csv(render_curve(v, beta2, 1e-3)) == curve_csv(render_curve(v, beta2, 1e-3))
    g = goblet(6)
    assert mesh_obj(render_surface(g, 5, 0.05)) == mesh_obj(render_surface(g, 5, 0.05))


# ----------------------------------------------------------------------------- flatness tests


def test_line_distance_variant_of_figure_7_is_unsound_and_the_chord_variant_is_not():
    w = np.array([[0.0, 0.0], [4.0, 0.0], [-3.0, 0.0], [1.0, 0.0]])
    assert line_flatness(w[None])[0] == 0  # "flat" to the line ...
    xs = np.array([bezier_point(w, s, 0)[0] for s in np.linspace(0, 1, 201)])
    overshoot = max(xs.max() - 1, -xs.min())
    assert overshoot > 0.2  # ... but the curve leaves the chord segment
    assert chord_flatness(w[None])[0] >= overshoot - 1e-12


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([2, 3]), st.booleans())
def test_curve_flatness_bounds_are_sound(seed, d, collinear):
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(4, d))
    if collinear:  # points on one line in arbitrary order: the hard case for chord tests
        w = w[0] + rng.normal(size=(4, 1)) * rng.normal(size=d)
    s = np.linspace(0, 1, 201)
    p = np.array([bezier_point(w, x, 0) for x in s])
    chord = w[0] + s[:, None] * (w[3] - w[0])
    ab = w[3] - w[0]
    lam = np.clip((p - w[0]) @ ab / max(ab @ ab, 1e-300), 0, 1)
    to_chord = np.linalg.norm(p - (w[0] + lam[:, None] * ab), axis=1).max()
    assert to_chord <= chord_flatness(w[None])[0] + 1e-12
    assert np.linalg.norm(p - chord, axis=1).max() <= parametric_flatness(w[None])[0] + 1e-12


def test_parametric_flatness_sees_a_non_uniform_parametrisation():
    # straight polygon with both inner points at the midpoint: on the chord, but not at the
    # corresponding parameters (P(1/3) = 10/27, chord(1/3) = 9/27)
    w = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.0], [1.0, 0.0]])
    assert chord_flatness(w[None])[0] == 0
    assert parametric_flatness(w[None])[0] == pytest.approx(1 / 6)
    assert bezier_point(w, 1 / 3, 0)[0] == pytest.approx(10 / 27)


def test_figure_8_plane_test_passes_a_graph_four_triangles_cannot_approximate():
    # a planar graph (z = 0) whose u = 0 edge bulges sideways by 0.75 (0.75 * 3/4 on the curve)
    w = np.zeros((4, 4, 3))
    for i in range(4):
        for j in range(4):
            w[i, j] = [i / 3, j / 3, 0.0]
    w[0, 1, 0] = w[0, 2, 0] = -1.0
    assert plane_flatness(w[None])[0] == 0
    edge_mid = bezier_point(w[0], 0.5, 0)
    chord_mid = 0.5 * (w[0, 0] + w[0, 3])
    assert np.linalg.norm(edge_mid - chord_mid) == pytest.approx(0.75)
    cert = surface_certificate(w[None])
    assert cert["bound"][0] >= 0.75


def test_figure_8_plane_test_is_undefined_for_collinear_corners():
    w = np.zeros((4, 4, 3))
    w[..., 2] = np.arange(16).reshape(4, 4)
    assert np.isinf(plane_flatness(w[None])[0])


def test_surface_certificate_bounds_deviation_from_four_triangles_on_random_graphs():
    rng = np.random.default_rng(7)
    w = rng.normal(size=(200, 4, 4, 3)) * 0.1 + np.stack(np.meshgrid(*(np.arange(4) / 3,) * 2, [0],
                                                                       indexing="ij"), -1)[..., 0, :]
    cert = surface_certificate(w, "average")
    s = np.linspace(0, 1, 9)
    for k in range(len(w)):
        corners = w[k, [0, 3, 3, 0], [0, 0, 3, 3]]
        centre = corners.mean(axis=0)
        worst = 0.0
        for ss in s:
            for tt in s:
                true = bezier_point(bezier_point(w[k], ss, 0), tt, 0)
                worst = max(worst, np.linalg.norm(true - _four_triangles(corners, centre, ss, tt)))
        assert worst <= cert["bound"][k] + 1e-12
        assert worst <= cert["delta_B"][k] + cert["twist"][k] / 16 + 1e-12


def _four_triangles(corners, centre, s, t):
    """The paper's four-triangle approximation at parameters (s, t), corners (00, 30, 33, 03)."""
    p00, p30, p33, p03 = corners
    if t <= s and t <= 1 - s:  # bottom triangle (00, 30, c)
        lam_c = 2 * t
        return (1 - s - t) * p00 + (s - t) * p30 + lam_c * centre
    if s >= t and s >= 1 - t:  # right (30, 33, c)
        return (s + t - 1) * p33 + (s - t) * p30 + 2 * (1 - s) * centre
    if t >= s and t >= 1 - s:  # top (33, 03, c)
        return (s + t - 1) * p33 + (t - s) * p03 + 2 * (1 - t) * centre
    return (1 - s - t) * p00 + (t - s) * p03 + 2 * s * centre  # left (03, 00, c)


# ----------------------------------------------------------------------------- surface guarantees

BARY = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0], [0, 0.5, 0.5],
                 [0.5, 0, 0.5], [2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3],
                 [0.8, 0.1, 0.1], [0.45, 0.45, 0.1], [0.25, 0.7, 0.05]])


def _check_mesh(g, beta2, eps, center):
    mesh = render_surface(g, beta2, eps, center=center)
    n, m = g.shape[0] - 3, g.shape[1] - 3
    scale = float(np.max(np.abs(g)))
    assert mesh.max_bound <= eps
    # vertices on the surface (all of them for centre = "surface"; corners and T-vertices otherwise)
    on = np.ones(len(mesh.vertices), bool)
    if center == "average":
        on[np.unique(mesh.triangles[:, 2])] = False
    truth = evaluate_surface(g, beta2, mesh.params[on, 0], mesh.params[on, 1])
    assert np.allclose(mesh.vertices[on], truth, rtol=0, atol=1e-12 * (1 + scale))
    # the triangles tile the parameter domain, counter-clockwise
    p = mesh.params[mesh.triangles]
    area = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    assert np.all(area > 0) and area.sum() == pytest.approx(n * m, rel=1e-12)
    # parameter-corresponding error inside every triangle
    uv = np.einsum("kb,tbx->tkx", BARY, p)
    approx = np.einsum("kb,tbx->tkx", BARY, mesh.vertices[mesh.triangles])
    err = np.linalg.norm(evaluate_surface(g, beta2, uv[..., 0], uv[..., 1]) - approx, axis=-1)
    assert err.max() <= _tol(eps, scale)
    _check_conforming(mesh, n, m)
    return mesh, err


def _check_conforming(mesh: Mesh, n, m):
    """Each interior edge is shared by two triangles with opposite orientation; others lie on the domain boundary."""
    directed = Counter()
    for a, b, c in mesh.triangles.tolist():
        for e in ((a, b), (b, c), (c, a)):
            directed[e] += 1
    assert max(directed.values()) == 1
    for (a, b) in directed:
        if (b, a) not in directed:
            pa, pb = mesh.params[a], mesh.params[b]
            on_boundary = any(pa[x] == pb[x] == lim for x, top in ((0, n), (1, m)) for lim in (0, top))
            assert on_boundary, f"crack at edge {pa} - {pb}"


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(4, 6), m=st.integers(4, 6),
       beta2=st.one_of(st.just(0.0), st.floats(0, 40)), log_eps=st.floats(-1.7, -0.3),
       center=st.sampled_from(["surface", "average"]))
def test_surface_mesh_is_on_the_surface_within_eps_and_crack_free(seed, n, m, beta2, log_eps, center):
    rng = np.random.default_rng(seed)
    g = rng.uniform(-2, 2, size=(n, m, 3))
    _check_mesh(g, beta2, 10**log_eps, center)


def test_goblet_mesh_has_t_junctions_and_is_still_conforming():
    g = goblet(8)
    mesh, err = _check_mesh(g, 5.0, 0.02, "surface")
    per_piece = np.bincount(mesh.piece_of_triangle)
    assert per_piece.max() > 4  # T-vertices were inserted, so conformity is a real test
    assert per_piece.min() == 4
    assert err.max() > 0.002  # not vacuous


def test_all_equal_graph_gives_a_degenerate_mesh():
    g = np.full((5, 4, 3), -1.0)
    mesh = render_surface(g, 3.0, 1e-3)
    assert np.allclose(mesh.vertices, -1.0)
    assert len(mesh.pieces) == 2 and len(mesh.triangles) >= 8


def test_twisted_bilinear_patch_is_subdivided_until_the_twist_is_small():
    # the Beta2 surface of a doubly linear graph is bilinear: delta_u = delta_v = 0, only the twist counts
    i, j = np.meshgrid(np.arange(4.0), np.arange(4.0), indexing="ij")
    g = np.stack([i, j, i * j], axis=-1)
    mesh, _ = _check_mesh(g, 0.0, 1e-3, "surface")
    widths = mesh.pieces[:, 1] - mesh.pieces[:, 0], mesh.pieces[:, 3] - mesh.pieces[:, 2]
    assert np.allclose(widths[0], widths[1])  # balanced splits when only the twist matters


# ----------------------------------------------------------------------------- termination and validation


def test_depth_cap_raises_a_clear_error():
    v, beta2 = sample_curves()["wave (beta2=0)"]
    with pytest.raises(SubdivisionLimitError, match="max_depth=3"):
        render_curve(v, beta2, 1e-6, max_depth=3)
    with pytest.raises(SubdivisionLimitError, match="max_depth=2"):
        render_surface(goblet(4), 1.0, 1e-6, max_depth=2)


def test_eps_below_float_resolution_terminates_with_an_error():
    v, beta2 = sample_curves()["wave (beta2=0)"]
    with pytest.raises(SubdivisionLimitError, match="eps"):
        render_curve(v * 1e8, beta2, 1e-300)
    with pytest.raises(ValueError):
        render_surface(goblet(4), 1.0, 1e-300, max_pieces=5000)


@pytest.mark.parametrize("kwargs, message", [
    (dict(eps=0.0), "eps must be > 0"),
    (dict(eps=-1.0), "eps must be > 0"),
    (dict(eps=float("nan")), "eps must be finite"),
    (dict(eps=float("inf")), "eps must be finite"),
    (dict(beta2=-0.5), "beta2 must be >= 0"),
    (dict(beta2=-12.0), "beta2 must be >= 0"),
    (dict(beta2=float("nan")), "beta2 must be finite"),
    (dict(beta2=float("inf")), "beta2 must be finite"),
    (dict(beta2=True), "beta2 must be a real number"),
    (dict(beta2="1"), "beta2 must be a real number"),
    (dict(vertices=np.zeros((3, 2))), "at least 4 control vertices"),
    (dict(vertices=np.zeros((5, 4))), r"shape \(n, 2\) or \(n, 3\)"),
    (dict(vertices=np.zeros((5, 1))), r"shape \(n, 2\) or \(n, 3\)"),
    (dict(vertices=np.zeros(5)), r"shape \(n, 2\) or \(n, 3\)"),
    (dict(vertices=[[0, 0], [1, 1], [2, 2], [3, float("nan")]]), "finite"),
    (dict(vertices=[[0, 0], [1, 1], [2, 2], [3, float("inf")]]), "finite"),
    (dict(vertices=[[0, 0], [1], [2, 2], [3, 3]]), "rectangular numeric array"),
    (dict(vertices=[["a", "b"]] * 4), "numeric array"),
    (dict(vertices=np.full((4, 2), 1e200)), "magnitude"),
    (dict(flatness="line"), "flatness must be one of"),
    (dict(max_depth=-1), "max_depth"),
    (dict(max_depth=2.5), "max_depth"),
])
def test_bad_curve_input_is_a_clear_value_error(kwargs, message):
    args = dict(vertices=np.arange(10.0).reshape(5, 2), beta2=1.0, eps=0.1) | kwargs
    with pytest.raises(ValueError, match=message):
        render_curve(args.pop("vertices"), args.pop("beta2"), args.pop("eps"), **args)


@pytest.mark.parametrize("vertices, message", [
    (np.zeros((3, 4, 3)), r"at least 4 x 4"),
    (np.zeros((4, 3, 3)), r"at least 4 x 4"),
    (np.zeros((4, 4, 2)), r"shape \(n, m, 3\)"),
    (np.zeros((16, 3)), r"shape \(n, m, 3\)"),
    (np.full((4, 4, 3), np.nan), "finite"),
])
def test_bad_surface_input_is_a_clear_value_error(vertices, message):
    with pytest.raises(ValueError, match=message):
        render_surface(vertices, 0.0, 0.1)
    with pytest.raises(ValueError, match="center must be one of"):
        render_surface(np.zeros((4, 4, 3)), 0.0, 0.1, center="middle")


# ----------------------------------------------------------------------------- export


def test_csv_round_trips_exactly():
    v, beta2 = sample_curves()["helix 3-D (beta2=2)"]
    poly = render_curve(v, beta2, 1e-2)
    lines = curve_csv(poly).splitlines()
    assert lines[0] == "t,x,y,z" and len(lines) == len(poly.points) + 1
    back = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    assert np.array_equal(back[:, 0], poly.params) and np.array_equal(back[:, 1:], poly.points)


def test_svg_is_well_formed_and_needs_two_dimensions():
    v, beta2 = sample_curves()["corners (beta2=20)"]
    poly = render_curve(v, beta2, 1e-2)
    text = curve_svg(poly, v)
    root = ET.fromstring(text)
    lines = [e for e in root.iter() if e.tag.endswith("polyline")]
    assert len(lines) == 2
    assert len(lines[1].get("points").split()) == len(poly.points)
    # Drawn in pixels, so a plain stroke width is in pixels: no vector-effect (librsvg ignores
    # it), a viewBox of the image's own size, and the curve a uniformly scaled, y-flipped image
    # of its points, inside the box.
    assert "vector-effect" not in text
    x0, y0, w, h = map(float, root.get("viewBox").split())
    assert (x0, y0) == (0.0, 0.0)
    assert abs(w - float(root.get("width"))) <= 0.5 and abs(h - float(root.get("height"))) <= 0.5 and max(w, h) == 640
    drawn = np.array([[float(c) for c in pair.split(",")] for pair in lines[1].get("points").split()])
    assert drawn.min() >= 0 and np.all(drawn.max(axis=0) <= [w, h])
    scale = np.ptp(drawn[:, 0]) / np.ptp(poly.points[:, 0])
    np.testing.assert_allclose(drawn - drawn[0], (poly.points - poly.points[0]) * [scale, -scale], atol=1e-9)
    v3, b3 = sample_curves()["helix 3-D (beta2=2)"]
    with pytest.raises(ValueError, match="2-D"):
        curve_svg(render_curve(v3, b3, 0.1))


def test_obj_and_ply_describe_the_mesh():
    # Both write the welded mesh (tests/test_render_mesh.py checks the welding itself).
    mesh = render_surface(goblet(5), 10.0, 0.1)
    welded = weld(mesh)
    obj = mesh_obj(mesh).splitlines()
    assert sum(l.startswith("v ") for l in obj) == len(welded.positions)
    assert sum(l.startswith("vt ") for l in obj) == len(welded.texcoords)
    faces = [[[int(i) for i in x.split("/")] for x in l.split()[1:]] for l in obj if l.startswith("f ")]
    assert np.array_equal(np.array(faces)[..., 0] - 1, welded.faces)
    assert np.array_equal(np.array(faces)[..., 1] - 1, welded.face_texcoords)
    ply = mesh_ply(mesh).splitlines()
    end = ply.index("end_header")
    assert f"element vertex {len(welded.positions)}" in ply[:end]
    assert f"element face {len(welded.faces)}" in ply[:end]
    body = ply[end + 1:]
    xyz = np.array([[float(x) for x in l.split()[:3]] for l in body[: len(welded.positions)]])
    assert np.array_equal(xyz, welded.positions)
    assert all(l.startswith("3 ") for l in body[len(welded.positions):])


def test_write_picks_the_format_by_suffix(tmp_path):
    v, beta2 = sample_curves()["wave (beta2=0)"]
    poly = render_curve(v, beta2, 1e-2)
    assert write(poly, tmp_path / "c.csv").read_text().startswith("t,x,y\n")
    with pytest.raises(ValueError, match=".csv or .svg"):
        write(poly, tmp_path / "c.obj")
    mesh = render_surface(goblet(4), 0.0, 0.2)
    assert write(mesh, tmp_path / "m.ply").read_text().startswith("ply\n")
    with pytest.raises(ValueError, match=".obj or .ply"):
        write(mesh, tmp_path / "m.svg")


# ----------------------------------------------------------------------------- command


def _parse(argv):
    parser = argparse.ArgumentParser(prog="betaverify")
    command.add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(["render", *argv])


def test_command_renders_curve_files(tmp_path, capsys):
    src = tmp_path / "v.csv"
    src.write_text("x,y\n# a comment\n0,0\n1,2\n2,0\n3,2\n4,0\n")
    out = tmp_path / "c.svg"
    args = _parse([str(src), "--beta2", "3", "--eps", "0.01", "--out", str(out), "--control"])
    assert args.run(args) == 0
    assert "segments" in capsys.readouterr().out
    ET.fromstring(out.read_text())
    js = tmp_path / "v.json"
    js.write_text(json.dumps({"vertices": [[0, 0, 0], [1, 2, 0], [2, 0, 1], [3, 2, 1]]}))
    args = _parse([str(js), "--eps", "0.01", "--out", str(tmp_path / "c.csv")])
    assert command.run(args) == 0
    npy = tmp_path / "v.npy"
    np.save(npy, np.array([[0, 0], [1, 2], [2, 0], [3, 2.0]]))
    assert command.run(_parse([str(npy), "--eps", "0.01", "--out", str(tmp_path / "d.csv")])) == 0


def test_command_renders_surfaces_and_samples(tmp_path):
    npy = tmp_path / "g.npy"
    np.save(npy, goblet(4))
    assert command.run(_parse([str(npy), "--surface", "--beta2", "5", "--eps", "0.1", "--out", str(tmp_path / "g.obj")])) == 0
    js = tmp_path / "g.json"
    js.write_text(json.dumps(goblet(4).tolist()))
    assert command.run(_parse([str(js), "--surface", "--eps", "0.1", "--out", str(tmp_path / "g.ply")])) == 0
    assert command.run(_parse(["--sample", "goblet", "--surface", "--eps", "0.2", "--out", str(tmp_path / "s.obj")])) == 0
    assert command.run(_parse(["--sample", "wave", "--eps", "0.01", "--out", str(tmp_path / "w.svg")])) == 0


@pytest.mark.parametrize("setup, argv, message", [
    (None, ["missing.csv", "--eps", "0.1", "--out", "o.csv"], "no such file"),
    ("v.csv:0,0\n1,1\nx,y\n", ["v.csv", "--eps", "0.1", "--out", "o.csv"], "not a row of numbers"),
    ("v.csv:0,0\n1,1,1\n2,2\n3,3\n", ["v.csv", "--eps", "0.1", "--out", "o.csv"], "different numbers of columns"),
    ("v.csv:# nothing\n", ["v.csv", "--eps", "0.1", "--out", "o.csv"], "no vertices"),
    ("v.json:{\"points\": []}", ["v.json", "--eps", "0.1", "--out", "o.csv"], "'vertices' key"),
    ("v.json:[[0, 0], [1, ", ["v.json", "--eps", "0.1", "--out", "o.csv"], "cannot read"),
    ("v.xyz:0,0", ["v.xyz", "--eps", "0.1", "--out", "o.csv"], ".csv, .json or .npy"),
    ("v.csv:0,0\n1,1\n2,0\n3,1\n", ["v.csv", "--surface", "--eps", "0.1", "--out", "o.obj"], "not .csv"),
    ("v.csv:0,0\n1,1\n2,0\n3,1\n", ["v.csv", "--eps", "0.1", "--out", "o.obj"], ".csv or .svg"),
    ("v.csv:0,0\n1,1\n2,0\n3,1\n", ["v.csv", "--eps", "0.1", "--beta2", "-1", "--out", "o.csv"], "beta2 must be >= 0"),
    ("v.csv:0,0\n1,1\n2,0\n3,1\n", ["v.csv", "--eps", "nan", "--out", "o.csv"], "eps must be finite"),
    ("v.csv:0,0\n1,1\n2,0\n", ["v.csv", "--eps", "0.1", "--out", "o.csv"], "at least 4"),
    ("v.csv:0,0,0\n1,1,0\n2,0,0\n3,1,0\n", ["v.csv", "--eps", "0.1", "--out", "o.svg"], "2-D"),
    (None, ["--sample", "goblet", "--eps", "0.1", "--out", "o.csv"], "add --surface"),
    (None, ["--eps", "0.1", "--out", "o.csv"], "exactly one of"),
    ("v.csv:0,0\n1,1\n2,0\n3,1\n", ["v.csv", "--eps", "0.1", "--out", "nodir/o.csv"], "cannot write"),
])
def test_command_bad_input_is_a_one_line_value_error(tmp_path, monkeypatch, setup, argv, message):
    monkeypatch.chdir(tmp_path)
    if setup:
        name, text = setup.split(":", 1)
        (tmp_path / name).write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        command.run(_parse(argv))
    assert "\n" not in str(info.value)
