"""Tests of ``render`` for the curve a fit describes (issue #28 item 4: fit -> render round trip).

Every rendered polyline is checked against the numeric package's own evaluation of the
curve (``ContinuousBetaSpline``, ``closed_curve``, ``UniformBetaSpline``), densely
sampled, never against the (rational) Bezier forms the renderer subdivides.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from betaverify.cli import main
from betaverify.numeric import ContinuousBetaSpline, NaiveBetaSpline, UniformBetaSpline, closed_curve
from betaverify.render import (
    SubdivisionLimitError,
    continuous_to_rational_bezier,
    curve_csv,
    curve_svg,
    power_to_bezier,
    rational_chord_flatness,
    rational_parametric_flatness,
    rational_point,
    render_curve,
    render_spline,
    split_half_homogeneous,
    subdivide_bezier,
)
from betaverify.render import command
from betaverify.render.bezier import bezier_point, rational_bezier_maps

V = np.array([[0, 0], [1, 2], [2, 0], [3, 2], [4, 0], [5, 1.5]])
A1 = [1.0, 2.5, 0.5, 1.5]
A2 = [0.0, 3.0, 8.0, 0.5]
EPS = 1e-3


def _parse(argv):
    parser = argparse.ArgumentParser(prog="betaverify")
    command.add_parser(parser.add_subparsers(dest="command"))
    return parser.parse_args(["render", *map(str, argv)])


def _write_json(path, **data):
    path.write_text(json.dumps(data))
    return path


def _render_csv(tmp_path, src, *options, name="out.csv"):
    """Run ``render`` on ``src`` to a CSV and read it back: ``(t, points)``."""
    out = tmp_path / name
    assert command.run(_parse([src, "--eps", EPS, "--out", out, *options])) == 0
    rows = out.read_text().splitlines()
    assert rows[0].startswith("t,x,y")
    table = np.array([[float(x) for x in row.split(",")] for row in rows[1:]])
    return table[:, 0], table[:, 1:]


def _to_polyline(q, points):
    """Distance from each point of ``q`` (k, d) to the polyline ``points``."""
    a, b = points[:-1], points[1:]
    ab = b - a
    lam = np.clip(np.einsum("tpd,pd->tp", q[:, None] - a, ab) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0, 1)
    return np.linalg.norm(q[:, None] - (a + lam[..., None] * ab), axis=-1).min(axis=1)


def _check_within_eps(curve, t, points, eps, *, graph=False, samples=33):
    """Each piece's dense curve samples lie within ``eps`` of its chord, the whole dense
    curve within ``eps`` of the polyline, and each chord within ``eps`` of the curve
    (the chord's points near the curve sampled on it): a Hausdorff check."""
    s = np.linspace(0, 1, samples)
    tt = (t[:-1, None] + (t[1:, None] - t[:-1, None]) * s).ravel()
    q = np.asarray(curve(tt))
    if graph:
        q = np.concatenate([tt[:, None], q], axis=1)
    q = q.reshape(len(t) - 1, samples, -1)
    a, b = points[:-1, None], points[1:, None]
    ab = b - a
    lam = np.clip(np.sum((q - a) * ab, -1) / np.maximum(np.sum(ab * ab, -1), 1e-300), 0, 1)
    to_chord = np.linalg.norm(q - (a + lam[..., None] * ab), axis=-1)
    assert to_chord.max() <= eps * (1 + 1e-9)
    chord_pts = (a + s[None, :, None] * ab).reshape(-1, points.shape[1])
    dense = q.reshape(-1, points.shape[1])
    assert _to_polyline(chord_pts[:: max(1, len(chord_pts) // 4000)], dense).max() <= eps * 1.05  # sampled curve
    return to_chord.max()


# ----------------------------------------------------------------------------- (a), (b): continuous fit, open


def test_fit_json_renders_the_continuously_shaped_curve(tmp_path, capsys):
    src = _write_json(tmp_path / "fit.json", mode="continuous", vertices=V.tolist(), alpha1=A1, alpha2=A2, rms=0.01)
    t, points = _render_csv(tmp_path, src)
    printed = capsys.readouterr().out
    assert "continuously-shaped" in printed and "certified max error" in printed
    curve = ContinuousBetaSpline(V, A1, A2)
    assert t[0] == 0 and t[-1] == len(V) - 3 and np.all(np.diff(t) > 0)
    np.testing.assert_allclose(points, np.asarray(curve(t)), rtol=0, atol=1e-12)
    # the same vertices as a uniform Beta2-spline are another curve: ignoring the alphas fails here
    assert np.abs(points - np.asarray(UniformBetaSpline(V, 1.0, 0.0)(t))).max() > 1e-3
    worst = _check_within_eps(curve, t, points, EPS)
    assert worst > EPS / 10  # the bound is not vacuous
    dense = np.linspace(0, len(V) - 3, 6001)
    assert _to_polyline(np.asarray(curve(dense)), points).max() <= EPS


def test_changed_alphas_give_another_polyline(tmp_path):
    first = _write_json(tmp_path / "a.json", vertices=V.tolist(), alpha1=A1, alpha2=A2)
    other_a2 = [0.0, 0.0, 20.0, 0.0]
    second = _write_json(tmp_path / "b.json", vertices=V.tolist(), alpha1=A1, alpha2=other_a2)
    t1, p1 = _render_csv(tmp_path, first, name="a.csv")
    t2, p2 = _render_csv(tmp_path, second, name="b.csv")
    # each polyline is on its own curve, and the two curves differ visibly
    np.testing.assert_allclose(p2, np.asarray(ContinuousBetaSpline(V, A1, other_a2)(t2)), rtol=0, atol=1e-12)
    q1 = np.asarray(ContinuousBetaSpline(V, A1, A2)(t2))
    assert np.abs(p2 - q1).max() > 10 * EPS
    assert not (len(t1) == len(t2) and np.array_equal(p1, p2))


def test_beta2_mode_is_the_continuous_curve_with_beta1_one(tmp_path):
    a2 = [0.5, 4.0, 0.0, 2.0]
    src = _write_json(tmp_path / "fit.json", mode="beta2", vertices=V.tolist(), alpha1=[1.0] * 4, alpha2=a2)
    t, points = _render_csv(tmp_path, src)
    np.testing.assert_allclose(points, np.asarray(ContinuousBetaSpline(V, [1.0] * 4, a2)(t)), rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------- (c): closed


def _svg_curve_path(svg: str) -> str:
    root = ET.fromstring(svg)
    paths = [e for e in root.iter() if e.tag.endswith("path")]
    assert len(paths) == 1
    return paths[0].get("d")


def test_closed_fit_json_closes_without_a_gap(tmp_path):
    m = len(V)
    a1 = [1.0, 2.0, 0.7, 1.5, 1.0, 3.0]
    a2 = [0.0, 2.0, 5.0, 0.0, 1.0, 0.5]
    src = _write_json(tmp_path / "closed.json", vertices=V.tolist(), alpha1=a1, alpha2=a2, closed=True)
    t, points = _render_csv(tmp_path, src)
    assert np.array_equal(points[0], points[-1])
    assert t[0] == 0 and t[-1] == m  # m segments, the last ending at joint m (= joint 0)
    curve = closed_curve(V, alpha1=a1, alpha2=a2)
    np.testing.assert_allclose(points, np.asarray(curve(t)), rtol=0, atol=1e-12)
    assert np.abs(points - np.asarray(closed_curve(V, beta1=1.0, beta2=0.0)(t))).max() > 1e-3
    _check_within_eps(curve, t, points, EPS)
    # SVG: one closed path, Z instead of a gap, every distinct point once
    svg = tmp_path / "closed.svg"
    assert command.run(_parse([src, "--eps", EPS, "--out", svg, "--control"])) == 0
    d = _svg_curve_path(svg.read_text())
    assert d.startswith("M ") and d.endswith(" Z")
    assert len(d[2:-2].replace("L ", "").split()) == len(points) - 1


def test_closed_uniform_fit_json_is_the_closed_uniform_curve(tmp_path):
    src = _write_json(tmp_path / "u.json", vertices=V.tolist(), alpha1=[2.0] * 6, alpha2=[1.5] * 6, closed=True,
                      mode="uniform")
    t, points = _render_csv(tmp_path, src)
    assert np.array_equal(points[0], points[-1]) and t[-1] == len(V)
    curve = closed_curve(V, beta1=2.0, beta2=1.5)
    np.testing.assert_allclose(points, np.asarray(curve(t)), rtol=0, atol=1e-12)
    _check_within_eps(curve, t, points, EPS)


# ----------------------------------------------------------------------------- (d): uniform beta1, beta2


def test_beta1_option_renders_the_uniformly_shaped_curve(tmp_path, capsys):
    src = tmp_path / "v.csv"
    src.write_text("\n".join(f"{x},{y}" for x, y in V) + "\n")
    t, points = _render_csv(tmp_path, src, "--beta1", "2", "--beta2", "3")
    assert "beta1=2.0, beta2=3.0" in capsys.readouterr().out
    curve = UniformBetaSpline(V, 2.0, 3.0)
    np.testing.assert_allclose(points, np.asarray(curve(t)), rtol=0, atol=1e-12)
    assert np.abs(points - np.asarray(UniformBetaSpline(V, 1.0, 3.0)(t))).max() > 1e-3  # beta1 is not dropped
    _check_within_eps(curve, t, points, EPS)
    dense = np.linspace(0, len(V) - 3, 6001)
    assert _to_polyline(np.asarray(curve(dense)), points).max() <= EPS


def test_uniform_fit_json_equals_the_beta1_option(tmp_path):
    src = tmp_path / "v.csv"
    src.write_text("\n".join(f"{x},{y}" for x, y in V) + "\n")
    fit = _write_json(tmp_path / "u.json", mode="uniform", vertices=V.tolist(), alpha1=[2.0] * 4, alpha2=[3.0] * 4)
    assert command.run(_parse([src, "--beta1", "2", "--beta2", "3", "--eps", EPS, "--out", tmp_path / "a.csv"])) == 0
    assert command.run(_parse([fit, "--eps", EPS, "--out", tmp_path / "b.csv"])) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


@pytest.mark.parametrize("flatness", ["chord", "parametric"])
def test_render_spline_parametric_bound_holds_at_corresponding_parameters(flatness):
    curves = [UniformBetaSpline(V, 0.4, 6.0), ContinuousBetaSpline(V, A1, A2)]
    for curve in curves:
        poly = render_spline(curve, EPS, flatness=flatness)
        assert poly.max_bound <= EPS and poly.flatness == flatness
        worst = _check_within_eps(curve, poly.params, poly.points, EPS)
        if flatness == "parametric":
            s = np.linspace(0, 1, 33)
            t = poly.params[:-1, None] + np.diff(poly.params)[:, None] * s
            q = np.asarray(curve(t.ravel())).reshape(t.shape + (2,))
            chord = poly.points[:-1, None] + s[None, :, None] * (poly.points[1:, None] - poly.points[:-1, None])
            assert np.linalg.norm(q - chord, axis=-1).max() <= EPS * (1 + 1e-9)
        assert worst > EPS / 10


# ----------------------------------------------------------------------------- (e): beta1 = 1 unchanged

#: sha256 of the CSV and SVG (with control polygon) written for V, beta2 = 3, eps = 1e-3 by the
#: renderer before --beta1 and fit results existed (computed with that code). The SVG ones were
#: recomputed when the drawing moved to pixel coordinates (no vector-effect), the CSV ones not:
#: the points are unchanged, and every route must still write these bytes.
BEFORE = {
    "chord": ("cdb9cfe864032925dc9c273f246eb0408974192f201ecaffa6ba8978a4764a84",
              "acda6f6ba1c605bdf6c0367ab60642506a2970476f0b37c241341db9f7f4508b"),
    "parametric": ("fa9eafba9ad8d3662f862440fffbadd8655c307e4390e7825f2f62d4f087454c",
                   "27740cf3f7ff86097ec7397bf8239f53e5d4cf8d3572f938faeae6767ae9160a"),
}


def _sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("flatness", sorted(BEFORE))
def test_beta1_one_output_is_byte_identical_to_before(tmp_path, capsys, flatness):
    src = tmp_path / "v.csv"
    src.write_text("\n".join(f"{x},{y}" for x, y in V) + "\n")
    fit = _write_json(tmp_path / "u.json", mode="uniform", vertices=V.tolist(), alpha1=[1.0] * 4, alpha2=[3.0] * 4)
    want_csv, want_svg = BEFORE[flatness]
    poly = render_curve(V, 3.0, EPS, flatness=flatness)
    assert hashlib.sha256(curve_csv(poly).encode()).hexdigest() == want_csv
    assert hashlib.sha256(curve_svg(poly, V).encode()).hexdigest() == want_svg
    runs = [[src, "--beta2", "3"], [src, "--beta1", "1", "--beta2", "3"], [fit]]
    for k, head in enumerate(runs):
        csv, svg = tmp_path / f"{k}.csv", tmp_path / f"{k}.svg"
        for out in (csv, svg):
            assert command.run(_parse([*head, "--eps", EPS, "--flatness", flatness, "--out", out, "--control"])) == 0
        assert (_sha(csv), _sha(svg)) == (want_csv, want_svg), head
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == f"wrote {tmp_path / '0.csv'}: {poly.segments} segments, certified max error " \
                        f"{poly.max_bound:.3g} <= eps {EPS:g}"


def test_subdivide_bezier_is_the_loop_of_render_curve():
    from betaverify.render import curve_to_bezier

    poly = render_curve(V, 3.0, EPS)
    pieces = subdivide_bezier(curve_to_bezier(V, 3.0), EPS)
    assert np.array_equal(pieces.params, poly.params) and np.array_equal(pieces.bounds, poly.bounds)
    assert np.array_equal(pieces.ends[:, 0], poly.points[:-1])


def test_a_leaf_is_recomputed_bit_identically_from_its_segment():
    """Pieces split again after the evaluation check start from the same control points."""
    from betaverify.render.subdivision import _descend

    h = continuous_to_rational_bezier(ContinuousBetaSpline(V, A1, A2))
    pieces = subdivide_bezier(h, 1e-4, rational=True, max_depth=20)
    assert pieces.width.min() < pieces.scale // 8  # several levels deep
    for k in range(0, len(pieces.lo), 5):
        control = _descend(h, int(pieces.lo[k]), int(pieces.width[k]), pieces.scale, split_half_homogeneous)
        assert np.array_equal(control[[0, -1]], pieces.ends[k])


# ----------------------------------------------------------------------------- 1-D graphs


def test_one_dimensional_fit_is_drawn_as_its_graph(tmp_path):
    y = [[0.0], [1.0], [0.5], [2.0], [1.0], [1.5]]
    src = _write_json(tmp_path / "g.json", vertices=y, alpha1=A1, alpha2=A2)
    t, points = _render_csv(tmp_path, src)
    curve = ContinuousBetaSpline(np.array(y), A1, A2)
    assert points.shape[1] == 2 and np.array_equal(points[:, 0], t)
    np.testing.assert_allclose(points[:, 1], np.asarray(curve(t))[:, 0], rtol=0, atol=1e-12)
    _check_within_eps(curve, t, points, EPS, graph=True)
    svg = tmp_path / "g.svg"
    assert command.run(_parse([src, "--eps", EPS, "--out", svg])) == 0
    assert "graph (t, y(t))" in svg.read_text()


def test_one_dimensional_uniform_spline_graph():
    y = np.array([[0.0], [2.0], [-1.0], [0.5], [3.0]])
    curve = UniformBetaSpline(y, 3.0, 1.0)
    poly = render_spline(curve, 1e-4)
    assert poly.graph and np.array_equal(poly.points[:, 0], poly.params)
    _check_within_eps(curve, poly.params, poly.points, 1e-4, graph=True)


# ----------------------------------------------------------------------------- the rational Bezier form


def test_rational_maps_are_the_exact_nonnegative_bernstein_coefficients():
    from math import comb

    sigma = tuple(ContinuousBetaSpline(V, A1, A2).interpolant.wb)
    maps = rational_bezier_maps(sigma, 3)
    assert maps.shape == (4, 4, 19) and maps.min() >= 0
    u = np.linspace(0, 1, 13)
    bern = np.array([[comb(18, i) * x**i * (1 - x) ** (18 - i) for i in range(19)] for x in u])
    sig = 10 * u**3 - 15 * u**4 + 6 * u**5
    for j in range(4):
        for g in range(4):
            np.testing.assert_allclose(bern @ maps[j, g], u**g * sig**j, rtol=0, atol=1e-14)
    # sigma is flat to second order at both ends: three zero and three unit coefficients
    np.testing.assert_array_equal(maps[1, 0, :3], 0.0)
    np.testing.assert_array_equal(maps[1, 0, -3:], 1.0)
    np.testing.assert_array_equal(maps[0, 0], 1.0)  # the unit's coefficients are all 1


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**31 - 1), st.sampled_from([2, 3]))
def test_rational_form_is_the_continuous_curve(seed, d):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 8))
    v = rng.uniform(-3, 3, size=(n, d))
    a1 = rng.uniform(0.2, 5, size=n - 2)
    a2 = rng.uniform(0, 20, size=n - 2) * (rng.random(n - 2) < 0.7)
    curve = ContinuousBetaSpline(v, a1, a2)
    h = continuous_to_rational_bezier(curve)
    assert h.shape == (n - 3, 19, d + 1) and h[..., -1].min() > 0  # alpha1 > 0, alpha2 >= 0: positive weights
    t = rng.uniform(0, n - 3, size=15)
    k = np.minimum(np.floor(t), n - 4).astype(int)
    got = np.array([rational_point(h[kk], tt - kk) for kk, tt in zip(k, t)])
    np.testing.assert_allclose(got, np.asarray(curve(t)), rtol=0, atol=1e-11)


def _random_rational(rng, degree, d, collinear=False):
    r = rng.normal(size=(degree + 1, d))
    if collinear:
        r = r[0] + rng.normal(size=(degree + 1, 1)) * rng.normal(size=d)
    w = rng.uniform(0.05, 3, size=degree + 1)
    return np.concatenate([r * w[:, None], w[:, None]], axis=1)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([2, 3, 5, 18]), st.sampled_from([2, 3]), st.booleans())
def test_rational_flatness_bounds_are_sound(seed, degree, d, collinear):
    rng = np.random.default_rng(seed)
    h = _random_rational(rng, degree, d, collinear)
    s = np.linspace(0, 1, 301)
    p = np.array([rational_point(h, x) for x in s])
    a, b = h[0, :-1] / h[0, -1], h[-1, :-1] / h[-1, -1]
    ab = b - a
    lam = np.clip((p - a) @ ab / max(ab @ ab, 1e-300), 0, 1)
    to_chord = np.linalg.norm(p - (a + lam[:, None] * ab), axis=1).max()
    assert to_chord <= rational_chord_flatness(h[None])[0] + 1e-12
    corresponding = np.linalg.norm(p - (a + s[:, None] * ab), axis=1).max()
    assert corresponding <= rational_parametric_flatness(h[None])[0] + 1e-12


def test_rational_flatness_is_infinite_without_positive_weights():
    h = _random_rational(np.random.default_rng(0), 4, 2)
    h[2] *= -1.0
    assert np.isinf(rational_chord_flatness(h[None])[0]) and np.isinf(rational_parametric_flatness(h[None])[0])


def test_homogeneous_split_reparametrises_the_rational_curve():
    h = _random_rational(np.random.default_rng(2), 18, 3)
    left, right = split_half_homogeneous(h, 0)
    assert left[..., -1].min() > 0 and right[..., -1].min() > 0
    for s in np.linspace(0, 1, 9):
        np.testing.assert_allclose(rational_point(left, s), rational_point(h, s / 2), atol=1e-13)
        np.testing.assert_allclose(rational_point(right, s), rational_point(h, 0.5 + s / 2), atol=1e-13)


def test_power_to_bezier_matches_the_uniform_curve():
    curve = UniformBetaSpline(V, 0.6, 2.0)
    w = power_to_bezier(np.asarray(curve.power_coefficients()))
    for t in np.linspace(0, 2.999, 11):
        k = int(t)
        np.testing.assert_allclose(bezier_point(w[k], t - k, 0), np.asarray(curve(t)), atol=1e-13)


def test_bounds_count_the_distance_to_the_evaluated_points(monkeypatch):
    """The polyline's points come from the curve's own evaluation; their distance to the
    Bezier end points is part of each bound, and pieces over eps are split further."""
    curve = ContinuousBetaSpline(V, A1, A2)
    plain = render_spline(curve, EPS)
    original = type(curve).__call__
    shift = np.array([0.5 * EPS, 0.0])

    def shifted(self, t, **kwargs):
        return np.asarray(original(self, t, **kwargs)) + shift

    monkeypatch.setattr(type(curve), "__call__", shifted)
    moved = render_spline(curve, EPS)
    assert moved.max_bound <= EPS
    assert moved.bounds.min() >= 0.5 * EPS * (1 - 1e-12)  # the shift is counted in every piece
    assert moved.segments > plain.segments  # pieces with flatness over eps / 2 were split again


# ----------------------------------------------------------------------------- (f): errors


def _fit(**changes):
    data = dict(mode="continuous", vertices=V.tolist(), alpha1=A1, alpha2=A2)
    data.update(changes)
    return {k: v for k, v in data.items() if v is not ...}


BAD_FITS = [
    pytest.param(_fit(mode="uniform"), "mode \"uniform\" has one beta1 and one beta2, so every alpha1 must be equal",
                 id="uniform with varying alphas"),
    pytest.param(_fit(mode="uniform", alpha1=[2.0] * 4), "every alpha2 must be equal", id="uniform varying alpha2"),
    pytest.param(_fit(alpha1=A1[:3]),
                 "alpha1 has 3 values; an open curve of n = 6 vertices needs 4 (one per joint, n - 2)",
                 id="short alpha1"),
    pytest.param(_fit(alpha2=A2 + [1.0]), "alpha2 has 5 values", id="long alpha2"),
    pytest.param(_fit(closed=True), "alpha1 has 4 values; a closed curve of 6 cyclic points needs 6 (one per joint)",
                 id="closed with open lengths"),
    pytest.param(_fit(alpha1=[1.0, 0.0, 1.0, 1.0]), "alpha1 must be > 0 (bias) at every joint; joint 1 has 0.0",
                 id="alpha1 zero"),
    pytest.param(_fit(alpha1=[1.0, 1.0, -2.0, 1.0]), "alpha1 must be > 0", id="alpha1 negative"),
    pytest.param(_fit(alpha2=[0.0, -1.0, 0.0, 0.0]), "alpha2 must be >= 0 (tension", id="alpha2 negative"),
    pytest.param(_fit(alpha1=2.0), "expected a non-empty list of alpha1 values", id="alpha1 scalar"),
    pytest.param(_fit(alpha1=[[1.0, 1.0, 1.0, 1.0]]), "nested too deeply", id="alpha1 nested"),
    pytest.param(_fit(alpha2=[0.0, "x", 0.0, 0.0]), "entry 1 is \"x\", not a number", id="alpha2 string"),
    pytest.param(_fit(alpha2=[0.0, None, 0.0, 0.0]), "entry 1 is null, not a number", id="alpha2 null"),
    pytest.param(_fit(vertices=...), "needs the keys vertices, alpha1 and alpha2; missing: vertices", id="no vertices"),
    pytest.param(_fit(alpha2=...), "missing: alpha2", id="no alpha2"),
    pytest.param(_fit(mode="spline"), "\"mode\" must be one of continuous, uniform, beta2; got \"spline\"",
                 id="bad mode"),
    pytest.param(_fit(mode=3), "\"mode\" must be one of", id="mode not a string"),
    pytest.param(_fit(closed="yes"), "\"closed\" must be true or false; got \"yes\"", id="closed not a boolean"),
    pytest.param(_fit(mode="beta2"), "mode \"beta2\" has beta1 = 1 at every joint; alpha1 of joint 1 is 2.5",
                 id="beta2 mode with alpha1"),
    pytest.param(_fit(vertices=V[:3].tolist(), alpha1=[1.0], alpha2=[0.0]), "at least 4 control vertices, got 3",
                 id="too few vertices"),
    pytest.param(_fit(vertices=V[:2].tolist(), closed=True, alpha1=[1.0] * 2, alpha2=[0.0] * 2),
                 "at least 3 cyclic points, got 2", id="closed with 2 points"),
    pytest.param(_fit(vertices=np.zeros((6, 4)).tolist()), "shape (n, 1), (n, 2) or (n, 3), got (6, 4)",
                 id="4-d vertices"),
    pytest.param(_fit(vertices=[[0, 0], [1, 2], [2, 0], [3, 2], [4, 0], [5, 1e200]]), "magnitude at most",
                 id="huge vertex"),
]


@pytest.mark.parametrize("data, message", BAD_FITS)
def test_bad_fit_json_is_a_one_line_value_error_naming_the_file(tmp_path, data, message):
    src = _write_json(tmp_path / "fit.json", **data)
    with pytest.raises(ValueError) as info:
        command.run(_parse([src, "--eps", EPS, "--out", tmp_path / "o.csv"]))
    text = str(info.value)
    assert message in text and "\n" not in text
    assert text.startswith(f"{src}: ")
    assert not (tmp_path / "o.csv").exists()


def test_non_finite_values_in_a_fit_json_are_rejected(tmp_path):
    for key, text, where in (("alpha1", '[1, NaN, 1, 1]', "entry 1"), ("alpha2", '[0, 0, Infinity, 0]', "entry 2"),
                             ("vertices", None, "entry (1, 1)")):
        body = {"vertices": V.tolist(), "alpha1": A1, "alpha2": A2}
        raw = json.dumps(body)
        if key == "vertices":
            raw = raw.replace("[1.0, 2.0]", "[1.0, NaN]")
        else:
            raw = raw.replace(json.dumps(body[key]), text)
        src = tmp_path / f"{key}.json"
        src.write_text(raw)
        with pytest.raises(ValueError, match=rf"{key}.json: .*{where[:5]}.*not finite") as info:
            command.run(_parse([src, "--eps", EPS, "--out", tmp_path / "o.csv"]))
        assert where in str(info.value)


@pytest.mark.parametrize("options, message", [
    pytest.param(["--beta2", "1"], "the file gives the shape; drop --beta1/--beta2", id="beta2 with a fit"),
    pytest.param(["--beta1", "1"], "the file gives the shape; drop --beta1/--beta2", id="beta1 with a fit"),
    pytest.param(["--beta2", "0"], "the file gives the shape", id="default value given explicitly"),
])
def test_shape_options_with_a_fit_json_are_an_error(tmp_path, options, message):
    src = _write_json(tmp_path / "fit.json", **_fit())
    with pytest.raises(ValueError, match=message):
        command.run(_parse([src, *options, "--eps", EPS, "--out", tmp_path / "o.csv"]))


@pytest.mark.parametrize("argv, message", [
    pytest.param(["--sample", "goblet", "--surface", "--beta1", "2"], "surfaces are Beta2-spline surfaces (beta1 = 1)",
                 id="beta1 with a surface"),
    pytest.param(["--sample", "wave", "--beta1", "0"], "beta1 must be > 0", id="beta1 zero"),
    pytest.param(["--sample", "wave", "--beta1", "-2"], "beta1 must be > 0", id="beta1 negative"),
    pytest.param(["--sample", "wave", "--beta1", "nan"], "beta1 must be finite", id="beta1 NaN"),
    pytest.param(["--sample", "wave", "--beta1", "inf"], "beta1 must be finite", id="beta1 inf"),
    pytest.param(["--sample", "wave", "--beta1", "2", "--beta2", "-1"], "beta2 must be >= 0", id="negative beta2"),
])
def test_bad_beta1_is_a_value_error(tmp_path, argv, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        command.run(_parse([*argv, "--eps", "0.01", "--out", tmp_path / ("o.obj" if "--surface" in argv else "o.csv")]))


def test_beta1_one_is_accepted_with_a_surface(tmp_path):
    args = _parse(["--sample", "goblet", "--surface", "--beta1", "1", "--eps", "0.2", "--out", tmp_path / "g.obj"])
    assert command.run(args) == 0


def test_fit_json_with_surface_or_control_of_a_graph_is_an_error(tmp_path):
    src = _write_json(tmp_path / "fit.json", **_fit())
    with pytest.raises(ValueError, match="a fit result describes a curve, not a surface; drop --surface"):
        command.run(_parse([src, "--surface", "--eps", EPS, "--out", tmp_path / "o.obj"]))
    graph = _write_json(tmp_path / "g.json", **_fit(vertices=V[:, :1].tolist()))
    with pytest.raises(ValueError, match="no control polygon"):
        command.run(_parse([graph, "--control", "--eps", EPS, "--out", tmp_path / "o.svg"]))


def test_cli_exits_2_with_one_line_for_a_bad_fit(capsys, tmp_path):
    src = _write_json(tmp_path / "fit.json", **_fit(mode="uniform"))
    code = main(["render", str(src), "--eps", "0.01", "--out", str(tmp_path / "o.svg")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and len(err.splitlines()) == 1
    assert err.startswith("betaverify: error: ") and "fit.json" in err and "uniform" in err


def test_a_json_without_alphas_is_still_plain_vertices(tmp_path):
    src = _write_json(tmp_path / "v.json", vertices=V.tolist(), rms=1.0)
    assert command.load_fit(src) is None
    t, points = _render_csv(tmp_path, src)
    np.testing.assert_array_equal(points, render_curve(V, 0.0, EPS).points)


def test_render_spline_rejects_what_it_cannot_certify():
    with pytest.raises(ValueError, match="UniformBetaSpline or a ContinuousBetaSpline, got NaiveBetaSpline"):
        render_spline(NaiveBetaSpline(V, A1, [1.0] * 4), EPS)
    with pytest.raises(ValueError, match="alpha2 must be >= 0 at every joint"):
        render_spline(ContinuousBetaSpline(V, A1, [0.0, -0.5, 0.0, 0.0]), EPS)
    with pytest.raises(ValueError, match="beta2 must be >= 0"):
        render_spline(UniformBetaSpline(V, 2.0, -1.0), EPS)
    with pytest.raises(ValueError, match="eps must be > 0"):
        render_spline(UniformBetaSpline(V, 2.0, 1.0), 0.0)
    with pytest.raises(ValueError, match="flatness must be one of"):
        render_spline(UniformBetaSpline(V, 2.0, 1.0), EPS, flatness="line")
    with pytest.raises(SubdivisionLimitError, match="max_depth=2"):
        render_spline(ContinuousBetaSpline(V, A1, A2), 1e-9, max_depth=2)
