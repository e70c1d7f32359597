"""Beta2-spline to Bezier maps, midpoint subdivision, and a reference evaluator.

A Beta2-spline segment with control vertices ``V_0..V_3`` is

    Q(u) = [1 u u^2 u^3] C(beta2) V,        0 <= u <= 1            (BD85 E6, E16)

and a cubic Bezier curve with control vertices ``W_0..W_3`` is

    P(u) = [B_0(u) .. B_3(u)] W = [1 u u^2 u^3] D W,   B_i(u) = binom(3, i) u^i (1 - u)^(3 - i)

(E17). Since the powers of ``u`` are linearly independent, ``Q = P`` for every
vertex set iff ``W = D^{-1} C V`` (E20). Here ``C`` is the *derived* coefficient
matrix (:func:`betaverify.symbolic.beta2_basis`, the exact solution of the G2
system), ``D`` is read off the Bernstein polynomials, and ``M = D^{-1} C`` is
computed exactly over QQ(beta2) once at import, then turned into a numpy function
with ``sympy.lambdify``. Nothing here is typed in from the paper.

A patch is ``S(u, v) = [1 u u^2 u^3] C V C^T [1 v v^2 v^3]^T`` with ``V`` the 4x4
control graph, first index along ``u`` (E26-E27); its Bezier graph is
``W = M V M^T`` (E28), applied per coordinate.

The *reference evaluator* (:func:`evaluate_curve`, :func:`evaluate_surface`) uses
the power form with ``C`` directly (lambdified basis functions), not ``M`` nor
de Casteljau, so that tests of the renderer compare two independent routes.

Beta-splines of :mod:`betaverify.numeric` (any ``beta1``, continuously shaped):

* A uniformly-shaped curve has cubic segments ``Q_s(u) = sum_g P[s, g] u^g``
  (:meth:`~betaverify.numeric.UniformBetaSpline.power_coefficients`); their Bezier
  polygons are ``W[s] = D^{-1} P[s]`` (:func:`power_to_bezier`, ``D`` as above).
* A continuously-shaped curve (BB83 §5, shape functions
  ``beta_k(u) = alpha_k[s] + (alpha_k[s+1] - alpha_k[s]) sigma(u)``, E26:
  ``sigma(u) = 10u^3 - 15u^4 + 6u^5``) has *rational* segments

      Q_s(u) = sum_{j,g} C[s, j, g] sigma^j u^g / sum_j D[s, j] sigma^j

  (:meth:`~betaverify.numeric.ContinuousBetaSpline.sigma_polynomials`, expanded
  exactly from the E17 numerators and ``delta``). With ``J`` the degree in
  ``sigma`` (3) and ``p`` that of ``sigma`` (5), numerator and denominator are
  polynomials in ``u`` of degree ``<= N = pJ + 3`` (18). Each product
  ``u^g sigma(u)^j`` has fixed Bernstein coefficients of degree ``N``, computed
  exactly once (:func:`betaverify.symbolic.certificates.bernstein_coefficients`;
  for E26 they are ``>= 0``, since ``sigma`` has the Bernstein coefficients
  ``0, 0, 0, 1, 1, 1`` and Bernstein products and degree elevation are positive
  combinations), so the segment is the rational Bezier curve with homogeneous
  control points ``H_i = (w_i R_i, w_i)``: ``w_i`` the Bernstein coefficients of
  ``delta(beta1(u), beta2(u))``, ``w_i R_i`` those of the numerator
  (:func:`continuous_to_rational_bezier`). When every ``w_i > 0``,
  ``Q_s(u) = sum_i B_i(u) w_i R_i / sum_i B_i(u) w_i`` is a convex combination
  of the ``R_i``; for ``alpha1 > 0``, ``alpha2 >= 0`` that holds, because
  ``delta`` is a polynomial in ``(beta1, beta2)`` with positive coefficients
  (:func:`betaverify.numeric.basis.delta_expr`) and ``beta1(u), beta2(u)`` have
  nonnegative Bernstein coefficients. De Casteljau on the ``H_i``
  (:func:`split_half_homogeneous`) splits the rational curve at ``u = 1/2``.
"""

from __future__ import annotations

from functools import lru_cache

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import sympy

__all__ = [
    "bernstein_matrix",
    "continuous_to_rational_bezier",
    "map_matrix_exact",
    "map_matrix",
    "curve_to_bezier",
    "surface_to_bezier",
    "power_to_bezier",
    "rational_bezier_maps",
    "rational_point",
    "split_half",
    "split_half_homogeneous",
    "bezier_point",
    "basis_values",
    "evaluate_curve",
    "evaluate_surface",
]

# The exact forms are derived on first use, not at import: the fit command imports this
# package's renderer, and SymPy (a third of a second) is not needed until a map is.


@lru_cache(maxsize=None)
def _symbols() -> tuple[sympy.Symbol, sympy.Symbol]:
    import sympy

    return sympy.symbols("u beta2")


def bernstein_matrix() -> sympy.Matrix:
    """The cubic Bezier coefficient matrix ``D``: ``D[g, i]`` is the ``u^g`` coefficient of ``B_i(u)``.

    Derived from ``B_i(u) = binom(3, i) u^i (1 - u)^(3 - i)`` (BD85 E17), not transcribed.
    """
    import sympy

    _u, _ = _symbols()
    bernstein = [sympy.binomial(3, i) * _u**i * (1 - _u) ** (3 - i) for i in range(4)]
    return sympy.Matrix([[sympy.Poly(b, _u).coeff_monomial(_u**g) for b in bernstein] for g in range(4)])


@lru_cache(maxsize=None)
def map_matrix_exact() -> sympy.Matrix:
    """The exact 4x4 matrix ``M(beta2) = D^{-1} C(beta2)`` with ``W = M V`` (BD85 E20).

    Entries are rational functions of ``beta2`` in lowest terms.
    """
    import sympy

    from betaverify.symbolic import beta2_basis, coefficient_matrix

    c = coefficient_matrix(beta2_basis())
    return (bernstein_matrix().inv() * c).applyfunc(sympy.factor)


@lru_cache(maxsize=None)
def _map_function():
    import sympy

    return sympy.lambdify(_symbols()[1], map_matrix_exact(), modules="numpy")


@lru_cache(maxsize=None)
def _power_to_bezier() -> np.ndarray:
    """``D^{-1}`` as float64: Bezier polygon ``W = D^{-1} P`` of the power coefficients ``P``."""
    return np.array(bernstein_matrix().inv(), dtype=np.float64)


@lru_cache(maxsize=None)
def _basis_function():
    import sympy

    from betaverify.symbolic import SEGMENTS, beta2_basis

    u, beta2 = _symbols()
    return sympy.lambdify((beta2, u), [beta2_basis()[r] for r in SEGMENTS], modules="numpy")


def map_matrix(beta2: float) -> np.ndarray:
    """``M(beta2)`` as a float64 array of shape (4, 4) (the lambdified exact matrix)."""
    return np.asarray(_map_function()(float(beta2)), dtype=np.float64).reshape(4, 4)


def curve_to_bezier(vertices: np.ndarray, beta2: float) -> np.ndarray:
    """Bezier control polygons of all segments of a Beta2-spline curve.

    Args:
        vertices: (n, d) control vertices, n >= 4.
        beta2: tension.

    Returns:
        (n - 3, 4, d): ``W[k] = M V[k:k+4]``, the Bezier polygon of segment ``k``
        (global parameter ``t`` in ``[k, k + 1]``).
    """
    v = np.asarray(vertices, dtype=np.float64)
    windows = np.stack([v[k : k + 4] for k in range(v.shape[0] - 3)])
    return np.einsum("ar,krx->kax", map_matrix(beta2), windows)


def surface_to_bezier(vertices: np.ndarray, beta2: float) -> np.ndarray:
    """Bezier control graphs of all patches of a Beta2-spline surface.

    Args:
        vertices: (n, m, 3) control graph, first index along ``u``.
        beta2: tension.

    Returns:
        (n - 3, m - 3, 4, 4, 3): ``W[i, j] = M V[i:i+4, j:j+4] M^T`` (BD85 E28).
    """
    v = np.asarray(vertices, dtype=np.float64)
    m = map_matrix(beta2)
    n_u, n_v = v.shape[0] - 3, v.shape[1] - 3
    windows = np.stack([np.stack([v[i : i + 4, j : j + 4] for j in range(n_v)]) for i in range(n_u)])
    return np.einsum("ar,bs,ijrsx->ijabx", m, m, windows)


def split_half(w: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau subdivision at parameter 1/2 along ``axis`` (which has length 4).

    With ``w_0..w_3`` the control points along ``axis``, the left half has
    ``w_0, (w_0+w_1)/2, (w_0+2w_1+w_2)/4, (w_0+3w_1+3w_2+w_3)/8`` and the right
    half the mirror image (repeated midpoints, i.e. the Lane-Riesenfeld
    midpoint split, BD85 E22-E23). Works on any batch shape.
    """
    w = np.moveaxis(w, axis, 0)
    a01, a12, a23 = 0.5 * (w[0] + w[1]), 0.5 * (w[1] + w[2]), 0.5 * (w[2] + w[3])
    b0, b1 = 0.5 * (a01 + a12), 0.5 * (a12 + a23)
    c = 0.5 * (b0 + b1)
    left = np.stack([w[0], a01, b0, c])
    right = np.stack([c, b1, a23, w[3]])
    return np.moveaxis(left, 0, axis), np.moveaxis(right, 0, axis)


def bezier_point(w: np.ndarray, s: float, axis: int) -> np.ndarray:
    """Evaluate the Bezier polygon(s) along ``axis`` at parameter ``s`` (de Casteljau)."""
    w = np.moveaxis(w, axis, 0)
    pts = [w[0], w[1], w[2], w[3]]
    while len(pts) > 1:
        pts = [(1 - s) * p + s * q for p, q in zip(pts[:-1], pts[1:])]
    return pts[0]


def basis_values(beta2: float, u: np.ndarray) -> np.ndarray:
    """``[b_-2(u), b_-1(u), b_0(u), b_1(u)]`` stacked on the last axis (lambdified exact basis)."""
    u = np.asarray(u, dtype=np.float64)
    values = _basis_function()(float(beta2), u)
    return np.stack([np.broadcast_to(np.asarray(b, dtype=np.float64), u.shape) for b in values], axis=-1)


def _locate(t: np.ndarray, pieces: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment index ``floor(t)`` (the last segment owns its right end) and local parameter."""
    t = np.asarray(t, dtype=np.float64)
    k = np.clip(np.floor(t), 0, pieces - 1).astype(np.int64)
    return k, t - k


def evaluate_curve(vertices: np.ndarray, beta2: float, t: np.ndarray) -> np.ndarray:
    """The Beta2-spline curve at global parameters ``t`` in ``[0, n - 3]`` (power form with C).

    Segment ``k`` uses ``V[k..k+3]`` weighted by ``b_-2 .. b_1`` (BD85 E6).

    Returns:
        array of shape ``t.shape + (d,)``.
    """
    v = np.asarray(vertices, dtype=np.float64)
    k, u = _locate(t, v.shape[0] - 3)
    b = basis_values(beta2, u)
    return sum(b[..., r, None] * v[k + r] for r in range(4))


def evaluate_surface(vertices: np.ndarray, beta2: float, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The Beta2-spline surface at global parameters ``(u, v)`` in ``[0, n-3] x [0, m-3]``.

    ``S = sum_{r,s} V[i+r, j+s] b_r(u - i) b_s(v - j)`` (BD85 E26), power form with C.

    Returns:
        array of shape ``broadcast(u, v).shape + (3,)``.
    """
    g = np.asarray(vertices, dtype=np.float64)
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    i, su = _locate(u, g.shape[0] - 3)
    j, sv = _locate(v, g.shape[1] - 3)
    bu, bv = basis_values(beta2, su), basis_values(beta2, sv)
    return sum(bu[..., r, None] * bv[..., s, None] * g[i + r, j + s] for r in range(4) for s in range(4))


# ----------------------------------------------------------------------------- Beta-splines of betaverify.numeric


def _graph_power(coefficients: np.ndarray) -> np.ndarray:
    """Power coefficients with the global parameter ``t = s + u`` prepended as coordinate 0."""
    s = coefficients.shape[0]
    t = np.zeros((s, 4, 1))
    t[:, 0, 0] = np.arange(s, dtype=np.float64)
    t[:, 1, 0] = 1.0
    return np.concatenate([t, coefficients], axis=-1)


def power_to_bezier(coefficients: np.ndarray, *, graph: bool = False) -> np.ndarray:
    """Bezier polygons of cubic segments given in power form.

    Args:
        coefficients: (s, 4, d) with segment ``Q_s(u) = sum_g coefficients[s, g] u^g``,
            e.g. :meth:`betaverify.numeric.UniformBetaSpline.power_coefficients`.
        graph: prepend the global parameter ``t = s + u`` as a first coordinate, so that
            a functional spline ``y(t)`` (``d = 1``) becomes its graph ``(t, y(t))``.

    Returns:
        (s, 4, d) (``d + 1`` with ``graph``): ``W[s] = D^{-1} P[s]`` with ``D`` from
        :func:`bernstein_matrix` (the same identity of polynomials as BD85 E20).
    """
    p = np.asarray(coefficients, dtype=np.float64)
    if graph:
        p = _graph_power(p)
    return np.einsum("ag,sgx->sax", _power_to_bezier(), p)


@lru_cache(maxsize=None)
def rational_bezier_maps(sigma: tuple[float, ...], degree_in_sigma: int) -> np.ndarray:
    """Bernstein coefficients of ``u^g sigma(u)^j`` in one common degree, derived exactly.

    Args:
        sigma: power coefficients of ``sigma(u)`` (floats, taken as the exact binary
            rationals they are, so the map is exact for the curve actually evaluated).
        degree_in_sigma: ``J``, the largest power of ``sigma``.

    Returns:
        (J + 1, 4, N + 1) float64 ``E`` with ``u^g sigma(u)^j = sum_i E[j, g, i] B^N_i(u)``,
        ``N = deg(sigma) J + 3``.
    """
    import sympy

    from betaverify.symbolic.certificates import bernstein_coefficients

    _u, _ = _symbols()
    sig = sum(sympy.Rational(c) * _u**g for g, c in enumerate(sigma))
    n = sympy.Poly(sig, _u).degree() * degree_in_sigma + 3
    table = [[bernstein_coefficients(_u**g * sig**j, _u, n) for g in range(4)] for j in range(degree_in_sigma + 1)]
    return np.array(table, dtype=np.float64)


def continuous_to_rational_bezier(curve, *, graph: bool = False) -> np.ndarray:
    """Homogeneous rational Bezier control points of every segment of a continuously-shaped curve.

    Args:
        curve: a :class:`betaverify.numeric.ContinuousBetaSpline` whose interpolant has the
            form ``a + (b - a) sigma(u)`` (E26, the default).
        graph: prepend ``t = s + u`` as a first coordinate (see :func:`power_to_bezier`);
            its homogeneous form is ``(s + u) delta(u)``.

    Returns:
        (s, N + 1, d + 1) (``d + 2`` with ``graph``) array ``H`` with
        ``Q_s(u) = sum_i B^N_i(u) H[s, i, :-1] / sum_i B^N_i(u) H[s, i, -1]`` (module
        docstring), each segment's homogeneous coordinates scaled by ``+-1`` so that
        its weight at ``u = 0`` (``delta`` at joint ``s``, nonzero) is positive.

    Raises:
        ValueError: if the interpolant is not of that form.
    """
    den, num = (np.asarray(a, dtype=np.float64) for a in curve.sigma_polynomials())  # (s, J+1), (s, d, J+1, 4)
    if graph:
        t = np.zeros((num.shape[0], 1) + num.shape[2:])
        t[:, 0, :, 0] = np.arange(num.shape[0], dtype=np.float64)[:, None] * den
        t[:, 0, :, 1] = den
        num = np.concatenate([t, num], axis=1)
    maps = rational_bezier_maps(tuple(float(c) for c in curve.interpolant.wb), den.shape[1] - 1)
    weights = np.einsum("sj,ji->si", den, maps[:, 0, :])
    points = np.einsum("sxjg,jgi->six", num, maps)
    h = np.concatenate([points, weights[..., None]], axis=-1)
    return h * np.where(h[:, :1, -1:] < 0, -1.0, 1.0)


def split_half_homogeneous(w: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau subdivision at parameter 1/2 along ``axis`` for any degree.

    On homogeneous points ``(w_i R_i, w_i)`` this splits the rational curve (the
    projection commutes with the linear de Casteljau steps), with all new weights
    averages of the old ones, so positive weights stay positive.
    """
    w = np.moveaxis(w, axis, 0)
    level = list(w)
    left, right = [level[0]], [level[-1]]
    while len(level) > 1:
        level = [0.5 * (p + q) for p, q in zip(level[:-1], level[1:])]
        left.append(level[0])
        right.append(level[-1])
    return np.moveaxis(np.stack(left), 0, axis), np.moveaxis(np.stack(right[::-1]), 0, axis)


def rational_point(h: np.ndarray, s: float) -> np.ndarray:
    """The rational Bezier curve with homogeneous control points ``h`` (N + 1, D + 1) at ``s``."""
    level = list(np.asarray(h, dtype=np.float64))
    while len(level) > 1:
        level = [(1 - s) * p + s * q for p, q in zip(level[:-1], level[1:])]
    return level[0][:-1] / level[0][-1]
