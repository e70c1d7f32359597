"""Exact Bézier (Bernstein) algebra: basis, coefficient matrices, de Casteljau.

The degree-``n`` Bernstein polynomials are
``B_i(u) = binomial(n, i) u^i (1 - u)^(n - i)``, ``i = 0..n``. Everything here is
derived from that definition with exact SymPy arithmetic, so it can serve as
the independent side of checks of printed Bézier matrices (BD85 E18, E21-E23,
E28-E32):

* :func:`power_matrix` ``D``: ``[B_0 .. B_n] = [1 u .. u^n] D``;
* :func:`to_bernstein`: the Bernstein coefficients of a polynomial on ``[0, 1]``
  (solving ``D b = power coefficients``), also for tensor products;
* :func:`de_casteljau` / :func:`split_matrices`: the control polygons of the two
  halves ``[0, t]``, ``[t, 1]`` by repeated convex combination (Lane-Riesenfeld
  midpoint subdivision at ``t = 1/2``).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy

from .certificates import bernstein_coefficients

__all__ = [
    "bernstein",
    "de_casteljau",
    "power_matrix",
    "split_matrices",
    "to_bernstein",
    "to_bernstein_2d",
]


def bernstein(n: int, u: sympy.Symbol) -> list[sympy.Expr]:
    """The degree-``n`` Bernstein polynomials ``B_0(u), ..., B_n(u)``."""
    if n < 0:
        raise ValueError(f"degree must be >= 0, got {n}")
    return [sympy.binomial(n, i) * u**i * (1 - u) ** (n - i) for i in range(n + 1)]


def power_matrix(n: int) -> sympy.Matrix:
    """``D`` with ``D[g, i]`` = coefficient of ``u^g`` in ``B_i(u)`` (BD85 E17/E18 for ``n = 3``)."""
    u = sympy.Symbol("u")
    polys = [sympy.Poly(b, u) for b in bernstein(n, u)]
    return sympy.Matrix(n + 1, n + 1, lambda g, i: polys[i].coeff_monomial(u**g))


def to_bernstein(poly: sympy.Expr, u: sympy.Symbol, n: int) -> list[sympy.Expr]:
    """Bernstein coefficients ``b_i`` with ``poly = sum_i b_i B_i(u)`` (degree ``<= n``), each
    in lowest terms: :func:`~betaverify.symbolic.certificates.bernstein_coefficients`, cancelled.

    Raises:
        ValueError: if ``poly`` has degree above ``n`` in ``u``.
    """
    return [sympy.cancel(c) for c in bernstein_coefficients(poly, u, n)]


def to_bernstein_2d(poly: sympy.Expr, u: sympy.Symbol, v: sympy.Symbol, n: int) -> sympy.Matrix:
    """Tensor Bernstein coefficients ``W[r, s]``: ``poly = sum W[r,s] B_r(u) B_s(v)``."""
    rows = to_bernstein(poly, u, n)
    return sympy.Matrix([to_bernstein(row, v, n) for row in rows])


def de_casteljau(points: Sequence[sympy.Expr], t: sympy.Expr) -> tuple[list[sympy.Expr], list[sympy.Expr]]:
    """Split a Bézier control polygon at ``t`` by repeated linear interpolation.

    Args:
        points: control points ``P_0 .. P_n`` (scalars or symbols: one coordinate).
        t: the split parameter.

    Returns:
        ``(left, right)``: control polygons of the curve on ``[0, t]`` and on
        ``[t, 1]``, each reparametrised to ``[0, 1]``.
    """
    if not points:
        raise ValueError("de Casteljau needs at least one control point")
    level = [sympy.sympify(p) for p in points]
    left, right = [level[0]], [level[-1]]
    while len(level) > 1:
        level = [sympy.expand((1 - t) * a + t * b) for a, b in zip(level, level[1:])]
        left.append(level[0])
        right.append(level[-1])
    return left, right[::-1]


def split_matrices(n: int, t: sympy.Expr = sympy.Rational(1, 2)) -> tuple[sympy.Matrix, sympy.Matrix]:
    """``(L, R)`` with ``W^L = L W`` and ``W^R = R W`` (BD85 E22/E23 at ``t = 1/2``)."""
    w = sympy.symbols(f"w0:{n + 1}")
    left, right = de_casteljau(w, t)

    def matrix(poly_list):
        return sympy.Matrix(n + 1, n + 1, lambda i, j: sympy.Poly(poly_list[i], *w).coeff_monomial(w[j]))

    return matrix(left), matrix(right)
