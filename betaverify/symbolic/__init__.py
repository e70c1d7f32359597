"""Exact mathematics (SymPy/mpmath): constraint systems, basis segments, identities."""

from .constraints import (
    SEGMENTS,
    SEGMENT_NAMES,
    coefficient_matrix,
    BasisSystem,
    JointRule,
    basis_system,
    beta2_basis,
    beta_spline_basis,
    beta_spline_denominator,
    solve_basis,
    uniform_bspline_basis,
)
from .identity import find_witness, format_point, generic_witness, is_zero, part_witness, sides_at

__all__ = [
    "SEGMENTS",
    "SEGMENT_NAMES",
    "coefficient_matrix",
    "BasisSystem",
    "JointRule",
    "basis_system",
    "beta2_basis",
    "beta_spline_basis",
    "beta_spline_denominator",
    "find_witness",
    "format_point",
    "generic_witness",
    "is_zero",
    "part_witness",
    "sides_at",
    "solve_basis",
    "uniform_bspline_basis",
]
