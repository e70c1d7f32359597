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
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy

from betaverify.symbolic import SEGMENTS, beta2_basis, coefficient_matrix

__all__ = [
    "bernstein_matrix",
    "map_matrix_exact",
    "map_matrix",
    "curve_to_bezier",
    "surface_to_bezier",
    "split_half",
    "bezier_point",
    "basis_values",
    "evaluate_curve",
    "evaluate_surface",
]

_u, _beta2 = sympy.symbols("u beta2")


def bernstein_matrix() -> sympy.Matrix:
    """The cubic Bezier coefficient matrix ``D``: ``D[g, i]`` is the ``u^g`` coefficient of ``B_i(u)``.

    Derived from ``B_i(u) = binom(3, i) u^i (1 - u)^(3 - i)`` (BD85 E17), not transcribed.
    """
    bernstein = [sympy.binomial(3, i) * _u**i * (1 - _u) ** (3 - i) for i in range(4)]
    return sympy.Matrix([[sympy.Poly(b, _u).coeff_monomial(_u**g) for b in bernstein] for g in range(4)])


@lru_cache(maxsize=None)
def map_matrix_exact() -> sympy.Matrix:
    """The exact 4x4 matrix ``M(beta2) = D^{-1} C(beta2)`` with ``W = M V`` (BD85 E20).

    Entries are rational functions of ``beta2`` in lowest terms.
    """
    c = coefficient_matrix(beta2_basis())
    return (bernstein_matrix().inv() * c).applyfunc(sympy.factor)


_MAP = sympy.lambdify(_beta2, map_matrix_exact(), modules="numpy")
_BASIS = sympy.lambdify((_beta2, _u), [beta2_basis()[r] for r in SEGMENTS], modules="numpy")


def map_matrix(beta2: float) -> np.ndarray:
    """``M(beta2)`` as a float64 array of shape (4, 4) (the lambdified exact matrix)."""
    return np.asarray(_MAP(float(beta2)), dtype=np.float64).reshape(4, 4)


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
    values = _BASIS(float(beta2), u)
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
