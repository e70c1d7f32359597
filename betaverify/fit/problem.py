"""The least-squares problem of one fit: unknowns, their layout, residuals and Jacobian.

Unknowns are one flat float64 vector in *station order*: station ``j`` holds joint
``j``'s ``z`` values followed by vertex ``V_j`` (when fitted), then the ``t_k`` (when
they are unknown). Positivity is a reparametrisation: ``a1 = exp(z1)``, ``a2 =
softplus(z2)``.

Open curves have ``n`` vertices, ``n - 3`` segments and ``n - 2`` joints; segment ``s``
uses joints ``s, s + 1`` and ``V_s .. V_{s+3}``, so ``J^T J`` is banded.

Closed curves (BB83 §5.5) have ``n`` distinct cyclic vertices, ``n`` segments and ``n``
joints; segment ``s`` uses joints ``s, s + 1 (mod n)`` and ``V_s .. V_{s+3} (mod n)``
(the vertex list ``V_0 .. V_{n-1}, V_0, V_1, V_2`` of
:func:`betaverify.numeric.closed_curve`), so the seam is a joint like any other. The
wrap-around couples the first and the last stations, which would make ``J^T J``
cyclically banded; the stations are therefore stored interleaved, ``0, n - 1, 1,
n - 2, 2, ...``, which turns every cyclic window of ``w`` consecutive stations into a
window of at most ``2 w`` consecutive positions: a plain band of about twice the
width, which :class:`~betaverify.fit.banded.BandedCholesky` factorises as it is.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..numeric import basis as _basis
from ..numeric.end_conditions import shaped_curve

__all__ = ["Data", "Problem", "positions", "softplus_inverse", "cost", "DENSE_LIMIT"]

#: Uniform mode (not banded): above this many unknowns the normal equations are solved matrix-free.
DENSE_LIMIT = 400
#: Up to this many unknowns the sample rows' Jacobian is formed densely for the solver's
#: products (:func:`positions`); beyond it, where most of a row is zeros, they stay sparse.
DENSE_JACOBIAN_COLUMNS = 64


class Data(NamedTuple):
    """The arrays of one solve (a pytree: changing them does not recompile).

    Attributes:
        vertices: ``(n, d)`` the given vertices; when vertices are fitted, the starting
            polygon that :attr:`sqrt_anchor` pulls them towards.
        samples: ``(N, d)``.
        segment, u: ``(N,)`` segment and local parameter of each sample (used while
            ``t`` is not an unknown).
        sqrt_w: ``(N,)`` square roots of the sample weights.
        sqrt_smooth: ``()`` square root of the smoothness weight ``lambda``.
        free: ``(N,)`` 1 where ``t_k`` is a free unknown, 0 to pin it at ``t_anchor`` (the
            alternation rounds pin every ``t_k``; the padding of a size bucket is always
            pinned, see :func:`betaverify.fit.core.sample_bucket`).
        t_anchor: ``(N,)`` or ``(0,)`` the pinned parameters.
        at_bound: ``(joints,)`` 0/1: tensions fixed at ``a2 = 0``.
        sqrt_anchor: ``()`` square root of the vertex anchor weight ``rho``.
        end_weight: ``()`` weight ``c`` of the rows ``c sqrt(w_k) (t_k - clip(t_k))`` that hold
            an open curve's unknown ``t_k`` inside ``[0, n - 3]`` (0 for none).
    """

    vertices: jax.Array
    samples: jax.Array
    segment: jax.Array
    u: jax.Array
    sqrt_w: jax.Array
    sqrt_smooth: jax.Array
    free: jax.Array
    t_anchor: jax.Array
    at_bound: jax.Array
    sqrt_anchor: jax.Array
    end_weight: jax.Array


def softplus_inverse(a: float) -> float:
    """``z`` with ``softplus(z) = a`` (``a > 0``)."""
    return float(np.log(np.expm1(a))) if a < 30 else float(a)


def interleaved(n: int) -> np.ndarray:
    """Position of each cyclic station ``0 .. n-1`` in the order ``0, n-1, 1, n-2, ...``."""
    order = np.empty(n, dtype=int)
    order[0::2] = np.arange((n + 1) // 2)
    order[1::2] = n - 1 - np.arange(n // 2)
    position = np.empty(n, dtype=int)
    position[order] = np.arange(n)
    return position


class Problem(eqx.Module):
    """The residual function of one fit, closed over its static choices (see the module docstring)."""

    mode: str = eqx.field(static=True)
    fit_vertices: bool = eqx.field(static=True)
    n: int = eqx.field(static=True)
    d: int = eqx.field(static=True)
    num_t: int = eqx.field(static=True, default=0)
    closed: bool = eqx.field(static=True, default=False)

    @property
    def joints(self) -> int:
        return self.n if self.closed else self.n - 2

    @property
    def num_segments(self) -> int:
        return self.n if self.closed else self.n - 3

    @property
    def per_joint(self) -> int:
        return {"continuous": 2, "beta2": 1, "uniform": 0}[self.mode]

    @property
    def num_shape(self) -> int:
        vertices = self.n * self.d if self.fit_vertices else 0
        if self.mode == "uniform":
            return 2 + vertices
        return self.joints * self.per_joint + vertices

    @property
    def banded(self) -> bool:
        return self.mode != "uniform"

    def layout(self) -> dict[str, np.ndarray]:
        """Indices of ``z1`` (joints), ``z2`` (joints) and ``V`` (``n x d``) in the flat vector."""
        n, d, j = self.n, self.d, self.joints
        vd = d if self.fit_vertices else 0
        if self.mode == "uniform":
            return {"z1": np.array(0), "z2": np.array(1), "v": 2 + np.arange(n * vd).reshape(n, vd)}
        p = self.per_joint
        stride = p + vd
        if self.closed:
            start = interleaved(n) * stride  # every station holds a joint and a vertex
            out = {"z2": start + (p - 1), "v": start[:, None] + p + np.arange(vd)}
            if self.mode == "continuous":
                out["z1"] = start
            return out
        start = np.concatenate([np.arange(j) * stride, j * stride + np.arange(2) * vd])
        out = {"z2": np.arange(j) * stride + (p - 1), "v": start[:, None] + np.where(np.arange(n) < j, p, 0)[:, None] + np.arange(vd)}
        if self.mode == "continuous":
            out["z1"] = np.arange(j) * stride
        return out

    def tension_index(self) -> np.ndarray:
        """Indices of the tensions' ``z2`` in the flat vector, one per joint (one in ``uniform`` mode)."""
        return np.atleast_1d(self.layout()["z2"])

    def window(self, segment):
        """``(..., 4)`` indices of the vertices ``V_s .. V_{s+3}`` of each segment (cyclic when closed)."""
        xp = np if isinstance(segment, np.ndarray) else jnp  # NumPy for the static layout, traced in a solve
        w = segment[..., None] + xp.arange(4)
        return w % self.n if self.closed else w

    def next_joint(self, segment):
        """The joint at the end of each segment (joint 0 again after the last segment when closed)."""
        return (segment + 1) % self.n if self.closed else segment + 1

    def bandwidth(self) -> int:
        """Widest column window of a segment's residuals (and of the smoothness rows), minus one."""
        lay = self.layout()
        width = 0
        for s in range(self.num_segments):
            e = (s + 1) % self.n if self.closed else s + 1
            cols = [lay["z2"][s], lay["z2"][e]]
            if "z1" in lay:
                cols += [lay["z1"][s], lay["z1"][e]]
            cols += list(lay["v"][self.window(np.array(s))].ravel())
            width = max(width, max(cols) - min(cols))
        return int(max(width, 1))

    def pack(self, z1, z2, vertices) -> np.ndarray:
        y = np.zeros(self.num_shape)
        lay = self.layout()
        if "z1" in lay:
            y[lay["z1"]] = z1
        y[lay["z2"]] = z2
        if self.fit_vertices:
            y[lay["v"]] = vertices
        return y

    def alphas(self, y):
        lay = self.layout()
        a2 = jax.nn.softplus(y[lay["z2"]])
        if self.mode == "beta2":
            return jnp.ones_like(a2), a2
        return jnp.exp(y[lay["z1"]]), a2

    def kinds(self) -> np.ndarray:
        """Per shape unknown: 1 for a ``z1`` (``a1 = exp(z1)``), 2 for a ``z2`` (``a2 =
        softplus(z2)``), 0 for a vertex coordinate."""
        lay = self.layout()
        kind = np.zeros(self.num_shape, dtype=int)
        if "z1" in lay:
            kind[lay["z1"]] = 1
        kind[lay["z2"]] = 2
        return kind

    def natural_values(self, y):
        """The shape unknowns in the natural parameters: ``a1 = exp(z1)``, ``a2 = softplus(z2)``,
        vertices as they are (elementwise by :meth:`kinds`: a scatter is slow under ``vmap``)."""
        z, kind = y[: self.num_shape], self.kinds()
        # each function sees only its own unknowns: a vertex coordinate past 709 overflows exp
        return jnp.where(kind == 1, jnp.exp(jnp.where(kind == 1, z, 0.0)), jnp.where(kind == 2, jax.nn.softplus(z), z))

    def natural_scale(self, y):
        """``d(natural)/d(z)`` per shape unknown: ``a1`` for ``exp``, ``sigmoid(z2)`` for softplus, 1 for vertices."""
        z, kind = y[: self.num_shape], self.kinds()
        return jnp.where(kind == 1, jnp.exp(jnp.where(kind == 1, z, 0.0)), jnp.where(kind == 2, jax.nn.sigmoid(z), 1.0))

    def vertices_of(self, y, vertices):
        """The control vertices: fitted (from ``y``) or as given."""
        return y[self.layout()["v"]] if self.fit_vertices else vertices

    def curve(self, y, vertices):
        """The fitted curve as a :mod:`betaverify.numeric` object (used for foot points and plots)."""
        a1, a2 = self.alphas(y)
        return shaped_curve(self.vertices_of(y, vertices), a1, a2, closed=self.closed, uniform=self.mode == "uniform")

    def locate(self, t):
        """Segment and local parameter of global parameters ``t`` (traced or NumPy).

        Open: ``t`` in ``[0, n - 3]``, the last segment owns its end, and a ``t`` outside
        evaluates the end segment's polynomial beyond ``[0, 1]`` (see :meth:`local`).
        Closed: ``t`` is read modulo ``n``.
        """
        xp = np if isinstance(t, np.ndarray) else jnp
        whole = xp.floor(t)
        if self.closed:
            return xp.mod(whole, self.n).astype(xp.int32), t - whole
        segment = xp.clip(whole, 0, self.n - 4)
        return segment.astype(xp.int32), t - segment

    def local(self, y, data: Data, with_jacobian: bool):
        """Sample positions ``Q_{s_k}(u_k)`` and, optionally, their local Jacobians.

        Sample ``k`` on segment ``s`` depends on at most ``L`` unknowns: the ``z``
        values of joints ``s, s + 1`` (or the two global ``z`` in uniform mode),
        ``V_s .. V_{s+3}`` when fitted, and ``t_k`` when unknown. Returns ``q``
        ``(N, d)`` and, with ``with_jacobian``, ``G`` ``(N, d, L)`` and the
        unknowns' indices ``(N, L)`` in the flat vector, so ``dq_k = G_k dy[idx_k]``.
        ``data.free`` (0 or 1) multiplies the ``t_k`` columns: 0 freezes ``t`` for the
        alternation rounds without compiling a second solver.
        The weights of ``V_{s+r}`` are the E17 basis at ``beta(u)`` (E26 Hermite
        interpolation of the joint values), from :mod:`betaverify.numeric.basis`.
        """
        lay = self.layout()
        segment, u = data.segment, data.u
        count = segment.shape[0]
        if self.num_t:
            # Joint solve: t is an unknown. The end segments' polynomials are evaluated
            # beyond [0, 1] rather than clipping t, which would zero dQ/dt there.
            segment, u = self.locate(y[self.num_shape :])
            segment = jax.lax.stop_gradient(segment)
        v = self.vertices_of(y, data.vertices)
        window = self.window(segment)
        vw = v[window]  # (N, 4, d)
        if self.mode == "uniform":
            shape_idx = jnp.broadcast_to(jnp.array([0, 1]), (count, 2))
        elif self.mode == "continuous":
            z1, z2 = jnp.asarray(lay["z1"]), jnp.asarray(lay["z2"])
            end = self.next_joint(segment)
            shape_idx = jnp.stack([z1[segment], z1[end], z2[segment], z2[end]], axis=-1)
        else:
            z2 = jnp.asarray(lay["z2"])
            shape_idx = jnp.stack([z2[segment], z2[self.next_joint(segment)]], axis=-1)
        # exp and softplus per joint, then gathered per sample: the transcendentals cost more
        # than the rest of a sample's basis, and a joint serves many samples.
        natural, scale = self.natural_values(y), self.natural_scale(y)
        aloc, ascale = natural[shape_idx], scale[shape_idx]
        mode = self.mode

        def betas(aloc, u):
            if mode == "uniform":
                return aloc[:, 0], aloc[:, 1]
            if mode == "continuous":
                return _basis.E26(aloc[:, 0], aloc[:, 1], u), _basis.E26(aloc[:, 2], aloc[:, 3], u)
            return jnp.ones_like(u), _basis.E26(aloc[:, 0], aloc[:, 1], u)

        b1, b2 = betas(aloc, u)
        w = _basis.uniform_basis(b1, b2, u)
        q = _weighted(w, vw)
        if not with_jacobian:
            return q
        la = aloc.shape[1]
        tz = jnp.broadcast_to(jnp.eye(la)[:, None, :], (la, count, la))
        tu = jnp.zeros((la, count))
        if self.num_t:
            tz = jnp.concatenate([tz, jnp.zeros((1, count, la))])
            tu = jnp.concatenate([tu, jnp.ones((1, count))])
        # The chain rule through beta(u): dw = dw/dbeta1 dbeta1 + dw/dbeta2 dbeta2 (+ dw/du du),
        # so the basis, the costly part, is differentiated along 2 or 3 directions (not one per
        # unknown) and the cheap E26 betas along all of them.
        db1, db2 = jax.vmap(lambda a, b: jax.jvp(betas, (aloc, u), (a, b))[1])(tz, tu)  # (L', N) each
        along = [("beta1", 0), ("beta2", 1)] if mode != "beta2" else [("beta2", 1)]
        if self.num_t:
            along.append(("u", 2))
        partial = {}
        for name, k in along:
            tangent = [jnp.zeros_like(u)] * 3
            tangent[k] = jnp.ones_like(u)
            partial[name] = jax.jvp(lambda x1, x2, uu: _basis.uniform_basis(x1, x2, uu), (b1, b2, u), tuple(tangent))[1]
        # Then dq = sum_r dw_r V_r along each of those directions, and only these (N, d) columns
        # are combined with the betas' derivatives: forming dw for every unknown first made XLA
        # recompute the basis derivatives inside one fusion per (unknown, weight) pair.
        chain = {"beta1": db1, "beta2": db2, "u": tu}
        g = sum(_weighted(p, vw)[..., None] * chain[name].T[:, None, :] for name, p in partial.items())  # (N, d, L')
        idx = [shape_idx]
        blocks = [g[..., :la] * ascale[:, None, :]]  # d(natural)/dz, the chain rule's last factor
        if self.fit_vertices:
            d = self.d
            eye = jnp.eye(d)
            blocks.append((w[:, None, :, None] * eye[None, :, None, :]).reshape(count, d, 4 * d))
            idx.append(jnp.asarray(lay["v"])[window].reshape(count, 4 * d))
        if self.num_t:
            blocks.append(data.free[:, None, None] * g[..., la:])
            idx.append(self.num_shape + jnp.arange(count)[:, None])
        return q, jnp.concatenate(blocks, axis=-1), jnp.concatenate(idx, axis=-1)

    def effective(self, y, data: Data):
        """``y`` with the ``z2`` of tensions fixed at their bound replaced by ``-inf``
        (``softplus(-inf) = 0`` with derivative 0)."""
        z2 = jnp.asarray(self.tension_index())
        return y.at[z2].set(jnp.where(data.at_bound > 0, -jnp.inf, y[z2]))

    def differences(self, a):
        """Neighbouring joint differences ``a_{j+1} - a_j`` (with the seam's ``a_0 - a_{n-1}`` when closed)."""
        return jnp.diff(jnp.concatenate([a, a[:1]])) if self.closed else jnp.diff(a)

    def residuals(self, y, data: Data):
        """``[sqrt(w_k) (Q(t_k) - P_k)]_k``, then ``sqrt(lambda)`` times the alpha
        differences, then (vertices fitted) ``sqrt(rho) (V_j - V_j^0)``, then (unknown
        ``t``) the pins ``(1 - free) (t_k - anchor_k)`` and, on an open curve, the end rows
        ``c sqrt(w_k) (t_k - clip(t_k, 0, n - 3))``, then the pins ``at_bound_j z2_j``.

        The end rows vanish inside the domain; outside it they hold an end sample near the
        curve's end. Without them the joint solve leaves end samples on the end segments'
        polynomial continued beyond the curve (where the fit looks better than the curve
        that is returned); with a hard clip instead, ``dQ/dt`` would vanish there and the
        sample would freeze at the end.

        With ``free = 0`` the pins hold ``t`` at ``t_anchor`` exactly (their Jacobian is
        the identity, the samples' ``t`` columns are zero, so the step in ``t`` is 0):
        the same compiled solver serves the alternation rounds and the joint solve.
        ``at_bound`` (0/1 per joint) fixes those tensions at 0 (:meth:`effective`);
        their unused ``z2`` are pinned at 0 so ``J^T J`` stays nonsingular, and the same
        compiled solver serves every active set. The vertex rows are the anchor of
        :mod:`betaverify.fit.core` ("Vertices").
        """
        x = self.effective(y, data)
        q = positions(self, x, data)
        pieces = [(data.sqrt_w[:, None] * (q - data.samples)).reshape(-1)]
        if self.mode != "uniform":
            a1, a2 = self.alphas(x)
            pieces.append(data.sqrt_smooth * self.differences(a2))
            if self.mode == "continuous":
                pieces.append(data.sqrt_smooth * self.differences(a1))
        if self.fit_vertices:
            pieces.append(data.sqrt_anchor * (y[self.layout()["v"]] - data.vertices).reshape(-1))
        if self.num_t:
            t = y[self.num_shape :]
            pieces.append((1.0 - data.free) * (t - data.t_anchor))
            if not self.closed:
                pieces.append(data.end_weight * data.sqrt_w * (t - jnp.clip(t, 0.0, float(self.num_segments))))
        pieces.append(data.at_bound * y[jnp.asarray(self.tension_index())])
        return jnp.concatenate(pieces)

    def linear_solver(self):
        """The lineax solver of the Gauss-Newton systems (module docstring); imported here, at
        trace time, so that a fit whose programs come from the store never imports lineax."""
        import lineax as lx

        from .banded import BandedCholesky

        if self.banded:
            return lx.Normal(BandedCholesky(self.num_shape, self.bandwidth(), self.num_t))
        if self.num_shape + self.num_t <= DENSE_LIMIT:
            return lx.QR()
        return lx.NormalCG(rtol=1e-12, atol=1e-14, max_steps=4000)


def cost(problem: Problem, y, data: Data):
    """``C = |r|^2 / 2``."""
    r = problem.residuals(y, data)
    return 0.5 * jnp.sum(r * r)


def _weighted(w, vw):
    """``sum_r w[:, r] vw[:, r, :]``: the four weighted vertices of each sample's window.

    An unrolled sum rather than ``einsum``, which XLA on the CPU lowers to a dot with a batch
    dimension of one per sample: on 3840 samples alone 1.3 ms against 0.1 ms, though inside
    the local Jacobian, where XLA fuses differently, it saved about a tenth."""
    return sum(w[:, r, None] * vw[:, r, :] for r in range(vw.shape[1]))


@functools.partial(jax.custom_jvp, nondiff_argnums=(0,))
def positions(problem: Problem, y, data: Data):
    """``Q_{s_k}(u_k)`` with a hand-assembled sparse JVP.

    The JVP is ``dq_k = G_k dy[idx_k]`` from :meth:`Problem.local`: the heavy
    basis code is traced once per residual evaluation (plus one vmapped ``jvp``
    over the ``L`` local directions), and every Jacobian-vector product that
    optimistix and lineax take afterwards (and its transpose) is a gather, a
    multiply and a scatter-add, or, up to :data:`DENSE_JACOBIAN_COLUMNS` unknowns,
    a small dot with the rows scattered once into a dense array. Only ``y`` is
    differentiated; the data get no tangent.
    """
    return problem.local(y, data, with_jacobian=False)


@positions.defjvp
def _positions_jvp(problem, primals, tangents):
    y, data = primals
    dy = tangents[0]
    q, g, idx = problem.local(y, data, with_jacobian=True)
    if y.shape[0] <= DENSE_JACOBIAN_COLUMNS:
        # The sample rows of J scattered into a dense (N, size, d) array once: every product
        # the solver takes afterwards (the band's colour probes, the transposes) is a small dot
        # instead of a gather, a multiply and a scatter-add each.
        rows = jnp.arange(g.shape[0])[:, None]
        dense = jnp.zeros((g.shape[0], y.shape[0], g.shape[1]), g.dtype).at[rows, idx].add(jnp.swapaxes(g, 1, 2))
        return q, jnp.einsum("npd,p->nd", dense, dy)
    dy_local = dy[idx]
    return q, sum(g[..., l] * dy_local[:, l, None] for l in range(g.shape[-1]))
