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
    solve_basis,
    uniform_bspline_basis,
)
from .identity import compare_forms, find_witness, format_point, is_zero, sides_at

__all__ = [
    "SEGMENTS",
    "SEGMENT_NAMES",
    "coefficient_matrix",
    "BasisSystem",
    "JointRule",
    "basis_system",
    "beta2_basis",
    "beta_spline_basis",
    "compare_forms",
    "find_witness",
    "format_point",
    "is_zero",
    "sides_at",
    "solve_basis",
    "uniform_bspline_basis",
]
