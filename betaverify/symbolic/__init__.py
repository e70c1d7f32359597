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
from .identity import compare_forms, find_witness, format_point, generic_witness, is_zero, sides_at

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
    "compare_forms",
    "find_witness",
    "format_point",
    "generic_witness",
    "is_zero",
    "sides_at",
    "solve_basis",
    "uniform_bspline_basis",
]
