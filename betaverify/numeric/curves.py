"""Beta-spline curves in JAX (float64): uniformly-shaped (BB83 §4), continuously-shaped
(BB83 §5) and the naive per-joint scheme (BB83 §6).

Conventions (DESIGN.md): ``n`` control vertices ``V_0 .. V_{n-1}`` (shape ``(n, d)``,
``d >= 1``; ``d = 1`` is a functional spline ``y(t)``), ``n - 3`` segments and ``n - 2`` joints. Segment ``s`` is

    Q_s(u) = V_s b_{-2}(u) + V_{s+1} b_{-1}(u) + V_{s+2} b_0(u) + V_{s+3} b_1(u)   (E9/E10)

for ``u`` in ``[0, 1]``; it runs from joint ``s`` to joint ``s + 1``. A global
parameter ``t`` in ``[0, n - 3]`` selects segment ``floor(t)`` (the last segment owns
``t = n - 3``) with local ``u = t - floor(t)``, so derivatives in ``t`` and ``u`` agree.

Derivatives of any order are taken by forward-mode autodiff along ``u``
(nested ``jax.jvp``); no derivative formula of a curve is written out (the one custom
rule, :func:`_quotient`, is the quotient rule arranged so that XLA need not store
``1 / delta``).

Evaluation at ``t`` (``__call__``, ``derivatives``) gathers per-segment coefficients
(:meth:`AbstractBetaSpline._segment_table`): power coefficients for uniformly-shaped and
naive curves, and for a continuously-shaped curve with an interpolant
``H(a, b; u) = a + (b - a) sigma(u)`` (E26) the coefficients of ``Q_s`` as a polynomial in
``(u, sigma)`` over ``delta`` as a polynomial in ``sigma``
(:meth:`ContinuousBetaSpline.sigma_polynomials`), built once per curve object. Each
output array is one XLA loop over the points, which XLA:CPU splits over the cores. Sorted
``t`` (ascending or descending) is detected and evaluated in blocks of :data:`RUN_BLOCK`
points (another divisor of the number of points if it is no multiple of that,
:func:`_run_block`; wider for very many points, :func:`_widened_block`) that share one segment's
coefficients, a loop XLA vectorises (:func:`_eval_runs`); other ``t`` of that size costs
one extra reduction over ``t``. Results agree with the
exact twins to rounding either way. ``out=`` reuses (donates) the buffers of earlier
results, which for large outputs saves the operating system's zeroing of fresh memory in
every call.

Geometry (BB83 E11, E12):

    T = Q' / |Q'|,      K = (Q' x Q'') x Q' / |Q'|^4 = (|Q'|^2 Q'' - (Q'.Q'') Q') / |Q'|^4,

the second form being the same vector in any dimension ``d``; ``kappa = |K|`` and,
for ``d = 3``, torsion ``tau = (Q' x Q'') . Q''' / |Q' x Q''|^2``.

See :mod:`betaverify.numeric._util` for the float64 policy.
"""

from __future__ import annotations

import abc
import functools
from functools import lru_cache

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jaxtyping import Array, Bool, Float, Int

from . import basis as _basis
from ._util import (
    Flattened,
    as_float,
    check_broadcast,
    check_domain,
    check_index,
    check_integer,
    check_geometric,
    check_positive,
    check_vertices,
    flattened_with_table,
    is_concrete,
    once_per_object,
    parameter_array,
    x64,
)

__all__ = [
    "AbstractBetaSpline",
    "ContinuousBetaSpline",
    "NaiveBetaSpline",
    "UniformBetaSpline",
    "taylor",
]


def taylor(f, u: Float[Array, "*b"], order: int) -> list[Array]:
    """``[f(u), f'(u), ..., f^(order)(u)]`` for a function acting pointwise on ``u``.

    Each derivative is one more ``jax.jvp`` with unit tangent; because ``f`` maps
    each entry of ``u`` to its own output, the tangent is the derivative at every
    point at once. Under ``jit`` the shared lower-order work is deduplicated.
    """
    if order < 0:
        raise ValueError(f"derivative order must be >= 0; got {order}")
    fs = [f]
    for _ in range(order):
        prev = fs[-1]
        fs.append(lambda x, prev=prev: jax.jvp(prev, (x,), (jnp.ones_like(x),))[1])
    if order == 0:
        return [f(u)]
    # One jvp chain yields the top two orders together; lower ones are CSE'd by XLA.
    return [g(u) for g in fs]


class AbstractBetaSpline(eqx.Module):
    """Common interface: evaluation, autodiff derivatives, geometry, arc length.

    Subclasses provide :meth:`basis` (weights of ``V_s .. V_{s+3}``), the segment
    kernel and :meth:`joint_shape` (the ``beta1, beta2`` each joint's G2 rule uses).
    """

    vertices: eqx.AbstractVar[Float[Array, "n d"]]
    closed: eqx.AbstractVar[bool]

    # -- structure
    @property
    def num_segments(self) -> int:
        """``n - 3``."""
        return self.vertices.shape[0] - 3

    @property
    def num_joints(self) -> int:
        """``n - 2``."""
        return self.vertices.shape[0] - 2

    @property
    def dim(self) -> int:
        return self.vertices.shape[1]

    @abc.abstractmethod
    def basis(self, segment: Int[Array, "*b"], u: Float[Array, "*b"]) -> Float[Array, "*b 4"]:
        """Weights ``(b_{-2}, b_{-1}, b_0, b_1)`` of ``V_s .. V_{s+3}`` on segment ``s`` at ``u``."""

    @abc.abstractmethod
    def joint_shape(self) -> tuple[Float[Array, " j"], Float[Array, " j"]]:
        """``(beta1, beta2)`` at each of the ``n - 2`` joints."""

    @abc.abstractmethod
    def _extended(self, vertices, n_start: int, n_end: int) -> AbstractBetaSpline:
        """Same kind of curve on new vertices with ``n_start``/``n_end`` joints added at the
        ends, their shape parameters replicated from the end joints (BB83 §5.5)."""

    def _kernel(self, segment, u):
        """Position of segment ``segment`` at ``u`` (pointwise in ``u``)."""
        table = self._segment_table()
        if table is not None:
            return _gathered_kernel(self, table, segment)(u)
        w = self.basis(segment, u)
        idx = segment[..., None] + jnp.arange(4)
        v = self.vertices[idx]
        return jnp.sum(w[..., None] * v, axis=-2)

    def _segment_table(self) -> Float[Array, "s k"] | None:
        """Per-segment coefficients from which :meth:`_eval_columns` evaluates a segment,
        or ``None`` when the kernel has no such form."""
        return None

    def _eval_columns(self, columns, u):
        """Position at ``u`` from the ``k`` columns of :meth:`_segment_table`, each one value
        per point (or per block of points, broadcasting against ``u``)."""
        raise NotImplementedError

    # -- locating
    @x64
    def locate(self, t: Float[Array, "*b"]) -> tuple[Int[Array, "*b"], Float[Array, "*b"]]:
        """``(segment, u)`` with ``segment = floor(t)`` clipped to ``[0, n - 4]``, ``u = t - segment``."""
        seg = jnp.clip(jnp.floor(t), 0, self.num_segments - 1).astype(jnp.int32)
        return seg, t - seg

    def _check_su(self, segment, u, check: bool):
        segment = check_index("segment", segment, self.num_segments, check)
        u = parameter_array("u", u)
        check_broadcast(("segment", "u"), segment, u)
        if check:
            check_domain("u", u, 1.0)
        return segment, u

    # -- evaluation
    @x64
    def __call__(self, t: Float[Array, "*b"], *, check: bool = True, out: Float[Array, "*b d"] | None = None) -> Float[Array, "*b d"]:
        """``Q(t)``.

        Args:
            t: global parameters in ``[0, n - 3]``, any shape.
            check: validate ``t`` eagerly (skipped for traced ``t``).
            out: a JAX array of shape ``t.shape + (d,)`` (say the result of the previous
                call) whose buffer the result is written into. It is *donated*: the array
                is deleted, and the returned array lives in its memory. For repeated
                evaluations of many points this saves allocating (and, for large outputs,
                the operating system zeroing) a fresh buffer per call. Ignored under
                ``jit``, where buffers belong to the enclosing computation.

        Returns:
            Points, shape ``t.shape + (d,)``.

        Raises:
            ValueError: ``t`` not real numbers, outside ``[0, n - 3]`` or not finite; ``out`` not a live
                float64 JAX array of the output's shape.
        """
        return _evaluate(self, t, 0, check, None if out is None else (out,))[0]

    evaluate = __call__

    @x64
    def derivatives(
        self, t: Float[Array, "*b"], order: int, *, check: bool = True, out: tuple[Float[Array, "*b d"], ...] | None = None
    ) -> tuple[Float[Array, "*b d"], ...]:
        """``(Q(t), Q'(t), ..., Q^(order)(t))`` in one pass (autodiff along ``u``).

        ``out``, if given, is a tuple of ``order + 1`` distinct arrays donated as in
        :meth:`__call__`.

        Raises:
            ValueError: ``t`` not real numbers or outside the domain, ``order`` not an integer
                ``>= 0``, bad ``out``.
        """
        return _evaluate(self, t, check_integer("derivative order", order), check, out)

    @x64
    def derivative(self, t: Float[Array, "*b"], order: int = 1, *, check: bool = True) -> Float[Array, "*b d"]:
        """``Q^(order)(t)`` (one-sided from the right at joints, from the left at ``t = n - 3``)."""
        return self.derivatives(t, order, check=check)[order]

    @x64
    def derivatives_at(
        self, segment: Int[Array, "*b"], u: Float[Array, "*b"], order: int, *, check: bool = True
    ) -> tuple[Float[Array, "*b d"], ...]:
        """``(Q_s(u), ..., Q_s^(order)(u))`` at explicit ``(segment, u)`` pairs.

        Raises:
            ValueError: segment out of range, ``u`` outside ``[0, 1]``.
        """
        segment, u = self._check_su(segment, u, check)
        return _eval_su(self, segment, u, check_integer("derivative order", order))

    @x64
    def evaluate_segments(self, segment: Int[Array, "*b"], u: Float[Array, "*b"], *, check: bool = True) -> Float[Array, "*b d"]:
        """``Q_s(u)`` at explicit ``(segment, u)`` pairs."""
        return self.derivatives_at(segment, u, 0, check=check)[0]

    # -- geometry
    @x64
    def unit_tangent(self, t: Float[Array, "*b"], *, check: bool = True) -> Float[Array, "*b d"]:
        """``T = Q' / |Q'|`` (E11).

        Raises:
            ValueError: for a 1-D (functional) spline.
        """
        check_geometric("the unit tangent", self.dim)
        return _tangent(self.derivatives(t, 1, check=check)[1])

    @x64
    def curvature_vector(self, t: Float[Array, "*b"], *, check: bool = True) -> Float[Array, "*b d"]:
        """``K = (Q' x Q'') x Q' / |Q'|^4`` (E12), computed in any dimension ``d >= 2``.

        Where ``Q'(t) = 0`` (a cusp: e.g. beta1 -> 0, or coincident vertices) the curvature is
        undefined and the result is NaN there, without an error; test ``jnp.isnan`` if the
        curve may have one.

        Raises:
            ValueError: for a 1-D (functional) spline.
        """
        check_geometric("the curvature", self.dim)
        _, d1, d2 = self.derivatives(t, 2, check=check)
        return _curvature_vector(d1, d2)

    @x64
    def curvature(self, t: Float[Array, "*b"], *, check: bool = True) -> Float[Array, "*b"]:
        """``kappa = |K|`` (NaN at a cusp, where ``Q' = 0``: see :meth:`curvature_vector`)."""
        return jnp.linalg.norm(self.curvature_vector(t, check=check), axis=-1)

    @x64
    def torsion(self, t: Float[Array, "*b"], *, check: bool = True) -> Float[Array, "*b"]:
        """``tau = (Q' x Q'') . Q''' / |Q' x Q''|^2`` for ``d = 3``.

        Raises:
            ValueError: if ``d != 3``.
        """
        if self.dim != 3:
            raise ValueError(f"torsion needs d = 3; this curve has d = {self.dim}")
        _, d1, d2, d3 = self.derivatives(t, 3, check=check)
        c = jnp.cross(d1, d2)
        return jnp.sum(c * d3, axis=-1) / jnp.sum(c * c, axis=-1)

    @x64
    def arc_length(self, t0: float = 0.0, t1: float | None = None, *, order: int = 16) -> Float[Array, ""]:
        """``int_{t0}^{t1} |Q'(t)| dt`` by ``order``-point Gauss-Legendre on every segment piece.

        Raises:
            ValueError: ``t0``, ``t1`` outside the domain or ``t0 > t1``; ``order < 1``.
        """
        upper = float(self.num_segments)
        t0 = parameter_array("t0", t0)
        t1 = parameter_array("t1", upper if t1 is None else t1)
        check_domain("t0", t0, upper)
        check_domain("t1", t1, upper)
        if is_concrete((t0, t1)) and float(t0) > float(t1):
            raise ValueError(f"arc_length needs t0 <= t1; got t0={float(t0)}, t1={float(t1)}")
        check_integer("quadrature order", order, 1)
        x, w = np.polynomial.legendre.leggauss(order)
        return _arc_length(self, t0, t1, jnp.asarray(x), jnp.asarray(w))


def _evaluate(curve: AbstractBetaSpline, t, order: int, check: bool, out):
    """``(Q(t), .., Q^(order)(t))`` for the public methods: ``t`` checked, ``out`` donated.

    A function rather than a method: equinox wraps every method looked up on a module in a
    new bound-method module, which was a third of the time of a call on 10 points.
    """
    t = parameter_array("t", t)
    if check:
        check_domain("t", t, float(curve.num_segments))
    prepared = _prepared(curve)
    if prepared is None:
        return _eval_t(curve, t, order)
    if out is None or not is_concrete((t, out)):
        return _eval_flat(prepared.treedef, order, prepared.leaves, t, prepared.table)
    _check_out(out, t.shape + (curve.dim,), order)
    return _eval_flat_into(prepared.treedef, order, prepared.leaves, t, prepared.table, tuple(out))


def _tangent(d1):
    return d1 / jnp.linalg.norm(d1, axis=-1, keepdims=True)


def _curvature_vector(d1, d2):
    s2 = jnp.sum(d1 * d1, axis=-1, keepdims=True)
    return (s2 * d2 - jnp.sum(d1 * d2, axis=-1, keepdims=True) * d1) / (s2 * s2)


#: Points per block of the blocked evaluation, or ``None`` for one block. Evaluation
#: keeps no per-point temporaries but the segment index (each output loop recomputes
#: what it needs), so blocking only costs: XLA:CPU splits each loop fusion over both
#: cores, but not the in-place update that ``lax.map`` writes every block with
#: (measured in ``experiments/bench_eval.py``).
CHUNK: int | None = None


def _blocked(fn, arrays, chunk: int | None):
    """Apply pointwise ``fn`` to flat ``arrays`` block by block (``lax.map``), padding the
    tail block with the first entry; returns ``fn``'s tuple of outputs, unpadded."""
    n = arrays[0].shape[0]
    if chunk is None or n <= chunk:
        return fn(*arrays)
    blocks = -(-n // chunk)
    pad = blocks * chunk - n
    padded = [jnp.concatenate([a, jnp.broadcast_to(a[:1], (pad,) + a.shape[1:])]) if pad else a for a in arrays]
    out = jax.lax.map(lambda xs: fn(*xs), tuple(a.reshape((blocks, chunk) + a.shape[1:]) for a in padded))
    return tuple(o.reshape((blocks * chunk,) + o.shape[2:])[:n] for o in out)


def _one_fusion(outs):
    """``outs`` computed by one XLA loop fusion and split afterwards.

    As separate outputs, every value and derivative would be its own fusion, and XLA
    would materialise the gathered per-segment columns they share (hundreds of bytes per
    point); stacked behind a barrier they are recomputed in each output loop instead,
    and the split costs one copy of the outputs.
    """
    if len(outs) == 1:
        return tuple(outs)
    both = jax.lax.optimization_barrier(jnp.stack(outs))
    return tuple(both[i] for i in range(len(outs)))


def _own_gathers(curve: AbstractBetaSpline, table, segment, u, order: int) -> tuple[Array, ...]:
    """``taylor`` of ``curve._eval_columns`` at ``u`` with the coefficients of ``segment``
    gathered from ``table`` per point, each output from its own gathers.

    The gathers of different outputs read copies of ``table`` that XLA cannot tell apart
    (one barrier), so it does not materialise the gathered columns they would share
    (hundreds of bytes per point) and each output is one loop writing its array. Against
    :func:`_one_fusion` (all outputs stacked, then split: a temporary of all the outputs and
    a copy of them), side by side in one process with results bit-identical, random ``t``,
    values + Q': 0.90-1.25x at 10^6 points in four trials (median 1.15x), 1.10-1.36x at
    10^7 in three, where the temporaries shrink from 306 MiB to 39 MiB; values + Q' + Q''
    1.27x at 10^6; values alone 1.01-1.04x, sorted ``t`` (blocks) 0.90-1.17x. Below
    :data:`OWN_GATHERS_FROM` points it was slower (values + Q' 0.80-0.90x at 10^4 to
    2 * 10^5 points, 1.15-1.18x at 3 * 10^5 and 5 * 10^5).
    """
    tables = jax.lax.optimization_barrier((table,) * (order + 1))
    return tuple(taylor(_gathered_kernel(curve, tab, segment), u, k)[k] for k, tab in enumerate(tables))


def _gathered_kernel(curve: AbstractBetaSpline, table, segment):
    """``u -> Q_s(u)`` with ``s = segment``, the coefficients gathered from ``table`` per point."""
    columns = _gather_columns(table.T, segment)
    return lambda x: curve._eval_columns(columns, x)


#: Pointwise evaluation of at least this many points takes each output from its own
#: gathers (:func:`_own_gathers`), of fewer all outputs from one loop (:func:`_one_fusion`).
OWN_GATHERS_FROM = 2**18


def _pointwise_taylor(curve: AbstractBetaSpline, table, segment, u, order: int) -> tuple[Array, ...]:
    """``(Q_s(u), .., Q_s^(order)(u))`` with ``s = segment``, every point gathering its own
    segment's coefficients; ``table`` is ``curve._segment_table()`` (``None``: the curve's
    general kernel)."""
    if table is None:
        return _one_fusion(taylor(lambda x: curve._kernel(segment, x), u, order))
    if np.prod(np.broadcast_shapes(segment.shape, u.shape)) >= OWN_GATHERS_FROM:
        return _own_gathers(curve, table, segment, u, order)
    return _one_fusion(taylor(_gathered_kernel(curve, table, segment), u, order))


#: Points per block of the run path (see :func:`_eval_runs`).
RUN_BLOCK = 64

#: The run path is tried when there are at least this many blocks per segment, so that
#: re-evaluating up to one block per segment costs little.
RUN_MIN_BLOCKS_PER_SEGMENT = 8


@eqx.filter_jit
def _eval_t(
    curve: AbstractBetaSpline,
    t,
    order: int,
    chunk: int | None = CHUNK,
    block: int = RUN_BLOCK,
    min_blocks: int = RUN_MIN_BLOCKS_PER_SEGMENT,
    table=None,
):
    """``(Q(t), .., Q^(order)(t))``; ``table``, if given, is ``curve._segment_table()``."""
    shape = t.shape
    flat = t.reshape(-1)

    if table is None:
        table = curve._segment_table()

    def fn(tt):
        # The table given or built above, also inside the branches of _eval_runs, where
        # XLA would otherwise build it again.
        return _pointwise_taylor(curve, table, *curve.locate(tt), order)

    if table is not None and flat.shape[0] >= min_blocks * block * curve.num_segments:
        block = _run_block(flat.shape[0], block, curve.num_segments, min_blocks)
        out = _eval_runs(curve, table, flat, order, _widened_block(flat.shape[0], block, curve.num_segments), fn)
    else:
        out = _blocked(fn, (flat,), chunk)
    return tuple(o.reshape(shape + o.shape[1:]) for o in out)


def _run_block(n: int, block: int, segments: int, min_blocks: int) -> int:
    """``block``, or when ``n`` is no whole number of such blocks, a divisor of ``n`` between
    ``3/4`` and twice ``block`` that leaves at least ``min_blocks`` blocks per segment:
    preferably a multiple of 4 (the vector width), then the nearest to ``block``. ``block``
    if there is none.

    With whole blocks no point is left for :func:`_eval_runs` to join to the blocks'
    outputs, a copy of every output. Side by side with blocks of 64 and the last points
    joined, values + Q' sorted: 10^6 + 1 points in blocks of 101 1.2x faster with freed
    memory reused (1.8x under glibc's defaults, where the copy's output is new pages too),
    10^6 + 40 in blocks of 92 1.3x. Per point, blocks of 80, 92 and 100 ran at 0.94-1.01
    times the speed of blocks of 64, odd ones (63, 99, 101) at 0.76-0.87 (their vector loop
    ends in scalar iterations).
    """
    if n % block == 0:
        return block
    fits = [b for b in range(-(-3 * block // 4), 2 * block + 1) if n % b == 0 and n // b >= min_blocks * segments]
    return min(fits, key=lambda b: (b % 4 != 0, abs(b - block)), default=block)


#: The sorted path doubles its block while at least this many blocks per segment remain.
RUN_WIDEN_BLOCKS_PER_SEGMENT = 64


def _widened_block(n: int, block: int, segments: int) -> int:
    """``block`` doubled while ``n`` stays a whole number of blocks and the blocks per
    segment stay at least :data:`RUN_WIDEN_BLOCKS_PER_SEGMENT`.

    The sorted path stores one row of coefficients per block (``36 / block`` doubles per
    point for a continuous curve), written and read once per call: at 10^7 points and 64
    per block a 45 MB temporary beside 160 MB of values. Wider blocks re-evaluate more
    points per mixed block (about one per segment), hence the floor on blocks per segment.
    """
    while n % (2 * block) == 0 and n // (2 * block) >= RUN_WIDEN_BLOCKS_PER_SEGMENT * segments:
        block *= 2
    return block


def _eval_runs(curve: AbstractBetaSpline, table, t, order: int, block: int, pointwise):
    """Evaluation of sorted ``t`` (ascending or descending), with the results of
    ``pointwise`` up to rounding for any ``t``.

    The first ``m = block * (n // block)`` points are cut into blocks of ``block``. Block
    ``b`` is evaluated with the row of ``table`` for the segment ``first[b]`` of its
    smallest ``t`` broadcast over the block: no per-point gather, so XLA vectorises the
    loop. The blocks whose largest ``t`` lies on another segment ``last[b]`` (about one per
    segment boundary for sorted ``t``) are evaluated again and scattered back:

    - when every block spans at most two segments and no two mixed blocks start on the
      same segment (true for sorted ``t`` unless segments hold fewer points than a block),
      with both rows, ``first`` and ``last``, broadcast in the same way and each point
      evaluated once with the coefficients of its segment (a select per coefficient;
      evaluating both rows and selecting the result cost values + Q' up to 11% more);
    - otherwise by ``pointwise``, which gathers every coefficient per point (that fix-up
      cost about as much as all the other blocks together).

    Everything goes through ``pointwise`` when the segments ``first`` are not monotone over
    the blocks, or when more blocks than segments are mixed. One ``lax.switch`` picks the
    case, after one reduction over ``t``. In the block cases the last ``n - m`` points go
    through ``pointwise`` and are joined to the blocks' outputs, a copy of every output; in
    the pointwise case all ``n`` points do, with nothing to join. Needs ``n >= block``
    (:func:`_eval_t` takes this path only with several blocks per segment).
    """
    n = t.shape[0]
    nb = n // block
    m = nb * block
    ns = curve.num_segments
    # Blocks of the first m points, not of t padded to a multiple of the block: the output
    # of a padded grid must be sliced, a copy of every output that cost more than the
    # kernel (1e6 + 1 points ran at a third of the speed of 1e6). Nor one loop over all n
    # points reading each point's row by its block i // block, which writes the outputs with
    # no join: side by side, sorted values + Q', it ran at 0.32-0.33x at 1e6 points, 0.37-0.40x
    # at 1e6 + 1 and 0.49-0.53x at 1e6 + 3 (the rows are then read per point, not per block).
    # Only t itself crosses into the branches below; a block view made out here was copied
    # to be passed in.
    lo, hi = jax.lax.reduce(
        (t[:m].reshape(nb, block),) * 2,
        (jnp.inf, -jnp.inf),
        lambda a, b: (jnp.minimum(a[0], b[0]), jnp.maximum(a[1], b[1])),
        (1,),
    )
    # segment(t) is monotone in t, so a block lies on one segment iff its smallest and
    # largest t do. One reduction over t; reading every block-th point instead was
    # recomputed by each consumer, and those strided reads cost more at 1e7 points.
    first = curve.locate(lo)[0]
    last = curve.locate(hi)[0]
    mixed = last != first
    # The mixed block starting on segment s, for each s; a scatter, where listing the
    # mixed blocks in order (jnp.nonzero) is a cumulative sum of a dozen small kernels.
    index = jnp.arange(nb, dtype=first.dtype)
    slots = jnp.full(ns, nb, first.dtype).at[jnp.where(mixed, first, ns)].set(index, mode="drop")
    step = first - jnp.concatenate([first[:1], first[:-1]])
    # All the conditions in one variadic reduction (one small kernel; as separate
    # reductions XLA:CPU ran some fifteen).
    rising, falling, two_segments, own_slot, count = jax.lax.reduce(
        (step >= 0, step <= 0, last - first <= 1, ~mixed | (slots[first] == index), mixed.astype(first.dtype)),
        (True, True, True, True, jnp.zeros((), first.dtype)),
        lambda a, b: (a[0] & b[0], a[1] & b[1], a[2] & b[2], a[3] & b[3], a[4] + b[4]),
        (0,),
    )
    runs = (rising | falling) & (count <= ns)
    by_rows = runs & two_segments & own_slot

    def fixed_by_rows(tb, first, last, mixed, slots):
        tr = jnp.take(tb, slots, axis=0, mode="clip")
        low = jnp.take(first, slots, mode="clip")
        up = jnp.take(last, slots, mode="clip")
        on_up = curve.locate(tr)[0] == up[:, None]
        return slots, _two_rows(curve, table, low, up, on_up, tr, order)

    def fixed_by_points(tb, first, last, mixed, slots):
        redo = jnp.nonzero(mixed, size=ns, fill_value=nb)[0].astype(first.dtype)
        fixed = pointwise(jnp.take(tb, redo, axis=0, mode="clip").reshape(-1))
        return redo, tuple(f.reshape((ns, block) + f.shape[1:]) for f in fixed)

    def blocks(fix):
        def branch(t, first, last, mixed, slots):
            tb = t[:m].reshape(nb, block)
            outs = _block_rows(curve, table, first, tb, order)
            # Indices >= nb are padding, dropped by the scatter.
            redo, fixed = fix(tb, first, last, mixed, slots)
            outs = tuple(o.at[redo].set(f, mode="drop").reshape((m,) + o.shape[2:]) for o, f in zip(outs, fixed))
            if m == n:
                return outs
            # Joined inside the branch, so that the pointwise case has no join; behind a
            # barrier, without which the concatenation fused the last points' kernel into
            # its copy loop (measured 2x slower). Side by side with the join after the
            # switch, at 10^6 + 3 and 3 * 10^6 + 17 points (primes): random t 1.04-1.19x
            # faster, sorted t 0.97-1.05x.
            outs, rest = jax.lax.optimization_barrier((outs, pointwise(t[m:])))
            return tuple(jnp.concatenate([o, r]) for o, r in zip(outs, rest))

        return branch

    case = jnp.where(by_rows, 2, jnp.where(runs, 1, 0))
    return jax.lax.switch(
        case,
        [lambda t, *_: pointwise(t), blocks(fixed_by_points), blocks(fixed_by_rows)],
        t, first, last, mixed, slots,
    )


def _block_rows(curve: AbstractBetaSpline, table, segment: Int[Array, " b"], tb: Float[Array, "b k"], order: int):
    """``taylor`` of segment ``segment[b]`` at ``tb[b, :]``, the segment's row of ``table``
    broadcast over the block; outputs of shape ``(b, k, d)``."""
    # One (b, width) row table, not width gathered columns: the output loops then load
    # every coefficient from one base, and ran about twice as fast (measured side by side).
    return _block_taylor(curve, _row_columns(table[segment]), segment[:, None], tb, order)


def _two_rows(
    curve: AbstractBetaSpline,
    table,
    low: Int[Array, " b"],
    up: Int[Array, " b"],
    on_up: Bool[Array, "b k"],
    tb: Float[Array, "b k"],
    order: int,
):
    """``taylor`` at ``tb[b, i]`` on segment ``up[b]`` where ``on_up[b, i]``, else ``low[b]``:
    each point takes its coefficients from one of the two rows broadcast over the block."""
    columns = [jnp.where(on_up, a, b) for a, b in zip(_row_columns(table[up]), _row_columns(table[low]))]
    return _block_taylor(curve, columns, jnp.where(on_up, up[:, None], low[:, None]), tb, order)


def _row_columns(rows: Float[Array, "b width"]) -> list[Float[Array, "b 1"]]:
    return [rows[:, k : k + 1] for k in range(rows.shape[1])]


def _block_taylor(curve: AbstractBetaSpline, columns, segment: Int[Array, "b _"], tb: Float[Array, "b k"], order: int):
    """``taylor`` at ``tb`` with the coefficient ``columns`` of segment ``segment``, both
    broadcast against ``tb`` (per block, or per point)."""
    u = tb - segment.astype(tb.dtype)
    # No _one_fusion: with the coefficients read per block, recomputing the shared part of
    # the kernel in each output loop costs less than stacking the outputs and splitting
    # them again (values + Q' 1.6-2x faster).
    return taylor(lambda x: curve._eval_columns(columns, x), u, order)


_segment_table_jit = eqx.filter_jit(lambda curve: curve._segment_table())


def _prepare(curve: AbstractBetaSpline) -> Flattened:
    return flattened_with_table(curve, _segment_table_jit)


def _prepared(curve: AbstractBetaSpline) -> Flattened | None:
    """The curve flattened and its ``_segment_table()``, built once per curve object when
    its arrays are concrete (a curve is immutable), else ``None``.

    Building the table costs about 0.2 ms for 1000 segments (some twenty small XLA
    kernels), which was half the time of evaluating 10^3 points. Calling the jitted
    evaluation with the flattened curve (:func:`_eval_flat`) skips equinox's filtering of
    the module on every call: with :func:`_evaluate`, a call on 10 points went from
    0.17 ms to 0.02 ms.
    """
    return once_per_object(curve, _prepare)


@functools.partial(jax.jit, static_argnums=(0, 1))
def _eval_flat(treedef, order: int, leaves, t, table):
    """``_eval_t`` of the curve ``tree_unflatten(treedef, leaves)`` with its ``table``."""
    return _eval_t(jax.tree_util.tree_unflatten(treedef, leaves), t, order, table=table)


# keep_unused: the outputs only reuse the donated buffers, they do not read them, and
# unused arguments would be dropped (and their donation with them).
@functools.partial(jax.jit, static_argnums=(0, 1), donate_argnums=(5,), keep_unused=True)
def _eval_flat_into(treedef, order: int, leaves, t, table, out):
    """:func:`_eval_flat` written into the donated buffers ``out``."""
    return _eval_flat(treedef, order, leaves, t, table)


def _check_out(out, shape: tuple[int, ...], order: int) -> None:
    if not isinstance(out, (tuple, list)) or len(out) != order + 1:
        raise ValueError(f"out must be a tuple of {order + 1} arrays (values and {order} derivatives); got {type(out).__name__}")
    for k, o in enumerate(out):
        if not isinstance(o, jax.Array):
            raise ValueError(
                f"out[{k}] must be a JAX array (it is donated: its buffer is reused and the array deleted); "
                f"got {type(o).__name__}, and NumPy arrays are not written in place"
            )
        if o.is_deleted():
            raise ValueError(f"out[{k}] has been deleted (donated to an earlier call); pass that call's result instead")
        if o.shape != shape or o.dtype != jnp.float64:
            raise ValueError(f"out[{k}] must be float64 of shape {shape}; got {o.dtype} of shape {o.shape}")
    if len({id(o) for o in out}) != len(out):
        raise ValueError("out must hold distinct arrays; the same array was passed twice")


@eqx.filter_jit
def _eval_su(curve: AbstractBetaSpline, seg, u, order: int):
    # From OWN_GATHERS_FROM pairs, side by side, random pairs: values + Q' 1.35x at 10^6 and
    # 1.31x at 10^7, values + Q' + Q'' 1.39x and 1.46x (0.99-1.02x at 10^5).
    return _pointwise_taylor(curve, curve._segment_table(), seg, u, order)


@eqx.filter_jit
def _arc_length(curve: AbstractBetaSpline, t0, t1, x, w):
    s = jnp.arange(curve.num_segments)
    a = jnp.clip(t0 - s, 0.0, 1.0)
    b = jnp.clip(t1 - s, 0.0, 1.0)
    half = 0.5 * (b - a)
    u = a[:, None] + half[:, None] * (x[None, :] + 1.0)
    seg = jnp.broadcast_to(s[:, None], u.shape)
    d1 = taylor(lambda y: curve._kernel(seg, y), u, 1)[1]
    speed = jnp.linalg.norm(d1, axis=-1)
    return jnp.sum(half * jnp.sum(w * speed, axis=-1))


def _windows(count: int) -> np.ndarray:
    return np.arange(count)[:, None] + np.arange(4)[None, :]


def _gather_columns(table_t, segment):
    """Rows of a per-segment table as separate 1-D gathers: ``[table_t[k][segment] for k]``.

    XLA fuses each 1-D gather into its consumer loop; one 2-D row gather would
    instead be materialised as an ``(N, width)`` array first.
    """
    return [table_t[k][segment] for k in range(table_t.shape[0])]


def _stack(columns):
    # The barrier keeps XLA from fusing the per-coordinate loops into the stack,
    # which would evaluate the whole kernel once per output coordinate *and* interleave.
    return jnp.stack(jax.lax.optimization_barrier(tuple(columns)), axis=-1)


def _horner(coeffs, x):
    """``sum_g coeffs[g] x^g`` by Horner's rule; coefficients are arrays or floats, and
    zero float coefficients cost no addition (XLA may not drop ``+ 0.0`` itself)."""
    out = None
    for c in reversed(list(coeffs)):
        if out is None:
            if isinstance(c, float) and c == 0.0:
                continue
            out = c
        else:
            out = out * x if isinstance(c, float) and c == 0.0 else out * x + c
    if out is None:
        return jnp.zeros_like(x)
    return out + jnp.zeros_like(x) if isinstance(out, float) else out


def _sigma_weights(h: _basis.Interpolant) -> tuple[float, ...] | None:
    """``wb`` (the coefficients of ``sigma(u)``) when ``H(a, b; u) = a + (b - a) sigma(u)``,
    i.e. ``wa + wb = (1, 0, ..)`` and ``w1 = 0``; otherwise ``None``."""
    unity = all(x + y == (1.0 if g == 0 else 0.0) for g, (x, y) in enumerate(zip(h.wa, h.wb)))
    return tuple(float(x) for x in h.wb) if unity and not any(h.w1) else None


@lru_cache(maxsize=None)
def _sigma_functions():
    """``(fn, J)``: ``fn(a1, e1, a2, e2)`` stacks ``[sigma^j] delta`` (``j = 0..J``) and then
    ``[sigma^j] N_{r,g}`` (order ``r, g, j``) at ``beta_k = a_k + e_k sigma``, expanded exactly
    from the E17 numerators of :mod:`betaverify.numeric.basis`.

    Each coefficient is a polynomial in ``(a1, e1, a2, e2)``; ``fn`` evaluates all of them
    as ``monomials @ K`` with the exact integer matrix ``K``: a handful of XLA ops, where
    the lambdified expressions were dozens of tiny kernels per call.
    """
    import sympy

    x = sympy.symbols("a1 e1 a2 e2")
    sig = sympy.Symbol("sigma")
    common, numerators = _basis._uniform_exact()
    _, b1, b2 = _basis._symbols()
    sub = {b1: x[0] + x[1] * sig, b2: x[2] + x[3] * sig}
    exprs = [common] + [numerators[r][g] for r in range(4) for g in range(4)]
    polys = [sympy.Poly(sympy.expand(e.subs(sub, simultaneous=True)), sig) for e in exprs]
    degree = max(p.degree() for p in polys)
    flat = [sympy.Poly(p.coeff_monomial(sig**j), *x) for p in polys for j in range(degree + 1)]
    monomials = sorted({m for p in flat for m in p.monoms()})
    k = np.zeros((len(monomials), len(flat)))
    for col, p in enumerate(flat):
        for m, c in p.terms():
            if not c.is_Integer:
                raise AssertionError("sigma coefficients of the E17 numerators must be integer polynomials")
            k[monomials.index(m), col] = int(c)
    top = max(max(m) for m in monomials)

    def fn(*args):
        powers = [[jnp.ones_like(a)] + [a**q for q in range(1, top + 1)] for a in args]
        mono = []
        for m in monomials:
            factors = [powers[v][q] for v, q in enumerate(m) if q]
            mono.append(functools.reduce(jnp.multiply, factors) if factors else powers[0][0])
        # The barrier keeps XLA from fusing the product into its consumers, which would
        # recompute every monomial for every output entry.
        return jax.lax.optimization_barrier(jnp.stack(mono, axis=-1)) @ jnp.asarray(k)

    return fn, degree


@jax.custom_jvp
def _quotient(num, den):
    """``num / den``, differentiated as ``((num' den - num den') / den) / den``.

    The same quotient rule as JAX's, but with no division shared with ``num / den``: XLA
    does not duplicate a division into several output loops, so the shared ``1 / den`` of
    JAX's rule was materialised, an extra pass over the points (without it the block
    kernel of the sorted path ran values + Q' 1.0-1.3x, up to Q'' 1.3-1.5x faster in three
    rounds). Dividing twice by ``den`` rather than once by ``den**2`` keeps the k-th
    derivative from dividing by ``den**(2**k)`` (XLA turns ``(x / d) / d`` into
    ``x / (d * d)``, but each order's numerator is again differentiated by this rule).
    """
    return num / den


@_quotient.defjvp
def _quotient_jvp(primals, tangents):
    num, den = primals
    dnum, dden = tangents
    return _quotient(num, den), _quotient(_quotient(dnum * den - num * dden, den), den)


def _power_columns(cols, d: int, u):
    """Horner in ``u`` on power coefficients, column ``g d + k`` holding ``P[s, g, k]``."""
    out = []
    for k in range(d):
        p0, p1, p2, p3 = (cols[g * d + k] for g in range(4))
        out.append(((p3 * u + p2) * u + p1) * u + p0)
    return _stack(out)


class AbstractPowerSegments(AbstractBetaSpline):
    """A curve whose segments are cubic polynomials in ``u`` with per-segment power
    coefficients ``P[s, g, :]`` (:meth:`power_coefficients`), evaluated by Horner's rule."""

    @abc.abstractmethod
    def power_coefficients(self) -> Float[Array, "s 4 d"]:
        """``P[s, g, :]`` with ``Q_s(u) = sum_g P[s, g] u^g``."""

    def _segment_table(self):
        return self.power_coefficients().reshape(self.num_segments, 4 * self.dim)

    def _eval_columns(self, columns, u):
        return _power_columns(columns, self.dim, u)


class UniformBetaSpline(AbstractPowerSegments):
    """Uniformly-shaped Beta-spline (BB83 E9 with the basis segments of E17).

    One ``(beta1, beta2)`` for the whole curve; every segment is the cubic
    ``Q_s(u) = sum_r V_{s+r+2} b_r(u)`` whose power coefficients are precomputed
    per segment, so evaluation is a gather of four coefficient vectors and Horner.

    Args:
        vertices: ``(n, d)`` control vertices, ``n >= 4``, ``d >= 1``.
        beta1: bias, ``> 0``.
        beta2: tension, with ``delta(beta1, beta2) != 0``.
        closed: mark a closed curve (use :func:`betaverify.numeric.closed_curve`).

    Raises:
        ValueError: bad shapes, fewer than 4 vertices, NaN/inf, ``beta1 <= 0``, ``delta = 0``.
    """

    vertices: Float[Array, "n d"]
    beta1: Float[Array, ""]
    beta2: Float[Array, ""]
    closed: bool = eqx.field(static=True)

    @x64
    def __init__(self, vertices, beta1=1.0, beta2=0.0, *, closed: bool = False):
        self.vertices = check_vertices("vertices", vertices)
        self.beta1 = as_float("beta1", beta1, ndim=0)
        self.beta2 = as_float("beta2", beta2, ndim=0)
        check_positive("beta1", self.beta1)
        _basis.check_delta("UniformBetaSpline", self.beta1, self.beta2)
        self.closed = bool(closed)
        if closed:
            _check_closed(self.vertices)

    @x64
    def coefficients(self) -> Float[Array, "4 4"]:
        """``C[r, g]``: ``b_r(u) = sum_g C[r, g] u^g`` (rows ``r = -2, -1, 0, 1``)."""
        return _basis.uniform_coefficients(self.beta1, self.beta2)

    @x64
    def basis(self, segment, u):
        c = self.coefficients()
        u = jnp.asarray(u)[..., None]
        w = ((c[:, 3] * u + c[:, 2]) * u + c[:, 1]) * u + c[:, 0]
        return jnp.broadcast_to(w, jnp.broadcast_shapes(jnp.shape(segment), w.shape[:-1]) + (4,))

    @x64
    def power_coefficients(self) -> Float[Array, "s 4 d"]:
        """``P[s, g, :]`` with ``Q_s(u) = sum_g P[s, g] u^g``."""
        v = self.vertices[_windows(self.num_segments)]  # (s, 4, d)
        return jnp.einsum("rg,srd->sgd", self.coefficients(), v)

    @x64
    def joint_shape(self):
        ones = jnp.ones(self.num_joints)
        return self.beta1 * ones, self.beta2 * ones

    def _extended(self, vertices, n_start, n_end):
        return UniformBetaSpline(vertices, self.beta1, self.beta2)


def _check_closed(v):
    if is_concrete(v):
        a = np.asarray(v)
        if a.shape[0] < 6 or not np.array_equal(a[:3], a[-3:]):
            raise ValueError("a closed curve needs its first three control vertices equal to its last three")


def _check_alphas(name: str, alpha, count: int):
    a = as_float(name, alpha)
    if a.ndim == 0:
        raise ValueError(f"{name} must be an array with one value per joint (length {count}); got a scalar")
    if a.shape != (count,):
        raise ValueError(f"{name} must have length n - 2 = {count} (one value per joint); got shape {tuple(a.shape)}")
    return a


class ContinuousBetaSpline(AbstractBetaSpline):
    """Continuously-shaped Beta-spline (BB83 §5).

    Joint ``j`` (at ``t = j``) carries ``(alpha1[j], alpha2[j])``. On segment ``s``

        beta_k(u) = H(alpha_k[s], alpha_k[s+1]; u),     k = 1, 2,

    and ``Q_s(u) = sum_r V_{s+r+2} b_r(beta1(u), beta2(u); u)`` with the basis
    segments of E17. ``H`` defaults to the quintic Hermite interpolant E26, which
    has zero first and second derivatives at both ends and so keeps G2 (E13-E15
    with the joint's alphas); any :class:`~betaverify.numeric.basis.Interpolant`
    can be plugged in.

    Args:
        vertices: ``(n, d)`` control vertices.
        alpha1: ``(n - 2,)`` bias values at the joints, ``> 0``.
        alpha2: ``(n - 2,)`` tension values at the joints.
        interpolant: the shape interpolant ``H``.
        closed: mark a closed curve (first three vertices = last three and
            ``alpha[0] = alpha[-1]``).

    Raises:
        ValueError: bad shapes/lengths, NaN/inf, ``alpha1 <= 0``, ``beta1(u) <= 0`` or
            ``delta(beta1(u), beta2(u))`` vanishing or changing sign on a segment
            (checked on 257 points per segment).
    """

    vertices: Float[Array, "n d"]
    alpha1: Float[Array, " j"]
    alpha2: Float[Array, " j"]
    interpolant: _basis.Interpolant
    closed: bool = eqx.field(static=True)

    @x64
    def __init__(self, vertices, alpha1, alpha2, *, interpolant: _basis.Interpolant | None = None, closed: bool = False):
        self.vertices = check_vertices("vertices", vertices)
        n = self.vertices.shape[0]
        self.alpha1 = _check_alphas("alpha1", alpha1, n - 2)
        self.alpha2 = _check_alphas("alpha2", alpha2, n - 2)
        self.interpolant = _basis.E26 if interpolant is None else interpolant
        if not isinstance(self.interpolant, _basis.Interpolant):
            raise ValueError(f"interpolant must be a betaverify.numeric.Interpolant; got {type(self.interpolant).__name__}")
        check_positive("alpha1", self.alpha1)
        _basis.check_delta("ContinuousBetaSpline joint", self.alpha1, self.alpha2)
        self.closed = bool(closed)
        if closed:
            _check_closed(self.vertices)
            if is_concrete((self.alpha1, self.alpha2)) and (
                float(self.alpha1[0]) != float(self.alpha1[-1]) or float(self.alpha2[0]) != float(self.alpha2[-1])
            ):
                raise ValueError("a closed curve needs the same alpha1, alpha2 at its first and last joint")
        if is_concrete((self.alpha1, self.alpha2)):
            self._check_segments()

    def _check_segments(self):
        u = jnp.linspace(0.0, 1.0, 257)[None, :]
        b1, b2 = self.shape_parameters(jnp.arange(self.num_segments)[:, None], u)
        b1, d = np.asarray(b1), np.asarray(_basis.delta(b1, b2))
        if not (b1 > 0).all():
            s, k = np.argwhere(~(b1 > 0))[0]
            raise ValueError(f"beta1(u) must stay > 0; it is {b1[s, k]} on segment {s} at u={k / 256}")
        sign = np.sign(d[:, :1])
        bad = (np.abs(d) <= 1e-12) | (np.sign(d) != sign)
        if bad.any():
            s, k = np.argwhere(bad)[0]
            raise ValueError(f"segment {s}: {_basis.delta_rule()}; it vanishes or changes sign near u={k / 256}")

    @x64
    def shape_parameters(self, segment, u) -> tuple[Float[Array, "*b"], Float[Array, "*b"]]:
        """``(beta1(u), beta2(u))`` on segment ``segment``."""
        h = self.interpolant
        return (
            h(self.alpha1[segment], self.alpha1[segment + 1], u),
            h(self.alpha2[segment], self.alpha2[segment + 1], u),
        )

    @x64
    def basis(self, segment, u):
        segment = jnp.asarray(segment)
        b1, b2 = self.shape_parameters(segment, u)
        return _basis.uniform_basis(b1, b2, u)

    @x64
    def table(self) -> Float[Array, "s 4*d+4"]:
        """Per-segment row ``[V_s .. V_{s+3} (flattened), alpha1_s, alpha1_{s+1}, alpha2_s, alpha2_{s+1}]``:
        one contiguous gather per point instead of twelve."""
        ns = self.num_segments
        v = self.vertices[_windows(ns)].reshape(ns, -1)
        a = jnp.stack([self.alpha1[:-1], self.alpha1[1:], self.alpha2[:-1], self.alpha2[1:]], axis=-1)
        return jnp.concatenate([v, a], axis=-1)

    @x64
    def sigma_polynomials(self) -> tuple[Float[Array, "s j"], Float[Array, "s d j g"]]:
        """Per-segment coefficients ``(D, C)`` of ``Q_s`` as a rational function of ``u`` and ``sigma(u)``.

        For an interpolant of the form ``H(a, b; u) = a + (b - a) sigma(u)`` (E26 and every
        :meth:`~betaverify.numeric.basis.Interpolant.hermite` with zero end derivatives),
        ``beta_k(u) = alpha_k[s] + (alpha_k[s+1] - alpha_k[s]) sigma(u)`` is affine in ``sigma``,
        so the E17 numerators ``N_{r,g}(beta1, beta2)`` and ``delta(beta1, beta2)`` are
        polynomials in ``sigma`` of the degree ``J`` of ``N`` and ``delta`` in ``(beta1, beta2)``
        (3 for E17), and

            Q_s(u) = sum_{j,g} C[s, :, j, g] sigma^j u^g / sum_j D[s, j] sigma^j,
            C[s, :, j, g] = sum_r V_{s+r} [sigma^j] N_{r,g},    D[s, j] = [sigma^j] delta,

        with ``j = 0 .. J`` and ``g = 0 .. 3``.

        Raises:
            ValueError: if the interpolant is not of that form.
        """
        if _sigma_weights(self.interpolant) is None:
            raise ValueError(f"interpolant {self.interpolant.name} is not of the form a + (b - a) sigma(u)")
        fn, degree = _sigma_functions()
        ns, nj = self.num_segments, degree + 1
        a1, a2 = self.alpha1, self.alpha2
        coeffs = fn(a1[:-1], a1[1:] - a1[:-1], a2[:-1], a2[1:] - a2[:-1])
        den = coeffs[:, :nj]
        w = jnp.swapaxes(coeffs[:, nj:].reshape(ns, 4, 4, nj), 2, 3)  # (s, r, j, g)
        v = self.vertices[_windows(ns)]  # (s, r, d)
        # A fixed sum over r, not einsum: a dot's summation order depends on how XLA
        # lowers it in context, and evaluation should round the same under any jit.
        num = sum(v[:, r, :, None, None] * w[:, r, None, :, :] for r in range(4))
        return den, num

    def _segment_table(self):
        if _sigma_weights(self.interpolant) is None:
            return None
        den, num = self.sigma_polynomials()
        return jnp.concatenate([den, num.reshape(num.shape[0], -1)], axis=1)

    def _eval_columns(self, columns, u):
        nj, d, ng = _sigma_functions()[1] + 1, self.dim, 4
        sigma = _horner(_sigma_weights(self.interpolant), u)
        delta = _horner(columns[:nj], sigma)
        out = []
        for k in range(d):
            c = columns[nj + k * nj * ng : nj + (k + 1) * nj * ng]
            out.append(_quotient(_horner([_horner(c[j * ng : (j + 1) * ng], u) for j in range(nj)], sigma), delta))
        # No barrier (unlike _stack): nothing but sigma and delta is shared between the
        # coordinates, and recomputing those is cheaper than storing them.
        return jnp.stack(out, axis=-1)

    def _kernel(self, segment, u):
        if _sigma_weights(self.interpolant) is None:
            return self._kernel_general(segment, u)
        return super()._kernel(segment, u)

    def _kernel_general(self, segment, u):
        d = self.dim
        col = _gather_columns(self.table().T, segment)
        h = self.interpolant
        b1 = h(col[4 * d], col[4 * d + 1], u)
        b2 = h(col[4 * d + 2], col[4 * d + 3], u)
        w = _basis.uniform_basis(b1, b2, u)
        # Per coordinate, so each output is one fused loop over the points.
        return _stack(sum(w[..., r] * col[r * d + k] for r in range(4)) for k in range(d))

    @x64
    def joint_shape(self):
        return self.alpha1, self.alpha2

    def _extended(self, vertices, n_start, n_end):
        def pad(a):
            return jnp.concatenate([jnp.repeat(a[:1], n_start), a, jnp.repeat(a[-1:], n_end)])

        return ContinuousBetaSpline(vertices, pad(self.alpha1), pad(self.alpha2), interpolant=self.interpolant)


class NaiveBetaSpline(AbstractPowerSegments):
    """The naive per-joint scheme of BB83 §6 (E34-E37), which is *not* affine invariant.

    Vertex ``V_k`` weights its own basis function ``B_k``, a piecewise cubic with
    peak at joint ``k - 1`` and five joints ``k - 3 .. k + 1``; its four segments
    solve the 16 x 16 system of program P6 with those joints' ``(alpha1, alpha2)``
    and the normalisation E36 (solved numerically, see
    :func:`betaverify.numeric.basis.naive_basis_coefficients`). Segment ``s`` is
    ``V_s b^{(s)}_{-2} + V_{s+1} b^{(s+1)}_{-1} + V_{s+2} b^{(s+2)}_0 + V_{s+3} b^{(s+3)}_1``.

    The curve has joints ``0 .. n - 3`` only; the basis functions of the end vertices
    reach the virtual joints ``-3 .. -1`` and ``n - 2 .. n``, which take the end
    joints' alphas (replication, as BB83 §5.5 suggests for end conditions).

    Args:
        vertices: ``(n, d)`` control vertices.
        alpha1, alpha2: ``(n - 2,)`` joint values, ``alpha1 > 0``.

    Raises:
        ValueError: bad shapes, NaN/inf, ``alpha1 <= 0``, a singular P6 system.
    """

    vertices: Float[Array, "n d"]
    alpha1: Float[Array, " j"]
    alpha2: Float[Array, " j"]
    closed: bool = eqx.field(static=True)

    @x64
    def __init__(self, vertices, alpha1, alpha2):
        self.vertices = check_vertices("vertices", vertices)
        n = self.vertices.shape[0]
        self.alpha1 = _check_alphas("alpha1", alpha1, n - 2)
        self.alpha2 = _check_alphas("alpha2", alpha2, n - 2)
        check_positive("alpha1", self.alpha1)
        _basis.check_delta("NaiveBetaSpline joint", self.alpha1, self.alpha2)
        self.closed = False
        if is_concrete((self.alpha1, self.alpha2)):
            c = np.asarray(self.vertex_coefficients())
            if not np.isfinite(c).all():
                k = int(np.argwhere(~np.isfinite(c))[0][0])
                raise ValueError(f"the P6 system of vertex {k} is singular for these alpha values")

    @x64
    def vertex_coefficients(self) -> Float[Array, "n 4 4"]:
        """``C[k, r, g]``: segment ``b_r`` of ``B_k`` is ``sum_g C[k, r, g] u^g``."""
        n = self.vertices.shape[0]
        a1 = jnp.pad(self.alpha1, 3, mode="edge")
        a2 = jnp.pad(self.alpha2, 3, mode="edge")
        idx = np.arange(n)[:, None] + np.arange(5)[None, :]  # joints k-3..k+1 in padded indexing
        return _basis.naive_basis_coefficients(a1[idx], a2[idx])

    @x64
    def segment_coefficients(self) -> Float[Array, "s 4 4"]:
        """``M[s, i, g]``: weight of ``V_{s+i}`` on segment ``s`` is ``sum_g M[s, i, g] u^g``."""
        c = self.vertex_coefficients()
        w = _windows(self.num_segments)
        return jnp.stack([c[w[:, i], i, :] for i in range(4)], axis=1)

    @x64
    def basis(self, segment, u):
        m = self.segment_coefficients()[segment]
        u = jnp.asarray(u)[..., None]
        return ((m[..., 3] * u + m[..., 2]) * u + m[..., 1]) * u + m[..., 0]

    @x64
    def power_coefficients(self) -> Float[Array, "s 4 d"]:
        v = self.vertices[_windows(self.num_segments)]
        return jnp.einsum("sig,sid->sgd", self.segment_coefficients(), v)

    @x64
    def joint_shape(self):
        return self.alpha1, self.alpha2

    def _extended(self, vertices, n_start, n_end):
        def pad(a):
            return jnp.concatenate([jnp.repeat(a[:1], n_start), a, jnp.repeat(a[-1:], n_end)])

        return NaiveBetaSpline(vertices, pad(self.alpha1), pad(self.alpha2))
