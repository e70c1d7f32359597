"""A lineax solver for banded normal equations, with an optional diagonal tail.

Fitting a Beta-spline gives a Jacobian ``J`` whose columns, in *station order*
(joint ``j``'s alphas next to vertex ``V_j``), couple only within a window: a
sample on segment ``s`` depends on joints ``s, s + 1`` and vertices
``V_s .. V_{s+3}``. So ``N = J^T J (+ lambda I)`` is banded with half-bandwidth
``b`` (the widest window minus one), independent of the problem size.

Band recovery by colouring. Columns ``j`` and ``j'`` with ``|j - j'| > 2b``
never meet in a row of ``N`` inside the band, so with ``K = 2b + 1`` colours
``c(j) = j mod K`` and ``E_c = sum_{c(j) = c} e_j``,

    N_{ij} = (N E_{c(j)})_i        for |i - j| <= b,

i.e. ``K`` matrix-vector products (one ``jvp`` plus one ``vjp`` each, linear in
samples) give the whole band. It is read as a block-tridiagonal matrix with
``b x b`` blocks and factorised by a block Cholesky (block Thomas) recursion in
``lax.scan``:

    C_0 C_0^T = N_00,   M_k = N_{k,k-1} C_{k-1}^{-T},   C_k C_k^T = N_kk - M_k M_k^T,

``O(size * b^2)`` work, then forward and back substitution, also by scans.

Diagonal tail. When the sample parameters ``t_k`` are unknowns too, they are
appended after the banded part: ``N = [[A, B], [B^T, D]]`` with ``D`` diagonal
(each ``t_k`` moves only its own sample's residuals). They are eliminated by the
Schur complement ``S = A - B D^{-1} B^T``, which is banded with the same ``b``
(``B D^{-1} B^T`` couples only columns of one segment's window). ``S E_c`` is
``A E_c - B (D^{-1} (B^T E_c))``: two products per colour, plus one for ``D``.

Use it as ``lineax.Normal(BandedCholesky(size, bandwidth, tail))`` for a tall
(least-squares) operator such as the Levenberg-Marquardt system
``[J; sqrt(lambda) I]``; ``Normal`` supplies ``N = A^T A`` and ``A^T b``.
Squaring the condition number is the usual price of normal equations (as in
Ceres' sparse normal Cholesky); in float64 with damping it is harmless here.
"""

from __future__ import annotations

from typing import Any

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
from jax.scipy.linalg import solve_triangular

__all__ = ["BandedCholesky", "band_blocks", "block_cholesky", "block_solve", "recover_band"]


def recover_band(matvec, size: int, bandwidth: int, tail: int = 0):
    """The band of the (Schur-complemented) normal matrix from ``2b + 1`` colour products.

    Args:
        matvec: ``v -> N v`` on vectors of length ``size + tail``.
        size, bandwidth, tail: the banded part, its half-bandwidth ``b``, the diagonal tail.

    Returns:
        ``(P, d)``: ``P[c]`` is ``S E_c`` (``S = N`` when ``tail == 0``), shape ``(K, size)``,
        and ``d`` the tail's diagonal (``None`` when ``tail == 0``).
    """
    k = 2 * bandwidth + 1
    colours = (jnp.arange(size)[None, :] % k == jnp.arange(k)[:, None]).astype(jnp.float64)
    if tail == 0:
        return jax.vmap(matvec)(colours), None
    zeros_t = jnp.zeros((k, tail))
    full = jax.vmap(matvec)(jnp.concatenate([colours, zeros_t], axis=1))
    d = matvec(jnp.concatenate([jnp.zeros(size), jnp.ones(tail)]))[size:]
    # A zero d_k means column k of J is zero (d_k is its squared norm over the rows), so B's
    # column k is zero too and so is its share of B D^{-1} B^T: a padding sample's t_k.
    w = full[:, size:] / jnp.where(d > 0, d, 1.0)
    back = jax.vmap(matvec)(jnp.concatenate([jnp.zeros((k, size)), w], axis=1))
    return full[:, :size] - back[:, :size], d


def band_blocks(p, size: int, bandwidth: int):
    """Diagonal and sub-diagonal ``b x b`` blocks of the banded matrix whose colour products are ``p``.

    Rows beyond ``size`` (padding to a whole number of blocks) get the identity.
    """
    bs = max(bandwidth, 1)
    k = 2 * bandwidth + 1
    nb = -(-size // bs)
    padded = nb * bs
    p = jnp.pad(p, ((0, 0), (0, padded - size)))
    rows = jnp.arange(nb)[:, None, None] * bs + jnp.arange(bs)[None, :, None]  # (nb, bs, 1)
    cols = jnp.arange(nb)[:, None, None] * bs + jnp.arange(bs)[None, None, :]  # (nb, 1, bs)
    diag = p[cols % k, rows]
    inside = (rows < size) & (cols < size)
    diag = jnp.where(inside, diag, jnp.where(rows == cols, 1.0, 0.0))
    sub_rows = rows[1:]
    sub_cols = cols[:-1]
    sub = p[sub_cols % k, sub_rows]
    ok = (sub_rows - sub_cols <= bandwidth) & (sub_rows < size) & (sub_cols < size)
    sub = jnp.where(ok, sub, 0.0)
    return diag, sub


def block_cholesky(diag, sub):
    """``C_k`` (lower) and ``M_k`` of the block-tridiagonal Cholesky factor (see the module docstring)."""
    c0 = jnp.linalg.cholesky(diag[0])

    def step(c_prev, blocks):
        n_kk, n_k_km1 = blocks
        m = solve_triangular(c_prev, n_k_km1.T, lower=True).T  # N_{k,k-1} C_{k-1}^{-T}
        c = jnp.linalg.cholesky(n_kk - m @ m.T)
        return c, (c, m)

    _, (cs, ms) = jax.lax.scan(step, c0, (diag[1:], sub))
    return jnp.concatenate([c0[None], cs]), ms


def block_solve(cs, ms, rhs, size: int):
    """Solve ``L L^T x = rhs`` with the factor of :func:`block_cholesky`."""
    nb, bs, _ = cs.shape
    r = jnp.pad(rhs, (0, nb * bs - size)).reshape(nb, bs)
    z0 = solve_triangular(cs[0], r[0], lower=True)

    def forward(z_prev, blocks):
        c, m, rk = blocks
        z = solve_triangular(c, rk - m @ z_prev, lower=True)
        return z, z

    _, zs = jax.lax.scan(forward, z0, (cs[1:], ms, r[1:]))
    z = jnp.concatenate([z0[None], zs])
    x_last = solve_triangular(cs[-1], z[-1], lower=True, trans="T")
    # x_k = C_k^{-T} (z_k - M_{k+1}^T x_{k+1}), from the last block back.

    def backward(x_next, blocks):
        c, m_next, zk = blocks
        x = solve_triangular(c, zk - m_next.T @ x_next, lower=True, trans="T")
        return x, x

    _, xs = jax.lax.scan(backward, x_last, (cs[:-1], ms, z[:-1]), reverse=True)
    return jnp.concatenate([xs, x_last[None]]).reshape(-1)[:size]


class BandedCholesky(lx.AbstractLinearSolver):
    """Solve a symmetric positive definite system that is banded, plus a diagonal tail.

    Attributes:
        size: length of the banded part (the shape unknowns, in station order).
        bandwidth: its half-bandwidth ``b``.
        tail: length of the trailing block that is diagonal (unknown ``t_k``), or 0.

    The operator must act on flat float64 vectors of length ``size + tail``.
    A non-finite factor (a singular system) is reported as ``RESULTS.singular``.
    """

    size: int = eqx.field(static=True)
    bandwidth: int = eqx.field(static=True)
    tail: int = eqx.field(static=True, default=0)

    def init(self, operator, options: dict[str, Any]):
        del options
        p, d = recover_band(operator.mv, self.size, self.bandwidth, self.tail)
        cs, ms = block_cholesky(*band_blocks(p, self.size, self.bandwidth))
        return cs, ms, d, (operator if self.tail else None)

    def compute(self, state, vector, options: dict[str, Any]):
        del options
        cs, ms, d, operator = state
        if self.tail == 0:
            x = block_solve(cs, ms, vector, self.size)
        else:
            vs, vt = vector[: self.size], vector[self.size :]
            zeros_s = jnp.zeros(self.size)
            coupled = operator.mv(jnp.concatenate([zeros_s, vt / d]))[: self.size]  # B D^{-1} v_t
            xs = block_solve(cs, ms, vs - coupled, self.size)
            bt = operator.mv(jnp.concatenate([xs, jnp.zeros(self.tail)]))[self.size :]  # B^T x_s
            x = jnp.concatenate([xs, (vt - bt) / d])
        ok = jnp.all(jnp.isfinite(x))
        x = jnp.where(ok, x, 0.0)
        return x, lx.RESULTS.where(ok, lx.RESULTS.successful, lx.RESULTS.singular), {}

    def transpose(self, state, options: dict[str, Any]):
        return state, options  # symmetric

    def conj(self, state, options: dict[str, Any]):
        return state, options  # real

    def assume_full_rank(self) -> bool:
        return True
