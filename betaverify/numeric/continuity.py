"""Numeric G2 residuals at joints (BB83 E13-E15) and jumps of ``T`` and ``K`` (E11, E12).

At a joint between a left piece ``L`` (at ``u = 1``) and a right piece ``R`` (at
``u = 0``) whose rule has shape parameters ``beta1, beta2``:

    e13 = R(0) - L(1)
    e14 = R'(0) - beta1 L'(1)
    e15 = R''(0) - beta1^2 L''(1) - beta2 L'(1)

plus ``T_R - T_L`` and ``K_R - K_L``. All vanish (to rounding) for uniformly- and
continuously-shaped Beta-splines with E26; the tangent and curvature jumps vanish
for any G2 curve, whatever its parametrisation.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float, Int

from ._util import x64
from .curves import AbstractBetaSpline, _curvature_vector, _tangent
from .surfaces import AbstractBetaSplineSurface

__all__ = ["JointResiduals", "joint_continuity", "surface_joint_continuity"]


class JointResiduals(eqx.Module):
    """Residuals at a set of joints; each field has the joints on its leading axes.

    Attributes:
        joints: which joint each row belongs to (curves: joint index; surfaces: see
            :func:`surface_joint_continuity`).
        e13, e14, e15: vector residuals of E13, E14, E15, ``(..., d)``.
        tangent_jump: ``T_R - T_L``; curvature_jump: ``K_R - K_L``.
        scale: a length scale (max ``|L^{(k)}|``, ``k = 0..2``) for relative statements.
    """

    joints: Int[Array, " j"]
    e13: Float[Array, "... d"]
    e14: Float[Array, "... d"]
    e15: Float[Array, "... d"]
    tangent_jump: Float[Array, "... d"]
    curvature_jump: Float[Array, "... d"]
    scale: Float[Array, ""]

    def max_abs(self) -> dict[str, float]:
        """Largest absolute entry of each residual (0 when there are no joints)."""
        out = {}
        for name in ("e13", "e14", "e15", "tangent_jump", "curvature_jump"):
            a = np.asarray(getattr(self, name))
            out[name] = float(np.abs(a).max()) if a.size else 0.0
        return out


def _residuals(joints, left, right, b1, b2) -> JointResiduals:
    l0, l1, l2 = left
    r0, r1, r2 = right
    b1 = b1[..., None]
    b2 = b2[..., None]
    scale = jnp.max(jnp.stack([jnp.max(jnp.abs(x)) if x.size else jnp.asarray(0.0) for x in left]))
    return JointResiduals(
        joints=joints,
        e13=r0 - l0,
        e14=r1 - b1 * l1,
        e15=r2 - b1**2 * l2 - b2 * l1,
        tangent_jump=_tangent(r1) - _tangent(l1),
        curvature_jump=_curvature_vector(r1, r2) - _curvature_vector(l1, l2),
        scale=scale,
    )


@x64
def joint_continuity(curve: AbstractBetaSpline) -> JointResiduals:
    """E13-E15 residuals and ``T``/``K`` jumps at every interior joint of ``curve``
    (joints ``1 .. n - 4``; for a closed curve also the closing joint, reported as 0),
    with the joint's own ``beta1, beta2`` from :meth:`joint_shape`.
    """
    ns = curve.num_segments
    b1, b2 = curve.joint_shape()
    joints = np.arange(1, ns)
    left_seg = joints - 1
    right_seg = joints
    if curve.closed:
        joints = np.append(joints, 0)
        left_seg = np.append(left_seg, ns - 1)
        right_seg = np.append(right_seg, 0)
    left = curve.derivatives_at(jnp.asarray(left_seg), jnp.ones(len(joints)), 2)
    right = curve.derivatives_at(jnp.asarray(right_seg), jnp.zeros(len(joints)), 2)
    return _residuals(jnp.asarray(joints), left, right, b1[joints], b2[joints])


@x64
def surface_joint_continuity(surface: AbstractBetaSplineSurface, direction: str = "u", samples: int = 7) -> JointResiduals:
    """Residuals across the interior patch boundaries of a surface.

    For ``direction="u"`` the boundary ``tu = k`` (``k = 1 .. m - 4``) between patches
    ``(k - 1, q)`` and ``(k, q)`` is sampled at ``samples`` values of ``v`` per patch
    column ``q``; the left/right pieces are the isoparametric curves in ``u`` and the
    rule uses ``beta(0, v)`` of the right patch (equal to ``beta(1, v)`` of the left
    one). ``direction="v"`` is the transpose. Result fields have shape
    ``(boundaries, patches along the boundary, samples, d)``.

    Raises:
        ValueError: ``direction`` not "u"/"v"; ``samples < 1``.
    """
    if direction not in ("u", "v"):
        raise ValueError(f"direction must be 'u' or 'v'; got {direction!r}")
    if samples < 1:
        raise ValueError(f"samples must be >= 1; got {samples}")
    mu, mv = surface.num_patches
    across, along = (mu, mv) if direction == "u" else (mv, mu)
    k = np.arange(1, across)
    c = np.arange(along)
    s = np.linspace(0.0, 1.0, samples)
    kk, cc, ss = np.meshgrid(k, c, s, indexing="ij")
    kk, cc, ss = jnp.asarray(kk), jnp.asarray(cc), jnp.asarray(ss)
    one, zero = jnp.ones_like(ss), jnp.zeros_like(ss)

    def at(patch_across, local_across, order):
        if direction == "u":
            return surface.partial_at(patch_across, cc, local_across, ss, order, 0)
        return surface.partial_at(cc, patch_across, ss, local_across, 0, order)

    left = tuple(at(kk - 1, one, o) for o in range(3))
    right = tuple(at(kk, zero, o) for o in range(3))
    if direction == "u":
        b1, b2 = surface.shape_parameters(kk, cc, zero, ss)
    else:
        b1, b2 = surface.shape_parameters(cc, kk, ss, zero)
    return _residuals(jnp.asarray(k), left, right, b1, b2)
