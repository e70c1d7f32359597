"""Adaptive subdivision rendering of Beta2-spline curves and surfaces (BD85, "Subdivision").

Public API:

* :func:`render_curve` -> :class:`Polyline`, :func:`render_surface` -> :class:`Mesh`
  (certified within ``eps``; see :mod:`betaverify.render.subdivision` for the proofs);
* :func:`map_matrix_exact` (``D^{-1} C``, derived exactly), :func:`map_matrix`,
  :func:`curve_to_bezier`, :func:`surface_to_bezier`;
* reference evaluators :func:`evaluate_curve`, :func:`evaluate_surface`;
* export :func:`write` (.csv/.svg/.obj/.ply) and the ``render`` sub-command in
  :mod:`betaverify.render.command`.
"""

from .bezier import (
    bernstein_matrix,
    curve_to_bezier,
    evaluate_curve,
    evaluate_surface,
    map_matrix,
    map_matrix_exact,
    split_half,
    surface_to_bezier,
)
from .export import curve_csv, curve_svg, mesh_obj, mesh_ply, write
from .samples import goblet, sample_curves
from .subdivision import (
    Mesh,
    Polyline,
    SubdivisionLimitError,
    chord_flatness,
    line_flatness,
    parametric_flatness,
    plane_flatness,
    render_curve,
    render_surface,
    surface_certificate,
)

__all__ = [
    "Mesh",
    "Polyline",
    "SubdivisionLimitError",
    "bernstein_matrix",
    "chord_flatness",
    "curve_csv",
    "curve_svg",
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
    "render_curve",
    "render_surface",
    "sample_curves",
    "split_half",
    "surface_certificate",
    "surface_to_bezier",
    "write",
]
