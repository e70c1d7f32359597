"""End conditions of BB83 §5.5: repeated end vertices, phantom vertices, closed curves.

Every function returns a new curve of the same kind with the vertex sequence
extended; each added segment adds one joint whose shape parameters replicate the
nearest end joint's (BB83 §5.5: "replicate alpha values as well as vertices").

Phantom vertices: the new first segment is ``Q_0(u) = V_{-1} b_{-2}(u) + V_0 b_{-1}(u)
+ V_1 b_0(u) + V_2 b_1(u)``, and a requirement on ``Q_0^{(k)}(0)`` is the linear
equation

    V_{-1} b_{-2}^{(k)}(0) = target - V_0 b_{-1}^{(k)}(0) - V_1 b_0^{(k)}(0) - V_2 b_1^{(k)}(0),

solved with the basis derivatives of the *extended* curve at ``u = 0`` obtained by
autodiff (so it holds for any interpolant, not only E26). The terminal end is the
mirror image: ``V_n`` weights ``b_1`` of the last segment at ``u = 1``.
"""

from __future__ import annotations

from typing import Literal

import jax
import jax.numpy as jnp

from ._util import as_float, check_vertices, x64
from .curves import AbstractBetaSpline, ContinuousBetaSpline, UniformBetaSpline, taylor

__all__ = ["closed_curve", "double_end", "phantom_end", "shaped_curve", "triple_end", "Requirement"]

End = Literal["start", "end", "both"]
Requirement = Literal["point", "vertex", "first_derivative", "second_derivative", "zero_second_derivative"]
_ORDER = {"point": 0, "vertex": 0, "first_derivative": 1, "second_derivative": 2, "zero_second_derivative": 2}


def _check_end(end: str) -> None:
    if end not in ("start", "end", "both"):
        raise ValueError(f"end must be 'start', 'end' or 'both'; got {end!r}")


def _repeat_end(curve: AbstractBetaSpline, copies: int, end: End) -> AbstractBetaSpline:
    _check_end(end)
    v = curve.vertices
    n_start = copies if end in ("start", "both") else 0
    n_end = copies if end in ("end", "both") else 0
    new = jnp.concatenate([jnp.repeat(v[:1], n_start, axis=0), v, jnp.repeat(v[-1:], n_end, axis=0)])
    return curve._extended(new, n_start, n_end)


@x64
def double_end(curve: AbstractBetaSpline, end: End = "both") -> AbstractBetaSpline:
    """Double end vertex: prepend (append) one copy of ``V_0`` (``V_{n-1}``).

    The added segment ``V_0 (b_{-2} + b_{-1}) + V_1 b_0 + V_2 b_1`` starts on the line
    ``V_0 V_1``, tangent to it, with zero curvature.

    Raises:
        ValueError: ``end`` not one of 'start', 'end', 'both'.
    """
    return _repeat_end(curve, 1, end)


@x64
def triple_end(curve: AbstractBetaSpline, end: End = "both") -> AbstractBetaSpline:
    """Triple end vertex: two extra copies, so the curve starts (ends) at ``V_0`` (``V_{n-1}``)
    with a straight first segment.

    Raises:
        ValueError: ``end`` not one of 'start', 'end', 'both'.
    """
    return _repeat_end(curve, 2, end)


def _basis_derivative(curve: AbstractBetaSpline, segment: int, u: float, order: int) -> jax.Array:
    seg = jnp.asarray(segment, dtype=jnp.int32)
    return taylor(lambda x: curve.basis(seg, x), jnp.asarray(u, dtype=jnp.float64), order)[order]


@x64
def phantom_end(
    curve: AbstractBetaSpline,
    requirement: Requirement,
    value=None,
    *,
    end: Literal["start", "end"] = "start",
) -> AbstractBetaSpline:
    """Add a phantom vertex ``V_{-1}`` (or ``V_n``) chosen so that the new end segment meets
    one requirement of BB83 §5.5.

    Args:
        curve: any curve.
        requirement: ``"point"`` (``Q(0) = value``), ``"vertex"`` (``Q(0) = V_0``),
            ``"first_derivative"`` (``Q'(0) = value``), ``"second_derivative"``
            (``Q''(0) = value``) or ``"zero_second_derivative"`` (``Q''(0) = 0``);
            at the terminal end the same at ``u = 1`` of the last segment.
        value: ``(d,)`` target for "point", "first_derivative", "second_derivative".
        end: ``"start"`` or ``"end"``.

    Returns:
        The extended curve (one more vertex, segment and joint).

    Raises:
        ValueError: unknown requirement or end, missing/extra/ill-shaped ``value``,
            a vanishing coefficient of the phantom vertex.
    """
    if requirement not in _ORDER:
        raise ValueError(f"requirement must be one of {sorted(_ORDER)}; got {requirement!r}")
    if end not in ("start", "end"):
        raise ValueError(f"end must be 'start' or 'end'; got {end!r}")
    needs_value = requirement in ("point", "first_derivative", "second_derivative")
    if needs_value and value is None:
        raise ValueError(f"requirement {requirement!r} needs a target value")
    if not needs_value and value is not None:
        raise ValueError(f"requirement {requirement!r} takes no value; got {value!r}")
    v = curve.vertices
    d = v.shape[1]
    order = _ORDER[requirement]
    if needs_value:
        target = as_float("value", value)
        if target.shape != (d,):
            raise ValueError(f"value must have shape ({d},); got {tuple(target.shape)}")
    elif requirement == "vertex":
        target = v[0] if end == "start" else v[-1]
    else:
        target = jnp.zeros(d)
    zero = jnp.zeros((1, d))
    if end == "start":
        ext = curve._extended(jnp.concatenate([zero, v]), 1, 0)
        w = _basis_derivative(ext, 0, 0.0, order)
        pivot, rest = w[0], jnp.sum(w[1:, None] * ext.vertices[1:4], axis=0)
    else:
        ext = curve._extended(jnp.concatenate([v, zero]), 0, 1)
        w = _basis_derivative(ext, ext.num_segments - 1, 1.0, order)
        pivot, rest = w[3], jnp.sum(w[:3, None] * ext.vertices[-4:-1], axis=0)
    if abs(float(pivot)) < 1e-14:
        raise ValueError(f"the phantom vertex has a vanishing coefficient ({float(pivot)}) in requirement {requirement!r}")
    phantom = (target - rest) / pivot
    new = jnp.concatenate([phantom[None], v]) if end == "start" else jnp.concatenate([v, phantom[None]])
    return curve._extended(new, 1 if end == "start" else 0, 0 if end == "start" else 1)


@x64
def closed_curve(points, *, beta1=None, beta2=None, alpha1=None, alpha2=None, interpolant=None) -> AbstractBetaSpline:
    """A closed G2 curve through the cyclic control polygon ``P_0 .. P_{m-1}`` (BB83 §5.5).

    The vertices are ``P_0 .. P_{m-1}, P_0, P_1, P_2`` (the first three repeat at the
    end), giving ``m`` segments; the joint where the curve closes (``t = 0`` and
    ``t = m``) uses the same shape parameters on both sides.

    Args:
        points: ``(m, d)`` distinct cyclic control points, ``m >= 3``.
        beta1, beta2: scalars for a uniformly-shaped curve, or
        alpha1, alpha2: ``(m,)`` values at joints ``0 .. m-1`` for a
            continuously-shaped one (joint ``m`` repeats joint 0).
        interpolant: optional shape interpolant for the continuous case.

    Raises:
        ValueError: fewer than 3 points, both or neither kind of shape parameter,
            wrong alpha lengths.
    """
    p = check_vertices("points", points, min_count=3)
    m = p.shape[0]
    v = jnp.concatenate([p, p[:3]])
    uniform = beta1 is not None or beta2 is not None
    continuous = alpha1 is not None or alpha2 is not None
    if uniform == continuous:
        raise ValueError("give either beta1/beta2 (uniform) or alpha1/alpha2 (continuous), not both or neither")
    if uniform:
        return UniformBetaSpline(v, 1.0 if beta1 is None else beta1, 0.0 if beta2 is None else beta2, closed=True)
    a1 = as_float("alpha1", 1.0 if alpha1 is None else alpha1)
    a2 = as_float("alpha2", 0.0 if alpha2 is None else alpha2)
    a1 = jnp.broadcast_to(a1, (m,)) if a1.ndim == 0 else a1
    a2 = jnp.broadcast_to(a2, (m,)) if a2.ndim == 0 else a2
    for name, a in (("alpha1", a1), ("alpha2", a2)):
        if a.shape != (m,):
            raise ValueError(f"{name} of a closed curve needs one value per point (length {m}); got shape {tuple(a.shape)}")
    return ContinuousBetaSpline(
        v, jnp.concatenate([a1, a1[:1]]), jnp.concatenate([a2, a2[:1]]), interpolant=interpolant, closed=True
    )


def shaped_curve(vertices, alpha1, alpha2, *, closed: bool = False, uniform: bool = False) -> AbstractBetaSpline:
    """The curve a fit describes: the one dispatch of ``betaverify fit``'s problem, its
    result and ``betaverify render`` of a fit file.

    Args:
        vertices: ``(n, d)`` control vertices; with ``closed`` the distinct cyclic points.
        alpha1, alpha2: per-joint values, or with ``uniform`` the scalars ``beta1, beta2``.
        closed: a closed curve (:func:`closed_curve`).
        uniform: a uniformly-shaped curve (:class:`UniformBetaSpline`), else a
            continuously-shaped one (:class:`ContinuousBetaSpline`).

    Raises:
        ValueError: the constructors' rules.
    """
    if closed:
        if uniform:
            return closed_curve(vertices, beta1=alpha1, beta2=alpha2)
        return closed_curve(vertices, alpha1=alpha1, alpha2=alpha2)
    if uniform:
        return UniformBetaSpline(vertices, alpha1, alpha2)
    return ContinuousBetaSpline(vertices, alpha1, alpha2)
