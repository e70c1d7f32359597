"""Exact differential geometry at a joint of a piecewise curve (BB83 §4-5).

Three pieces, all exact (SymPy):

* **jets through the chain rule.** A basis segment ``b(beta1, beta2, u)`` with
  ``beta1 = beta1(u)``, ``beta2 = beta2(u)`` has, at ``u = a``,

      d/du b   = b_u + b_1 beta1' + b_2 beta2'
      d2/du2 b = b_uu + 2 b_u1 beta1' + 2 b_u2 beta2'
                 + b_11 beta1'^2 + 2 b_12 beta1' beta2' + b_22 beta2'^2
                 + b_1 beta1'' + b_2 beta2''

  (subscripts are partial derivatives, all taken at ``(beta1(a), beta2(a), a)``).
  Only the 2-jet ``(beta(a), beta'(a), beta''(a))`` of each interpolant enters, so
  the rational function ``b`` is never composed with the degree-5 interpolant.
* **jump residuals** of BB83 E13-E15 between a left piece at ``u = 1`` and a right
  piece at ``u = 0``, for a given rule.
* **Frenet quantities** from derivative vectors: the unit tangent
  ``T = Q'/|Q'|`` and the curvature vector ``K = dT/ds`` which, with
  ``ds/du = |Q'|``, is

      K = (|Q'|^2 Q'' - (Q'.Q'') Q') / |Q'|^4

  (obtained by differentiating ``T``; :func:`curvature_vector` returns this
  rational form, and the E12 check proves it equals ``dT/ds`` by symbolic
  differentiation). Equality of unit tangents is decided without square roots:
  ``T_a = T_b`` iff ``a x b = 0`` and ``a.b > 0``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import sympy

__all__ = [
    "Jet",
    "composite_jet",
    "cross",
    "curvature_vector",
    "dot",
    "jet",
    "jump_residuals",
    "g2_rule",
    "same_direction",
]

u, beta1, beta2 = sympy.symbols("u beta1 beta2")

#: ``(value, first derivative, second derivative)`` at one parameter value.
Jet = tuple[sympy.Expr, sympy.Expr, sympy.Expr]


def jet(f: sympy.Expr, at: sympy.Expr, var: sympy.Symbol = u) -> Jet:
    """The 2-jet ``(f(at), f'(at), f''(at))`` of ``f`` in ``var``."""
    d1 = sympy.diff(f, var)
    d2 = sympy.diff(d1, var)
    return tuple(sympy.expand(g.subs(var, at)) for g in (f, d1, d2))  # type: ignore[return-value]


def composite_jet(
    b: sympy.Expr,
    beta1_jet: Jet,
    beta2_jet: Jet,
    at: sympy.Expr,
    var: sympy.Symbol = u,
    params: tuple[sympy.Symbol, sympy.Symbol] = (beta1, beta2),
) -> Jet:
    """2-jet at ``var = at`` of ``b(beta1(var), beta2(var), var)`` by the chain rule.

    Args:
        b: a function of ``params`` and ``var`` (e.g. a basis segment of E17).
        beta1_jet, beta2_jet: ``(beta(at), beta'(at), beta''(at))`` of the interpolants.
        at: the parameter value.

    Returns:
        ``(value, first, second)`` derivative of the composite at ``at``, each
        brought to a single cancelled fraction.
    """
    p1, p2 = params
    point = {p1: beta1_jet[0], p2: beta2_jet[0], var: at}
    g1, g2 = beta1_jet[1], beta2_jet[1]
    h1, h2 = beta1_jet[2], beta2_jet[2]

    def d(*wrt):
        return sympy.diff(b, *wrt).subs(point, simultaneous=True)

    value = b.subs(point, simultaneous=True)
    first = d(var) + d(p1) * g1 + d(p2) * g2
    second = (
        d(var, var)
        + 2 * d(var, p1) * g1
        + 2 * d(var, p2) * g2
        + d(p1, p1) * g1**2
        + 2 * d(p1, p2) * g1 * g2
        + d(p2, p2) * g2**2
        + d(p1) * h1
        + d(p2) * h2
    )
    return tuple(sympy.cancel(sympy.together(x)) for x in (value, first, second))  # type: ignore[return-value]


Rule = Callable[[sympy.Expr, sympy.Expr, Jet, Jet], tuple[sympy.Expr, sympy.Expr, sympy.Expr]]


def g2_rule(b1: sympy.Expr, b2: sympy.Expr, left: Jet, right: Jet) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """Residuals of E13-E15, ``right - required(left)``; all zero when the rule holds:

        R(0) - L(1),   R'(0) - b1 L'(1),   R''(0) - b1^2 L''(1) - b2 L'(1).
    """
    return (right[0] - left[0], right[1] - b1 * left[1], right[2] - b1**2 * left[2] - b2 * left[1])


def jump_residuals(
    left: Jet, right: Jet, b1: sympy.Expr, b2: sympy.Expr, rule: Rule = g2_rule
) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """The rule's residuals at a joint, each cancelled to a single fraction."""
    return tuple(sympy.cancel(sympy.together(r)) for r in rule(b1, b2, left, right))  # type: ignore[return-value]


def dot(a: Sequence[sympy.Expr], b: Sequence[sympy.Expr]) -> sympy.Expr:
    """Euclidean inner product."""
    if len(a) != len(b):
        raise ValueError(f"vectors of different dimension: {len(a)} and {len(b)}")
    return sum((x * y for x, y in zip(a, b)), sympy.Integer(0))


def cross(a: Sequence[sympy.Expr], b: Sequence[sympy.Expr]) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """Cross product in R^3 (2-D vectors are embedded with z = 0)."""
    a3 = tuple(a) + (sympy.Integer(0),) * (3 - len(a))
    b3 = tuple(b) + (sympy.Integer(0),) * (3 - len(b))
    if len(a3) != 3 or len(b3) != 3:
        raise ValueError("cross products need 2-D or 3-D vectors")
    return (
        a3[1] * b3[2] - a3[2] * b3[1],
        a3[2] * b3[0] - a3[0] * b3[2],
        a3[0] * b3[1] - a3[1] * b3[0],
    )


def curvature_vector(d1: Sequence[sympy.Expr], d2: Sequence[sympy.Expr]) -> tuple[sympy.Expr, ...]:
    """``K = dT/ds = (|Q'|^2 Q'' - (Q'.Q'') Q') / |Q'|^4`` from ``Q'`` and ``Q''``.

    Raises:
        ValueError: if ``Q' = 0`` (no tangent, no curvature vector).
    """
    n2 = dot(d1, d1)
    if n2 == 0:
        raise ValueError("Q' = 0: the curvature vector is undefined where the curve is singular")
    c = dot(d1, d2)
    return tuple(sympy.cancel((n2 * y - c * x) / n2**2) for x, y in zip(d1, d2))


def same_direction(a: Sequence[sympy.Expr], b: Sequence[sympy.Expr]) -> bool:
    """Whether the exact vectors ``a``, ``b`` (nonzero) have the same unit vector."""
    if all(sympy.simplify(x) == 0 for x in a) or all(sympy.simplify(x) == 0 for x in b):
        raise ValueError("a zero vector has no direction")
    return all(sympy.simplify(c) == 0 for c in cross(a, b)) and bool(sympy.simplify(dot(a, b)) > 0)


def substitute(values: Mapping[sympy.Symbol, sympy.Expr], exprs: Sequence[sympy.Expr]) -> tuple[sympy.Expr, ...]:
    """Substitute exactly and cancel."""
    return tuple(sympy.cancel(sympy.sympify(e).subs(values, simultaneous=True)) for e in exprs)
