"""Adaptive subdivision rendering of Beta2-spline curves and surfaces (BD85, "Subdivision").

Public API:

* :func:`render_curve` -> :class:`Polyline`, :func:`render_surface` -> :class:`Mesh`
  (certified within ``eps``; see :mod:`betaverify.render.subdivision` for the proofs);
* :func:`render_spline` -> :class:`Polyline` for a uniformly-shaped (any ``beta1``) or
  continuously-shaped Beta-spline of :mod:`betaverify.numeric`, open or closed, 1-D
  as a graph; :func:`subdivide_bezier` -> :class:`BezierPieces`, the loop on Bezier
  (or rational Bezier) pieces;
* :func:`power_to_bezier`, :func:`continuous_to_rational_bezier`,
  :func:`split_half_homogeneous`, :func:`rational_point`;
* :func:`map_matrix_exact` (``D^{-1} C``, derived exactly), :func:`map_matrix`,
  :func:`curve_to_bezier`, :func:`surface_to_bezier`;
* reference evaluators :func:`evaluate_curve`, :func:`evaluate_surface`;
* export :func:`write` (.csv/.svg/.obj/.ply) and the ``render`` sub-command in
  :mod:`betaverify.render.command`.
"""

from .bezier import (
    bernstein_matrix,
    continuous_to_rational_bezier,
    curve_to_bezier,
    evaluate_curve,
    evaluate_surface,
    map_matrix,
    map_matrix_exact,
    power_to_bezier,
    rational_point,
    split_half,
    split_half_homogeneous,
    surface_to_bezier,
)
from .export import curve_csv, curve_svg, curve_title, mesh_obj, mesh_ply, write
from .samples import goblet, sample_curves
from .subdivision import (
    BezierPieces,
    Mesh,
    Polyline,
    SubdivisionLimitError,
    chord_flatness,
    line_flatness,
    parametric_flatness,
    plane_flatness,
    rational_chord_flatness,
    rational_parametric_flatness,
    render_curve,
    render_spline,
    render_surface,
    subdivide_bezier,
    surface_certificate,
)

__all__ = [
    "BezierPieces",
    "Mesh",
    "Polyline",
    "SubdivisionLimitError",
    "bernstein_matrix",
    "chord_flatness",
    "continuous_to_rational_bezier",
    "curve_csv",
    "curve_svg",
    "curve_title",
    "curve_to_bezier",
    "evaluate_curve",
    "evaluate_surface",
    "goblet",
    "line_flatness",
    "map_matrix",
    "map_matrix_exact",
    "mesh_obj",
    "mesh_ply",
    "parametric_flatness",
    "plane_flatness",
    "power_to_bezier",
    "rational_chord_flatness",
    "rational_parametric_flatness",
    "rational_point",
    "render_curve",
    "render_spline",
    "render_surface",
    "sample_curves",
    "split_half",
    "split_half_homogeneous",
    "subdivide_bezier",
    "surface_certificate",
    "surface_to_bezier",
    "write",
]
