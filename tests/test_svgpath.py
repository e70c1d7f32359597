"""SVG path data as samples (issue #28, item 6): ``betaverify.svgpath.read_svg_path`` and
its use by the fit loaders (``load_points``, ``load_samples``)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from betaverify.fit import FitError, load_points
from betaverify.fit.io import load_samples
from betaverify.svgpath import read_svg_path

from .conftest import ROOT

#: Control-point distance of the standard 4-cubic circle (its radius errs by at most 2.7e-4).
K = 0.5522847498307936
CIRCLE = (f"M 1 0 C 1 {K} {K} 1 0 1 C {-K} 1 -1 {K} -1 0 "
          f"C -1 {-K} {-K} -1 0 -1 C {K} -1 1 {-K} 1 0 Z")


def svg(tmp_path, body: str, name: str = "shape.svg", namespace: bool = True):
    path = tmp_path / name
    xmlns = ' xmlns="http://www.w3.org/2000/svg"' if namespace else ""
    path.write_text(f'<?xml version="1.0" encoding="UTF-8"?>\n<svg{xmlns} viewBox="0 0 10 10">{body}</svg>\n')
    return path


def samples(tmp_path, d: str, count: int = 400, **kw):
    return read_svg_path(svg(tmp_path, f'<path d="{d}"/>', **kw), count=count)


def gaps(points: np.ndarray, closed: bool) -> np.ndarray:
    if closed:
        points = np.vstack([points, points[:1]])
    return np.hypot(*np.diff(points, axis=0).T)


# ============================================================================ what is read


@pytest.mark.parametrize("namespace", [True, False], ids=["in the svg namespace", "without a namespace"])
def test_a_circle_of_four_cubics_gives_equally_spaced_points_on_the_unit_circle(tmp_path, namespace):
    points, closed = read_svg_path(svg(tmp_path, f'<g fill="none"><path id="c" d="{CIRCLE}"/></g>',
                                       namespace=namespace), count=400)
    assert closed is True and points.shape == (400, 2) and points.dtype == np.float64
    np.testing.assert_array_equal(points[0], [1.0, 0.0])
    np.testing.assert_allclose(np.hypot(*points.T), 1.0, atol=3e-4)
    step = gaps(points, closed)
    assert np.ptp(step) / step.mean() < 1e-3, np.ptp(step) / step.mean()
    # once round the loop, counter-clockwise in the path's coordinates, start not repeated
    angles = np.unwrap(np.arctan2(points[:, 1], points[:, 0]))
    np.testing.assert_allclose(np.diff(angles), 2 * np.pi / 400, rtol=1e-3)
    assert step[-1] == pytest.approx(step.mean(), rel=1e-3)


def test_a_closed_square_includes_its_closing_side_and_does_not_repeat_its_start(tmp_path):
    points, closed = samples(tmp_path, "M0 0 H1 V1 H0 Z", count=8)
    assert closed
    np.testing.assert_allclose(points, [[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1], [0.5, 1], [0, 1], [0, 0.5]],
                               atol=1e-15)


def test_an_open_path_includes_both_end_points_exactly(tmp_path):
    points, closed = samples(tmp_path, "M 0.1 0.2 C 1 3 4 -2 5.3 0.7 Q 7 7 9.9 8.1", count=50)
    assert closed is False
    np.testing.assert_array_equal(points[0], [0.1, 0.2])
    np.testing.assert_array_equal(points[-1], [9.9, 8.1])
    # equally spaced along the curve: the chords differ only by the curvature under them
    step = gaps(points, closed)
    assert np.ptp(step) / step.mean() < 0.05


def test_h_and_v_draw_horizontal_and_vertical_lines(tmp_path):
    points, closed = samples(tmp_path, "M 0 0 H 3 V 4 h -3 v -2", count=13)
    assert not closed
    expected = [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3], [3, 4], [2, 4], [1, 4], [0, 4], [0, 3], [0, 2]]
    np.testing.assert_allclose(points, expected, atol=1e-14)


@pytest.mark.parametrize("absolute, relative", [
    pytest.param("M 1 1 L 4 1 L 4 5 L 1 1", "m 1 1 l 3 0 l 0 4 l -3 -4", id="lines"),
    pytest.param("M 1 1 H 4 V 5 H 2 V 1", "m 1 1 h 3 v 4 h -2 v -4", id="horizontal and vertical lines"),
    pytest.param("M 1 1 C 2 3 4 3 5 1 C 6 0 7 0 8 2", "m 1 1 c 1 2 3 2 4 0 c 1 -1 2 -1 3 1", id="cubics"),
    pytest.param("M 1 1 Q 3 4 5 1 Q 7 -2 8 2", "m 1 1 q 2 3 4 0 q 2 -3 3 1", id="quadratics"),
    pytest.param("M 1 1 L 4 1 L 4 5 Z", "m 1 1 l 3 0 l 0 4 z", id="a closed polygon"),
])
def test_relative_commands_draw_the_same_path_as_their_absolute_twins(tmp_path, absolute, relative):
    a, a_closed = samples(tmp_path, absolute, count=97, name="a.svg")
    r, r_closed = samples(tmp_path, relative, count=97, name="r.svg")
    assert a_closed == r_closed
    np.testing.assert_allclose(r, a, atol=1e-12)


@pytest.mark.parametrize("implicit, explicit", [
    pytest.param("M 0 0 1 0 1 1", "M 0 0 L 1 0 L 1 1", id="pairs after M are lines"),
    pytest.param("m 1 1 1 0 0 1", "M 1 1 L 2 1 L 2 2", id="pairs after m are relative lines"),
    pytest.param("M 0 0 L 1 0 1 1 0 1", "M 0 0 L 1 0 L 1 1 L 0 1", id="repeated L"),
    pytest.param("M 0 0 H 1 2 V 1 2", "M 0 0 H 1 H 2 V 1 V 2", id="repeated H and V"),
    pytest.param("M 0 0 c 1 1 2 1 3 0 1 -1 2 -1 3 0", "M 0 0 C 1 1 2 1 3 0 C 4 -1 5 -1 6 0", id="repeated relative c"),
    pytest.param("M 0 0 Q 1 1 2 0 3 -1 4 0", "M 0 0 Q 1 1 2 0 Q 3 -1 4 0", id="repeated Q"),
    pytest.param("M0,0L1-1.5.5.5", "M 0 0 L 1 -1.5 L 0.5 0.5", id="numbers without separators"),
    pytest.param("M 0 0 M 2 2 L 3 3", "M 2 2 L 3 3", id="a moveto before any drawing only moves"),
])
def test_implicit_repeated_coordinates_continue_the_command(tmp_path, implicit, explicit):
    a, _ = samples(tmp_path, implicit, count=41, name="a.svg")
    b, _ = samples(tmp_path, explicit, count=41, name="b.svg")
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_a_quadratic_is_the_cubic_it_elevates_to(tmp_path):
    p0, p1, p2 = np.array([0.0, 0.0]), np.array([2.0, 3.0]), np.array([5.0, -1.0])
    c1, c2 = (p0 + 2 / 3 * (p1 - p0)).tolist(), (p2 + 2 / 3 * (p1 - p2)).tolist()
    quad, _ = samples(tmp_path, "M 0 0 Q 2 3 5 -1", count=30, name="q.svg")
    cubic, _ = samples(tmp_path, f"M 0 0 C {c1[0]!r} {c1[1]!r} {c2[0]!r} {c2[1]!r} 5 -1", count=30, name="c.svg")
    np.testing.assert_allclose(quad, cubic, atol=1e-12)
    # the quadratic's own points: B(1/2) = (p0 + 2 p1 + p2) / 4 lies on the sampled curve
    mid = (p0 + 2 * p1 + p2) / 4
    assert np.hypot(*(quad - mid).T).min() < 0.2


def test_the_count_sets_the_number_of_samples(tmp_path):
    for count in (2, 3, 1000):
        points, _ = samples(tmp_path, "M 0 0 L 10 0", count=count)
        np.testing.assert_allclose(points[:, 0], np.linspace(0, 10, count), atol=1e-12)
        np.testing.assert_array_equal(points[:, 1], 0.0)


# ============================================================================ what is refused


BAD_DOCUMENTS = [
    pytest.param('<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">'
                 '<svg><path d="M0 0 L1 1"/></svg>', "<!DOCTYPE declarations are not allowed", id="a DOCTYPE"),
    pytest.param('<svg><!ENTITY x "y"><path d="M0 0 L1 1"/></svg>', "<!ENTITY declarations are not allowed",
                 id="an ENTITY"),
    pytest.param('<svg><path d="M0 0 L1 1"/><g><path d="M2 2 L3 3"/></g></svg>', "2 <path> elements",
                 id="two paths"),
    pytest.param('<svg><rect width="1" height="1"/></svg>', "no <path> element", id="no path"),
    pytest.param('<svg><g transform="translate(1 2)"><path d="M0 0 L1 1"/></g></svg>',
                 "transforms are not supported (<g> has a transform)", id="a transform on an ancestor"),
    pytest.param('<svg><path transform="scale(2)" d="M0 0 L1 1"/></svg>',
                 "transforms are not supported (<path> has a transform)", id="a transform on the path"),
    pytest.param('<svg><path style="transform: rotate(90deg)" d="M0 0 L1 1"/></svg>',
                 "transforms are not supported", id="a CSS transform"),
    pytest.param('<svg><svg x="5"><path d="M0 0 L1 1"/></svg></svg>', "nested <svg> viewport", id="a nested svg"),
    pytest.param('<svg><path d="M0 0 L1 1"/>', "not well-formed XML", id="not XML"),
    pytest.param('<html><path d="M0 0 L1 1"/></html>', "not an SVG document (the root element is <html>",
                 id="not an SVG"),
    pytest.param('<svg><path/></svg>', "has no d attribute", id="no d"),
    pytest.param('<svg><path d=" \n "/></svg>', "d attribute is empty", id="an empty d"),
]

BAD_PATH_DATA = [
    pytest.param("M 0 0 L 1 1 M 2 2 L 3 3", "several subpaths ('M' at character 13 after drawing)",
                 id="two subpaths"),
    pytest.param("M 0 0 L 1 1 Z L 2 2", "several subpaths ('L' after Z", id="drawing after Z"),
    pytest.param("M 0 0 A 1 1 0 0 1 2 0", "unsupported command 'A' (elliptical arc) at character 7",
                 id="an arc command"),
    pytest.param("M 0 0 a 1 1 0 0 1 2 0", "unsupported command 'a' (elliptical arc)", id="a relative arc"),
    pytest.param("M 0 0 C 1 1 2 1 3 0 S 5 -1 6 0", "unsupported command 'S' (smooth cubic)", id="a smooth cubic"),
    pytest.param("M 0 0 T 1 1", "unsupported command 'T' (smooth quadratic)", id="a smooth quadratic"),
    pytest.param("M 0 0 L 1 +", "bad number at character 11: '+'", id="a sign without digits"),
    pytest.param("M 0 0 L 1 1x", "bad path data at character 12: 'x' is neither a number nor a command",
                 id="a letter that is no command"),
    pytest.param("M 0 0 L 1 \u0661", "bad number at character 11", id="a non-ASCII digit"),
    pytest.param("M 0 0 L 1 1e999", "number '1e999' at character 11 is too large", id="an overflowing number"),
    pytest.param("M 0 0 L 1", "'L' at character 7 needs groups of 2 numbers, got 1", id="a missing coordinate"),
    pytest.param("M 0 0 C 1 1 2 2", "'C' at character 7 needs groups of 6 numbers, got 4", id="a short cubic"),
    pytest.param("M 0 0 L Z", "'L' at character 7 has no coordinates", id="a command without coordinates"),
    pytest.param("M 0 0 L 1 1 Z 3", "numbers after 'Z'", id="numbers after Z"),
    pytest.param("L 1 1", "must start with M or m, not 'L'", id="no moveto first"),
    pytest.param("M 0,,0 L 1 1", "unexpected ',' at character 5", id="two commas"),
    pytest.param("M 0 0, L 1 1", "unexpected ',' at character 6", id="a comma before a command"),
]


def assert_one_line_error_naming(path, message: str, **kw) -> None:
    with pytest.raises(ValueError) as info:
        read_svg_path(path, **kw)
    text = str(info.value)
    assert message in text and str(path) in text and "\n" not in text, text


@pytest.mark.parametrize("document, message", BAD_DOCUMENTS)
def test_bad_documents_are_refused_with_one_line_naming_the_file(tmp_path, document, message):
    path = tmp_path / "bad.svg"
    path.write_text(document)
    assert_one_line_error_naming(path, message)


@pytest.mark.parametrize("d, message", BAD_PATH_DATA)
def test_bad_path_data_is_refused_with_one_line_naming_the_file(tmp_path, d, message):
    assert_one_line_error_naming(svg(tmp_path, f'<path d="{d}"/>', name="bad.svg"), f"path data: {message}")


@pytest.mark.parametrize("d", [
    pytest.param("M 1 1", id="only a moveto"),
    pytest.param("M 1 1 L 1 1 Z", id="a line to the start"),
    pytest.param("M 1 1 C 1 1 1 1 1 1", id="a cubic collapsed to a point"),
])
def test_a_zero_length_path_is_refused(tmp_path, d):
    assert_one_line_error_naming(svg(tmp_path, f'<path d="{d}"/>', name="dot.svg"), "the path has zero length")


@pytest.mark.parametrize("count", [1, 0, -5, 2.0, 10.5, True, "400", None])
def test_the_count_must_be_an_integer_of_at_least_2(tmp_path, count):
    path = svg(tmp_path, '<path d="M 0 0 L 1 1"/>', name="ok.svg")
    assert_one_line_error_naming(path, f"the sample count must be an integer >= 2, got {count!r}", count=count)


def test_files_that_are_not_utf8_svg_files_are_refused(tmp_path):
    latin = tmp_path / "latin.svg"
    latin.write_bytes('<svg><!-- \u00e9 --><path d="M0 0 L1 1"/></svg>'.encode("latin-1"))
    assert_one_line_error_naming(latin, "not UTF-8 text")
    assert_one_line_error_naming(tmp_path / "missing.svg", "no such file")
    (tmp_path / "shape.txt").write_text('<svg><path d="M0 0 L1 1"/></svg>')
    assert_one_line_error_naming(tmp_path / "shape.txt", "not an .svg file")


def test_errors_are_raised_as_the_given_exception_class(tmp_path):
    class Custom(Exception):
        pass

    path = svg(tmp_path, '<path d="M 0 0 A 1 1 0 0 1 2 0"/>')
    with pytest.raises(Custom, match="shape.svg: path data: unsupported command 'A'"):
        read_svg_path(path, error=Custom)


def test_importing_svgpath_does_not_import_jax():
    code = "import sys, betaverify.svgpath; sys.exit('jax' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


# ============================================================================ the fit loaders


def test_load_samples_gives_the_svg_samples_and_whether_the_path_is_closed(tmp_path):
    path = svg(tmp_path, f'<path d="{CIRCLE}"/>')
    points, closed = load_samples(path, count=64)
    expected, _ = read_svg_path(path, count=64)
    assert closed is True
    np.testing.assert_array_equal(points, expected)
    np.testing.assert_array_equal(load_points(path, count=64), expected)
    assert load_points(path).shape == (400, 2)
    open_points, open_closed = load_samples(svg(tmp_path, '<path d="M 0 0 L 3 4"/>', name="line.svg"), dim=2, count=6)
    assert open_closed is False
    np.testing.assert_allclose(open_points, np.linspace([0, 0], [3, 4], 6), atol=1e-15)


def test_load_samples_says_nothing_about_closure_for_a_table(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("0 0\n1 1\n2 0\n")
    points, closed = load_samples(path)
    assert closed is None
    np.testing.assert_array_equal(points, [[0, 0], [1, 1], [2, 0]])


def test_fit_loaders_report_svg_problems_as_fit_errors_naming_the_file(tmp_path):
    path = svg(tmp_path, '<path d="M 0 0 L 1 1 M 2 2 L 3 3"/>', name="two.svg")
    with pytest.raises(FitError, match="two.svg: path data: several subpaths"):
        load_samples(path)
    with pytest.raises(FitError, match="two.svg: path data: several subpaths"):
        load_points(path)
    line = svg(tmp_path, '<path d="M 0 0 L 1 1"/>', name="line.svg")
    with pytest.raises(FitError, match="line.svg: samples have dimension 2, expected 3"):
        load_samples(line, dim=3)
    with pytest.raises(FitError, match="line.svg: the sample count must be an integer >= 2, got 1"):
        load_samples(line, count=1)
