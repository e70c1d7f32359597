"""Tensor-product Beta-spline surfaces (BB83 §4.1, §5.7) in JAX (float64).

The control mesh is ``V[i, j]``, shape ``(m, n, d)`` with ``m, n >= 4`` and
``d >= 2`` (``d = 3`` for normals and curvatures). Patch ``(p, q)`` (``0 <= p < m - 3``,
``0 <= q < n - 3``) is

    Q_{p,q}(u, v) = sum_{a,b=0..3} V[p+a, q+b] b_{a-2}(u) b_{b-2}(v)         (E19/E20)

and a global parameter ``(tu, tv)`` in ``[0, m-3] x [0, n-3]`` selects patch
``(floor(tu), floor(tv))`` (the last patch owns the upper edge).

Uniformly-shaped: one ``(beta1, beta2)``. Continuously-shaped: alpha values at the
mesh joints (patch corners), arrays ``(m - 2, n - 2)``; inside patch ``(p, q)``

    beta(u, v) = H(H(alpha[p, q], alpha[p+1, q]; u), H(alpha[p, q+1], alpha[p+1, q+1]; u); v),

which for the (affine) E26 interpolant ``H(a, b; x) = (1 - s(x)) a + s(x) b`` is
exactly BB83 E28; the same ``beta1(u, v), beta2(u, v)`` enter ``b(u)`` and ``b(v)``.

Partial derivatives of any order come from nested ``jax.jvp`` along ``u`` and ``v``.
With ``E = Qu.Qu, F = Qu.Qv, G = Qv.Qv`` and ``L, M, N`` the projections of
``Quu, Quv, Qvv`` on the unit normal ``n = Qu x Qv / |Qu x Qv|``:

    K = (L N - M^2) / (E G - F^2),     H = (E N - 2 F M + G L) / (2 (E G - F^2)).
"""

from __future__ import annotations

import abc
import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from . import basis as _basis
from .curves import _gather_columns, _horner, _stack, _windows
from ._util import (
    Flattened,
    as_float,
    check_broadcast,
    check_domain,
    check_index,
    check_integer,
    check_positive,
    flattened_with_table,
    is_concrete,
    once_per_object,
    parameter_array,
    x64,
)

__all__ = ["AbstractBetaSplineSurface", "ContinuousBetaSplineSurface", "UniformBetaSplineSurface"]


def _check_mesh(vertices):
    v = as_float("vertices", vertices)
    if v.ndim != 3:
        raise ValueError(f"vertices of a surface must have shape (m, n, d); got shape {tuple(v.shape)}")
    if v.shape[0] < 4 or v.shape[1] < 4:
        raise ValueError(f"a surface needs a control mesh of at least 4 x 4 vertices; got {v.shape[0]} x {v.shape[1]}")
    if v.shape[2] < 2:
        raise ValueError(f"vertices must have dimension d >= 2; got d = {v.shape[2]}")
    return v


class AbstractBetaSplineSurface(eqx.Module):
    """Evaluation, partial derivatives, normals and curvatures of a Beta-spline surface."""

    vertices: eqx.AbstractVar[Float[Array, "m n d"]]

    @property
    def num_patches(self) -> tuple[int, int]:
        """``(m - 3, n - 3)``."""
        return self.vertices.shape[0] - 3, self.vertices.shape[1] - 3

    @abc.abstractmethod
    def shape_parameters(self, p, q, u, v) -> tuple[Array, Array]:
        """``(beta1, beta2)`` at local ``(u, v)`` of patch ``(p, q)``."""

    def _patch_table(self) -> Float[Array, "patches k"] | None:
        """Per-patch coefficients (row ``p * (n - 3) + q`` for patch ``(p, q)``) from which
        :meth:`_eval_patch_columns` evaluates a patch, or ``None`` when the kernel has no such form."""
        return None

    def _eval_patch_columns(self, columns, u, v):
        """Position at ``(u, v)`` from the columns of :meth:`_patch_table`, one value per point."""
        raise NotImplementedError

    def _kernel(self, p, q, u, v):
        """Position of patch ``(p, q)`` at ``(u, v)`` from the basis weights and the gathered mesh."""
        b1, b2 = self.shape_parameters(p, q, u, v)
        wu = _basis.uniform_basis(b1, b2, u)
        wv = _basis.uniform_basis(b1, b2, v)
        ia = p[..., None] + jnp.arange(4)
        ib = q[..., None] + jnp.arange(4)
        mesh = self.vertices[ia[..., :, None], ib[..., None, :]]  # (..., 4, 4, d)
        # Products and one sum, not an einsum: with beta(u, v) varying, the nested jvps of the
        # second partials differentiate both weight vectors, and the einsum's product-rule
        # terms became contractions of their own (5 dot products in Quu), where XLA fuses
        # products and sum into the gathering loop. Side by side, continuous surface, 2 * 10^5
        # points: Quu 5.2x and the Gaussian curvature 5.0x faster (compiled in 1.6 s instead of
        # 2.7 s, 3.6 s instead of 5.8 s), values, Qu and normals 1.35-1.5x.
        return jnp.sum(wu[..., :, None, None] * wv[..., None, :, None] * mesh, axis=(-3, -2))

    @x64
    def locate(self, tu, tv):
        """``(p, q, u, v)`` for global ``(tu, tv)``."""
        mu, mv = self.num_patches
        p = jnp.clip(jnp.floor(tu), 0, mu - 1).astype(jnp.int32)
        q = jnp.clip(jnp.floor(tv), 0, mv - 1).astype(jnp.int32)
        return p, q, tu - p, tv - q

    @x64
    def __call__(self, tu, tv, *, check: bool = True) -> Float[Array, "*b d"]:
        """``Q(tu, tv)``; ``tu``, ``tv`` broadcast together.

        Raises:
            ValueError: parameters outside the domain or not finite.
        """
        return _surface_eval(self, "partials", ((0, 0),), tu, tv, check)[0]

    evaluate = __call__

    @x64
    def partial(self, tu, tv, order_u: int = 1, order_v: int = 0, *, check: bool = True) -> Float[Array, "*b d"]:
        """``d^{order_u + order_v} Q / du^{order_u} dv^{order_v}`` at ``(tu, tv)`` (autodiff).

        Raises:
            ValueError: negative orders, parameters outside the domain.
        """
        orders = ((check_integer("order_u", order_u), check_integer("order_v", order_v)),)
        return _surface_eval(self, "partials", orders, tu, tv, check)[0]

    @x64
    def partial_at(self, p, q, u, v, order_u: int = 0, order_v: int = 0, *, check: bool = True) -> Float[Array, "*b d"]:
        """The partial derivative at explicit patch indices ``(p, q)`` and local parameters
        ``(u, v)`` in ``[0, 1]``.

        Raises:
            ValueError: patch indices out of range or not integers, ``u`` or ``v`` outside
                ``[0, 1]`` or not real numbers, shapes that do not broadcast, orders that are
                not integers ``>= 0``.
        """
        mu, mv = self.num_patches
        p, q = check_index("p", p, mu, check), check_index("q", q, mv, check)
        u, v = parameter_array("u", u), parameter_array("v", v)
        if check:
            check_domain("u", u, 1.0)
            check_domain("v", v, 1.0)
        check_broadcast(("p", "q", "u", "v"), p, q, u, v)
        p, q, u, v = jnp.broadcast_arrays(p, q, u, v)
        orders = ((check_integer("order_u", order_u), check_integer("order_v", order_v)),)
        return _partials_at(self, p, q, u, v, orders)[0]

    @x64
    def normal(self, tu, tv, *, check: bool = True) -> Float[Array, "*b 3"]:
        """Unit normal ``Qu x Qv / |Qu x Qv|``.

        Raises:
            ValueError: ``d != 3``; parameters outside the domain.
        """
        _need3(self)
        return _surface_eval(self, "normal", (), tu, tv, check)

    @x64
    def fundamental_forms(self, tu, tv, *, check: bool = True):
        """``(E, F, G, L, M, N)`` of the first and second fundamental forms."""
        _need3(self)
        return _surface_eval(self, "forms", (), tu, tv, check)

    @x64
    def gaussian_curvature(self, tu, tv, *, check: bool = True) -> Float[Array, "*b"]:
        """``K = (L N - M^2) / (E G - F^2)``."""
        _need3(self)
        return _surface_eval(self, "gaussian", (), tu, tv, check)

    @x64
    def mean_curvature(self, tu, tv, *, check: bool = True) -> Float[Array, "*b"]:
        """``H = (E N - 2 F M + G L) / (2 (E G - F^2))`` (sign follows the normal ``Qu x Qv``)."""
        _need3(self)
        return _surface_eval(self, "mean", (), tu, tv, check)


def _need3(surface: AbstractBetaSplineSurface) -> None:
    if surface.vertices.shape[-1] != 3:
        raise ValueError(f"normals and curvatures need d = 3; this surface has d = {surface.vertices.shape[-1]}")


def _surface_eval(surface: AbstractBetaSplineSurface, what: str, orders, tu, tv, check: bool):
    """:func:`_geometry` for the public methods: parameters converted, broadcast and checked.

    A function rather than a method, and one ``jax.jit`` on the surface flattened once per
    object (:func:`_geometry_flat`): equinox wraps every method looked up on a module in a
    new bound-method module and filters the module in every ``filter_jit`` call, and the
    normals and curvatures were a dozen eager operations. A normal at 10 points took
    0.46 ms per call before, about 0.03 ms now.
    """
    tu, tv = parameter_array("tu", tu), parameter_array("tv", tv)
    check_broadcast(("tu", "tv"), tu, tv)
    if check:
        mu, mv = surface.num_patches
        check_domain("tu", tu, float(mu))
        check_domain("tv", tv, float(mv))
    if what in _FROM_FORMS:
        # Two programs: the partials, shared by the forms and both curvatures, so that asking
        # for several compiles the expensive part once (about 4 s for a continuous surface;
        # compiled whole, each of the three took that), then the formulas.
        return _from_partials_jit(what, _surface_eval(surface, "partials", SECOND_ORDER, tu, tv, False))
    prepared = once_per_object(surface, _prepare)
    if prepared is None:
        return _geometry(surface, what, orders, tu, tv)
    return _geometry_flat(prepared.treedef, what, orders, prepared.leaves, tu, tv, prepared.table)


_patch_table_jit = eqx.filter_jit(lambda surface: surface._patch_table())


def _prepare(surface: AbstractBetaSplineSurface) -> Flattened:
    """The surface flattened with its ``_patch_table()``, built once per surface object: the
    table is a pass over the whole mesh, which evaluating a few points would otherwise
    repeat on every call."""
    return flattened_with_table(surface, _patch_table_jit)


def _geometry(surface: AbstractBetaSplineSurface, what: str, orders, tu, tv, table=None):
    """``what`` of ``surface`` at ``(tu, tv)``: ``"partials"`` (a tuple, one per ``(ou, ov)``
    in ``orders``) or the unit ``"normal"`` (the forms and curvatures are
    :func:`_from_partials` of the partials :data:`SECOND_ORDER`); ``table``, if given, is
    ``surface._patch_table()``."""
    tu, tv = jnp.broadcast_arrays(tu, tv)
    if what == "partials":
        return _partials(surface, tu, tv, orders, table)
    if what == "normal":
        qu, qv = _partials(surface, tu, tv, ((1, 0), (0, 1)), table)
        c = jnp.cross(qu, qv)
        return c / jnp.linalg.norm(c, axis=-1, keepdims=True)
    raise ValueError(f"unknown surface quantity {what!r}")


#: The partials ``(Qu, Qv, Quu, Quv, Qvv)`` the fundamental forms are made of.
SECOND_ORDER = ((1, 0), (0, 1), (2, 0), (1, 1), (0, 2))
_FROM_FORMS = ("forms", "gaussian", "mean")


def _from_partials(what: str, partials):
    """``"forms"`` ``(E, F, G, L, M, N)``, ``"gaussian"`` or ``"mean"`` curvature from the
    partials :data:`SECOND_ORDER` (formulas in the module docstring)."""
    qu, qv, quu, quv, qvv = partials
    c = jnp.cross(qu, qv)
    nrm = c / jnp.linalg.norm(c, axis=-1, keepdims=True)
    dot = lambda a, b: jnp.sum(a * b, axis=-1)  # noqa: E731
    e, f, g, l, m, n = dot(qu, qu), dot(qu, qv), dot(qv, qv), dot(quu, nrm), dot(quv, nrm), dot(qvv, nrm)
    if what == "forms":
        return e, f, g, l, m, n
    if what == "gaussian":
        return (l * n - m * m) / (e * g - f * f)
    return (e * n - 2 * f * m + g * l) / (2 * (e * g - f * f))


_from_partials_jit = jax.jit(_from_partials, static_argnums=0)


@functools.partial(jax.jit, static_argnums=(0, 1, 2))
def _geometry_flat(treedef, what: str, orders, leaves, tu, tv, table):
    """:func:`_geometry` of the surface ``tree_unflatten(treedef, leaves)`` with its ``table``."""
    return _geometry(jax.tree_util.tree_unflatten(treedef, leaves), what, orders, tu, tv, table)


def _mixed(f, u, v, ou, ov):
    """``d^{ou+ov} f / du^ou dv^ov`` for ``f`` pointwise in ``(u, v)``."""
    g = f
    for _ in range(ou):
        g = (lambda h: lambda x, y: jax.jvp(lambda s: h(s, y), (x,), (jnp.ones_like(x),))[1])(g)
    for _ in range(ov):
        g = (lambda h: lambda x, y: jax.jvp(lambda s: h(x, s), (y,), (jnp.ones_like(y),))[1])(g)
    return g(u, v)


def _patch_partials(surface: AbstractBetaSplineSurface, table, p, q, u, v, orders):
    """The partials ``orders`` of patch ``(p, q)`` at ``(u, v)``; ``table`` is
    ``surface._patch_table()`` (``None``: the basis-weight kernel).

    From a table, every output gathers its own coefficients from its own copy of the table
    (one barrier), as :func:`betaverify.numeric.curves._own_gathers` does for curves: XLA
    would otherwise store the gathered columns the outputs share (``16 d`` doubles per point).
    """
    if table is None:
        f = lambda x, y: surface._kernel(p, q, x, y)  # noqa: E731
        return tuple(_mixed(f, u, v, ou, ov) for ou, ov in orders)
    patch = p * surface.num_patches[1] + q
    tables = jax.lax.optimization_barrier((table,) * len(orders))

    def kernel(tab):
        columns = _gather_columns(tab.T, patch)
        return lambda x, y: surface._eval_patch_columns(columns, x, y)

    return tuple(_mixed(kernel(tab), u, v, ou, ov) for tab, (ou, ov) in zip(tables, orders))


@eqx.filter_jit
def _partials_at(surface, p, q, u, v, orders):
    return _patch_partials(surface, surface._patch_table(), p, q, u, v, orders)


@eqx.filter_jit
def _partials(surface, tu, tv, orders, table=None):
    """The partials ``orders`` at global ``(tu, tv)``; ``table``, if given, is
    ``surface._patch_table()``."""
    if table is None:
        table = surface._patch_table()
    return _patch_partials(surface, table, *surface.locate(tu, tv), orders)


class UniformBetaSplineSurface(AbstractBetaSplineSurface):
    """Uniformly-shaped Beta-spline surface (BB83 E18-E20): one ``(beta1, beta2)``.

    Args:
        vertices: ``(m, n, d)`` control mesh, ``m, n >= 4``.
        beta1: ``> 0``; beta2: with ``delta(beta1, beta2) != 0``.

    Raises:
        ValueError: bad mesh shape, NaN/inf, ``beta1 <= 0``, ``delta = 0``.
    """

    vertices: Float[Array, "m n d"]
    beta1: Float[Array, ""]
    beta2: Float[Array, ""]

    @x64
    def __init__(self, vertices, beta1=1.0, beta2=0.0):
        self.vertices = _check_mesh(vertices)
        self.beta1 = as_float("beta1", beta1, ndim=0)
        self.beta2 = as_float("beta2", beta2, ndim=0)
        check_positive("beta1", self.beta1)
        _basis.check_delta("UniformBetaSplineSurface", self.beta1, self.beta2)

    @x64
    def shape_parameters(self, p, q, u, v):
        shape = jnp.shape(u)
        return jnp.broadcast_to(self.beta1, shape), jnp.broadcast_to(self.beta2, shape)

    @x64
    def power_coefficients(self) -> Float[Array, "mu mv 4 4 d"]:
        """``P[p, q, g, h, :]`` with ``Q_{p,q}(u, v) = sum_{g,h} P[p, q, g, h] u^g v^h``, that is
        ``P[p, q, g, h] = sum_{a,b} C[a, g] C[b, h] V[p + a, q + b]`` (E19/E20) with ``C[r, g]``
        the power coefficients of the basis segments (:func:`betaverify.numeric.uniform_coefficients`)."""
        c = _basis.uniform_coefficients(self.beta1, self.beta2)
        mu, mv = self.num_patches
        wu, wv = _windows(mu), _windows(mv)
        mesh = self.vertices[wu[:, None, :, None], wv[None, :, None, :]]  # (mu, mv, a, b, d)
        # A fixed sum over (a, b), not einsum: a dot's summation order depends on how XLA
        # lowers it in context, and evaluation should round the same under any jit.
        return sum(
            c[a][:, None, None] * c[b][None, :, None] * mesh[:, :, a, b][:, :, None, None, :] for a in range(4) for b in range(4)
        )

    def _patch_table(self):
        mu, mv = self.num_patches
        return self.power_coefficients().reshape(mu * mv, -1)

    def _eval_patch_columns(self, columns, u, v):
        """Horner's rule in ``v``, then in ``u``, per coordinate (column ``(4 g + h) d + k``
        holds ``P[p, q, g, h, k]``).

        Against the basis weights contracted with the gathered 4 x 4 mesh (then an ``einsum``), side
        by side on 100 x 100 patches, 2 * 10^5 and 10^6 random points: values 7.1-7.3x,
        ``Qu`` 7.7-8.8x, ``Quu`` 9-14x, normals 5x, Gaussian curvature 3.7-3.9x faster
        (10^4 points on 9 x 9 patches: 1.6-2.9x); first calls as long or shorter, but for the
        table, built once per surface.
        """
        d = self.vertices.shape[-1]
        out = []
        for k in range(d):
            rows = [_horner([columns[(4 * g + h) * d + k] for h in range(4)], v) for g in range(4)]
            out.append(_horner(rows, u))
        return _stack(out)


class ContinuousBetaSplineSurface(AbstractBetaSplineSurface):
    """Continuously-shaped Beta-spline surface (BB83 §5.7, E28 interpolation of corner alphas).

    Args:
        vertices: ``(m, n, d)`` control mesh.
        alpha1, alpha2: ``(m - 2, n - 2)`` values at the mesh joints (patch corners);
            ``alpha1 > 0``.
        interpolant: the univariate interpolant ``H`` (default E26).

    Raises:
        ValueError: bad shapes, NaN/inf, ``alpha1 <= 0``, ``delta = 0`` at a corner or
            ``beta1(u, v) <= 0`` / ``delta`` vanishing inside a patch (checked on a
            33 x 33 grid per patch).
    """

    vertices: Float[Array, "m n d"]
    alpha1: Float[Array, "m-2 n-2"]
    alpha2: Float[Array, "m-2 n-2"]
    interpolant: _basis.Interpolant

    @x64
    def __init__(self, vertices, alpha1, alpha2, *, interpolant: _basis.Interpolant | None = None):
        self.vertices = _check_mesh(vertices)
        m, n = self.vertices.shape[:2]
        a1 = as_float("alpha1", alpha1)
        a2 = as_float("alpha2", alpha2)
        for name, a in (("alpha1", a1), ("alpha2", a2)):
            if a.shape != (m - 2, n - 2):
                raise ValueError(f"{name} must have shape (m - 2, n - 2) = {(m - 2, n - 2)} (one per mesh joint); got {tuple(a.shape)}")
        self.alpha1, self.alpha2 = a1, a2
        self.interpolant = _basis.E26 if interpolant is None else interpolant
        check_positive("alpha1", a1)
        _basis.check_delta("ContinuousBetaSplineSurface corner", a1, a2)
        if is_concrete((a1, a2)):
            beta1_not_positive, delta_vanishes = _patch_grid_violations(self.interpolant, a1, a2)
            if beta1_not_positive:
                raise ValueError("beta1(u, v) must stay > 0 inside every patch")
            if delta_vanishes:
                raise ValueError("delta(beta1(u, v), beta2(u, v)) must not vanish inside a patch")

    @x64
    def shape_parameters(self, p, q, u, v):
        def interp(a):
            return _corner_blend(self.interpolant, (a[p, q], a[p + 1, q], a[p, q + 1], a[p + 1, q + 1]), u, v)

        return interp(self.alpha1), interp(self.alpha2)


def _corner_blend(h: _basis.Interpolant, corners, u, v):
    """``H(H(a00, a10; u), H(a01, a11; u); v)`` of the corner values ``(a00, a10, a01, a11)``
    of a patch (E28 for the E26 interpolant); any arrays that broadcast together."""
    a00, a10, a01, a11 = corners
    return h(h(a00, a10, u), h(a01, a11, u), v)


#: Points per patch side of the grid on which construction checks beta1 and delta.
PATCH_GRID = 33


def _patch_grid_betas(h: _basis.Interpolant, alpha1, alpha2) -> tuple[np.ndarray, np.ndarray]:
    """``beta1, beta2`` of :meth:`ContinuousBetaSplineSurface.shape_parameters` at ``(p, q, g[i], g[j])``
    on the grid ``g`` of :data:`PATCH_GRID` points of ``[0, 1]``, shape ``(mu, mv, i, j)``, for
    concrete alphas: in NumPy, the corner values broadcast against the grid."""
    g = np.linspace(0.0, 1.0, PATCH_GRID)

    def grid(a):
        a = np.asarray(a)[..., None, None]
        return _corner_blend(h, (a[:-1, :-1], a[1:, :-1], a[:-1, 1:], a[1:, 1:]), g[:, None], g[None, :])

    return grid(alpha1), grid(alpha2)


def _patch_grid_violations(h: _basis.Interpolant, alpha1, alpha2) -> tuple[bool, bool]:
    """``(beta1 <= 0 somewhere, delta vanishing or changing sign within a patch)`` on the grid
    of :func:`_patch_grid_betas`.

    Made with per-point gathers from a 4-D index grid in eager JAX, the check took 21 s for a
    surface of 100 x 100 patches (10^7 grid points), and 2.5 s for each new small mesh shape
    (every eager operation compiled for it).
    """
    b1, b2 = _patch_grid_betas(h, alpha1, alpha2)
    d = np.asarray(_basis.delta(b1, b2))
    return bool((b1 <= 0).any()), bool((np.abs(d) <= 1e-12).any() or (np.sign(d) != np.sign(d[..., :1, :1])).any())
