"""Numeric basis segments and shape interpolants, generated from the exact forms.

Nothing here is typed in from the papers. The uniformly-shaped basis segments
come from :func:`betaverify.symbolic.beta_spline_basis` (the exact solution of
BB83 E16): each ``b_r(u) = sum_g c_{r,g}(beta1, beta2) u^g`` is split into
numerator polynomials ``N_{r,g}(beta1, beta2)`` over one common denominator
``delta(beta1, beta2)`` and turned into JAX code with ``sympy.lambdify``. The
shape interpolants come from :func:`betaverify.symbolic.continuous.quintic_hermite`
(BB83 E26) or :func:`~betaverify.symbolic.continuous.hermite_interpolant`, as
exact coefficient vectors in ``u``.

Basis weights are always ordered ``b_{-2}, b_{-1}, b_0, b_1``: the weights of
``V_s, V_{s+1}, V_{s+2}, V_{s+3}`` on segment ``s``.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Float

from ._util import check_domain, check_finite, check_positive, check_real_dtype, is_concrete

if TYPE_CHECKING:
    import sympy

__all__ = [
    "Interpolant",
    "delta",
    "naive_basis_coefficients",
    "uniform_basis",
    "uniform_coefficients",
]

# The exact forms are derived on first use, not at import: a process that only calls
# programs traced earlier (betaverify fit with its program store) never needs SymPy,
# which costs a third of a second to import and as much again to derive E26.


@lru_cache(maxsize=None)
def _symbols() -> tuple[sympy.Symbol, sympy.Symbol, sympy.Symbol]:
    """``(u, beta1, beta2)``, the symbols of the exact forms."""
    import sympy

    return sympy.symbols("u beta1 beta2")


def _lambdify_batched(symbols, exprs):
    """A JAX function of ``symbols`` returning ``exprs`` stacked on a last axis.

    Constant entries are broadcast against the inputs, so the result has shape
    ``broadcast(inputs) + (len(exprs),)``.
    """
    import sympy

    fn = sympy.lambdify(symbols, list(exprs), modules="jax", cse=True)

    # Jitted: called eagerly (checks of concrete betas), its dozen operations each compiled
    # for every new shape, about 0.4 s per shape; traced inside a caller's jit it is inlined.
    @jax.jit
    def evaluate(*args):
        args = [jnp.asarray(a) for a in args]
        shape = jnp.broadcast_shapes(*(a.shape for a in args))
        dtype = jnp.result_type(*args, jnp.float64)
        out = [jnp.broadcast_to(jnp.asarray(v, dtype=dtype), shape) for v in fn(*args)]
        return jnp.stack(out, axis=-1)

    return evaluate


@lru_cache(maxsize=None)
def _uniform_exact() -> tuple[sympy.Expr, tuple[tuple[sympy.Expr, ...], ...]]:
    """``(delta, N)``: ``b_r(u) = sum_g N[r][g] u^g / delta`` exactly (r in SEGMENTS order)."""
    import sympy

    from ..symbolic import SEGMENTS, beta_spline_basis

    _u, _b1, _b2 = _symbols()
    basis = beta_spline_basis()
    coeffs = [[sympy.cancel(sympy.Poly(basis[r], _u).coeff_monomial(_u**g)) for g in range(4)] for r in SEGMENTS]
    denominators = [sympy.fraction(c)[1] for row in coeffs for c in row]
    common = sympy.Integer(1)
    for d in denominators:
        common = sympy.lcm(common, d)
    common = sympy.factor(common)
    numerators = tuple(tuple(sympy.expand(sympy.cancel(c * common)) for c in row) for row in coeffs)
    for row in numerators:
        for n in row:
            if not n.is_polynomial(_b1, _b2):
                raise AssertionError("uniform basis numerators must be polynomials in beta1, beta2")
    return common, numerators


@lru_cache(maxsize=None)
def _uniform_functions():
    common, numerators = _uniform_exact()
    flat = [n for row in numerators for n in row]
    _, b1, b2 = _symbols()
    return _lambdify_batched((b1, b2), [common]), _lambdify_batched((b1, b2), flat)


def delta_expr() -> sympy.Expr:
    """The exact common denominator ``delta(beta1, beta2)`` of the basis segments."""
    return _uniform_exact()[0]


def delta(beta1: Float[Array, "*b"], beta2: Float[Array, "*b"]) -> Float[Array, "*b"]:
    """``delta(beta1, beta2)``, the common denominator of BB83 E17 (derived, not typed).

    Raises:
        ValueError: for concrete betas that are not real numbers.
    """
    if is_concrete((beta1, beta2)):
        check_real_dtype("beta1", np.asarray(beta1).dtype)
        check_real_dtype("beta2", np.asarray(beta2).dtype)
    return _uniform_functions()[0](beta1, beta2)[..., 0]


def delta_rule() -> str:
    return f"delta(beta1, beta2) = {delta_expr()} must not vanish"


def check_delta(name: str, beta1, beta2) -> None:
    """``delta(beta1, beta2) != 0`` (relative to the betas' size) for concrete values.

    Raises:
        ValueError: naming ``name``, the rule and the first offending betas.
    """
    if is_concrete((beta1, beta2)):
        d = np.asarray(delta(beta1, beta2))
        scale = 1.0 + np.abs(np.asarray(beta2)) + np.abs(np.asarray(beta1)) ** 3
        bad = np.abs(d) <= 1e-12 * scale
        if np.any(bad):
            where = tuple(int(i) for i in np.argwhere(np.atleast_1d(bad))[0]) if d.ndim else ()
            b1 = np.asarray(beta1)[where] if np.ndim(beta1) else np.asarray(beta1)
            b2 = np.asarray(beta2)[where] if np.ndim(beta2) else np.asarray(beta2)
            raise ValueError(
                f"{name}: {delta_rule()}; it is {d[where] if d.ndim else d} at beta1={b1}, beta2={b2}"
                + (f" (index {where})" if where else "")
            )


def check_shape_parameters(beta1, beta2) -> None:
    """For concrete values: real and finite betas, ``beta1 > 0`` and ``delta != 0``, the
    rules under which the basis of E17 exists (traced values are checked where the curve
    holding them is built).

    Raises:
        ValueError: naming the value and the rule.
    """
    if not is_concrete((beta1, beta2)):
        return
    for name, value in (("beta1", beta1), ("beta2", beta2)):
        check_real_dtype(name, np.asarray(value).dtype)
        check_finite(name, value)
    check_positive("beta1", np.asarray(beta1))
    check_delta("the basis", beta1, beta2)


def uniform_coefficients(
    beta1: Float[Array, "*b"], beta2: Float[Array, "*b"]
) -> Float[Array, "*b 4 4"]:
    """Power-basis coefficients ``C[..., r, g]`` with ``b_r(u) = sum_g C[r, g] u^g``.

    Rows are ``r = -2, -1, 0, 1``; ``C = N(beta1, beta2) / delta(beta1, beta2)``.

    Raises:
        ValueError: for concrete betas breaking :func:`check_shape_parameters`.
    """
    check_shape_parameters(beta1, beta2)
    den = delta(beta1, beta2)
    num = _uniform_functions()[1](beta1, beta2)
    return (num / den[..., None]).reshape(num.shape[:-1] + (4, 4))


def uniform_basis(
    beta1: Float[Array, "*b"], beta2: Float[Array, "*b"], u: Float[Array, "*b"]
) -> Float[Array, "*b 4"]:
    """Basis weights ``(b_{-2}(u), b_{-1}(u), b_0(u), b_1(u))`` for shape parameters that
    may vary pointwise (continuously-shaped curves substitute ``beta(u)`` here).

    Each weight is evaluated by Horner's rule in ``u`` on the numerators, then
    divided once by ``delta``.

    Raises:
        ValueError: for concrete values, betas breaking :func:`check_shape_parameters` or
            ``u`` outside ``[0, 1]``.
    """
    check_shape_parameters(beta1, beta2)
    if is_concrete(u):
        check_real_dtype("u", np.asarray(u).dtype)
        check_domain("u", np.asarray(u), 1.0)
    beta1, beta2, u = jnp.broadcast_arrays(beta1, beta2, u)
    num = _uniform_functions()[1](beta1, beta2)
    inv = 1.0 / delta(beta1, beta2)
    out = []
    for r in range(4):
        n0, n1, n2, n3 = (num[..., 4 * r + g] for g in range(4))
        out.append(((n3 * u + n2) * u + n1) * u + n0)
    return jnp.stack(out, axis=-1) * inv[..., None]


# ----------------------------------------------------------------------------- naive (BB83 §6)


@lru_cache(maxsize=None)
def _naive_system():
    """The P6 system for five joints with their own ``(alpha1, alpha2)``, as a JAX
    function of the ten alphas returning ``(A, rhs)`` (16 x 16, 16)."""
    import sympy

    from ..symbolic import SEGMENTS, JointRule, basis_system

    a1 = sympy.symbols("a1_0:5")
    a2 = sympy.symbols("a2_0:5")
    system = basis_system([JointRule(a1[k], a2[k]) for k in range(5)])
    unknowns = list(system.unknowns)
    if unknowns != [(r, g) for r in SEGMENTS for g in range(4)]:
        raise AssertionError("unexpected unknown order in basis_system")
    a, rhs = system.matrix()
    symbols = (*a1, *a2)
    return _lambdify_batched(symbols, list(a)), _lambdify_batched(symbols, list(rhs))


def naive_basis_coefficients(
    alpha1: Float[Array, "*b 5"], alpha2: Float[Array, "*b 5"]
) -> Float[Array, "*b 4 4"]:
    """Coefficients ``C[..., r, g]`` of one basis function of the naive scheme (BB83 §6).

    The basis function whose five joints carry ``(alpha1[k], alpha2[k])``, left to
    right (``k = 2`` is its peak), solves the 16 x 16 system of program P6 (BB83
    E34 with the normalisation E36) built by
    :func:`betaverify.symbolic.basis_system`; here it is solved numerically with
    ``jnp.linalg.solve``, batched over leading axes.

    Raises:
        ValueError: alphas whose last axis is not the five joints, or (concrete) not real.
    """
    for name, alphas in (("alpha1", alpha1), ("alpha2", alpha2)):
        shape = np.shape(alphas)
        if not shape or shape[-1] != 5:
            raise ValueError(f"{name} must have the five joints of one basis function on its last axis; got shape {shape}")
        if is_concrete(alphas):
            check_real_dtype(name, np.asarray(alphas).dtype)
    a_fn, rhs_fn = _naive_system()
    args = [alpha1[..., k] for k in range(5)] + [alpha2[..., k] for k in range(5)]
    a = a_fn(*args)
    rhs = rhs_fn(*args)
    a = a.reshape(a.shape[:-1] + (16, 16))
    sol = jnp.linalg.solve(a, rhs[..., None])[..., 0]
    return sol.reshape(sol.shape[:-1] + (4, 4))


# ----------------------------------------------------------------------------- interpolants


class Interpolant(eqx.Module):
    """A shape interpolant ``H(a, b; u) = sum_g (wa_g a + wb_g b + w1_g) u^g`` on ``[0, 1]``.

    Made from exact end conditions, never typed in. ``Interpolant.quintic_hermite()``
    is BB83 E26 (value ``a`` at 0, ``b`` at 1, first and second derivatives zero at
    both ends). ``Interpolant.hermite(order, d1, d2)`` matches derivatives up to
    ``order`` with the *constant* end derivatives ``d1``, ``d2`` (the family program
    P5 uses to show that C2 shape functions alone do not give G2).

    Attributes:
        wa, wb, w1: exact coefficients (as floats) of ``a``, ``b`` and ``1`` per power of ``u``.
        name: readable description.
    """

    wa: tuple[float, ...] = eqx.field(static=True)
    wb: tuple[float, ...] = eqx.field(static=True)
    w1: tuple[float, ...] = eqx.field(static=True)
    name: str = eqx.field(static=True, default="interpolant")

    @classmethod
    def from_expr(cls, expr: sympy.Expr, a: sympy.Symbol, b: sympy.Symbol, name: str = "interpolant") -> Interpolant:
        """From an exact polynomial in ``u`` that is affine in the end values ``a``, ``b``.

        Raises:
            ValueError: if ``expr`` is not a polynomial in ``u`` affine in ``a``, ``b``.
        """
        import sympy

        _u = _symbols()[0]
        poly = sympy.Poly(sympy.expand(expr), _u, a, b)
        wa, wb, w1 = [], [], []
        degree = sympy.Poly(expr, _u).degree()
        for (gu, ga, gb), c in poly.terms():
            if ga + gb > 1 or not c.is_number:
                raise ValueError(f"interpolant {expr} must be affine in the end values {a}, {b}")
        for g in range(degree + 1):
            wa.append(float(poly.coeff_monomial(_u**g * a)))
            wb.append(float(poly.coeff_monomial(_u**g * b)))
            w1.append(float(poly.coeff_monomial(_u**g)))
        return cls(tuple(wa), tuple(wb), tuple(w1), name)

    @classmethod
    def quintic_hermite(cls) -> Interpolant:
        """BB83 E26, from :func:`betaverify.symbolic.continuous.quintic_hermite`."""
        import sympy

        from ..symbolic.continuous import quintic_hermite

        a, b = sympy.symbols("a b")
        return cls.from_expr(quintic_hermite(a, b), a, b, name="quintic Hermite (E26)")

    @classmethod
    def hermite(cls, order: int = 2, d1: float = 0, d2: float = 0) -> Interpolant:
        """Hermite interpolant of degree ``2 order + 1`` with end derivatives ``d1`` (and
        ``d2`` if ``order = 2``) at *both* ends.

        Raises:
            ValueError: ``order`` not in 0, 1, 2; non-finite derivatives.
        """
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0 (linear), 1 (cubic) or 2 (quintic); got {order}")
        if not (np.isfinite(d1) and np.isfinite(d2)):
            raise ValueError(f"end derivatives must be finite; got d1={d1}, d2={d2}")
        import sympy

        from ..symbolic.continuous import hermite_interpolant

        a, b = sympy.symbols("a b")
        dv = [None, sympy.nsimplify(d1), sympy.nsimplify(d2)]
        conditions = [(0, 0, a), (0, 1, b)]
        for k in range(1, order + 1):
            conditions += [(k, 0, dv[k]), (k, 1, dv[k])]
        name = ["linear", "cubic Hermite", "quintic Hermite"][order] + f" (d1={d1}, d2={d2})"
        return cls.from_expr(hermite_interpolant(conditions, _symbols()[0]), a, b, name=name)

    def __call__(self, a: Float[Array, "*b"], b: Float[Array, "*b"], u: Float[Array, "*b"]) -> Float[Array, "*b"]:
        """``H(a, b; u)`` by Horner's rule in ``u``."""
        out = self.wa[-1] * a + self.wb[-1] * b + self.w1[-1]
        for g in range(len(self.wa) - 2, -1, -1):
            out = out * u + (self.wa[g] * a + self.wb[g] * b + self.w1[g])
        return out

    def blend(self, u: Float[Array, "*b"]) -> tuple[Float[Array, "*b"], Float[Array, "*b"], Float[Array, "*b"]]:
        """``(pa, pb, p1)`` with ``H(a, b; u) = pa a + pb b + p1`` (E28 uses ``pb = s``)."""

        def horner(w):
            out = jnp.zeros_like(u) + w[-1]
            for g in range(len(w) - 2, -1, -1):
                out = out * u + w[g]
            return out

        return horner(self.wa), horner(self.wb), horner(self.w1)


@lru_cache(maxsize=None)
def _e26() -> Interpolant:
    return Interpolant.quintic_hermite()


def __getattr__(name: str):
    # ``E26``, the quintic Hermite interpolant of BB83, made on first use (see ``_symbols``).
    if name == "E26":
        return _e26()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
