"""Float64 policy and input validation shared by the numeric modules.

Float64 policy: :mod:`betaverify.numeric` never flips JAX's global
``jax_enable_x64`` flag. Every public constructor and method runs its body
inside ``jax.enable_x64(True)`` (the context manager of JAX 0.10), so results
are float64 whatever the caller's global setting, and the caller's state is
restored on return. Arrays returned are float64 ``jax.Array``s; arithmetic on
them *outside* an x64 context follows the caller's setting (float32 by default).

To transform the API yourself (``jax.jit``, ``jax.grad``, optimistix solves), enter
the context around the transformation::

    with jax.enable_x64(True):
        value = jax.jit(lambda c, t: c(t))(curve, t)

Calling a method on traced values while x64 is disabled would silently give
float32, so it raises ``RuntimeError`` instead.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Callable
from typing import Any, NamedTuple, TypeVar

import jax
import jax.numpy as jnp
import numpy as np

F = TypeVar("F", bound=Callable[..., Any])


def _has_tracer(tree: Any) -> bool:
    return any(isinstance(leaf, jax.core.Tracer) for leaf in jax.tree_util.tree_leaves(tree))


_ONCE: dict[tuple[int, Callable], Any] = {}


def once_per_object(obj: Any, build: Callable[[Any], Any]) -> Any:
    """``build(obj)``, computed once per live ``obj`` (an immutable module) and dropped when
    ``obj`` is collected; ``None``, and nothing kept, when ``obj`` holds tracers."""
    key = (id(obj), build)
    if key in _ONCE:
        return _ONCE[key]
    if _has_tracer(obj):
        return None
    value = _ONCE[key] = build(obj)
    # Dropped with obj: ids are only unique among live objects.
    weakref.finalize(obj, _ONCE.pop, key, None)
    return value


class Flattened(NamedTuple):
    """A concrete curve or surface flattened, with its per-segment (per-patch) table: what
    its jitted evaluation needs besides the parameters, kept per object (:func:`once_per_object`)."""

    treedef: Any
    leaves: tuple
    table: Any


def flattened_with_table(obj: Any, table: Callable[[Any], Any]) -> Flattened:
    """``obj`` flattened, with ``table(obj)`` computed in float64."""
    leaves, treedef = jax.tree_util.tree_flatten(obj)
    with jax.enable_x64(True):
        return Flattened(treedef, tuple(leaves), table(obj))


def check_real_dtype(name: str, dtype: np.dtype) -> None:
    """Real numbers (integers, floats) only: NumPy would read a string ``"1.5"`` as 1.5,
    ``True`` as 1 and drop the imaginary part of a complex value, silently.

    Raises:
        ValueError: naming the dtype.
    """
    if np.issubdtype(dtype, np.complexfloating):
        raise ValueError(f"{name} must be real; got complex values")
    if dtype == bool:
        raise ValueError(f"{name} must be numeric; got booleans")
    if not np.issubdtype(dtype, np.number):
        raise ValueError(f"{name} must be numeric; got dtype {dtype}")


def parameter_array(name: str, x: Any) -> jax.Array:
    """Curve or surface parameters ``x`` as a float64 ``jax.Array``, numbers only
    (:func:`check_real_dtype`); an array that already is one is returned as it is
    (``jnp.asarray`` costs some 10 us per call even then).

    Raises:
        ValueError: ``x`` is not real numbers.
    """
    if isinstance(x, jax.Array) and x.dtype == jnp.float64:
        return x
    dtype = x.dtype if isinstance(x, (jax.Array, np.ndarray, np.generic)) else np.asarray(x).dtype
    check_real_dtype(name, np.dtype(dtype))
    return jnp.asarray(x, dtype=jnp.float64)


def check_integer(name: str, value: Any, minimum: int = 0) -> int:
    """A count or a derivative order: an integer ``>= minimum`` (``True``, ``1.5`` and ``"1"``
    are not).

    Raises:
        ValueError: naming the value.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}; got {value!r}")
    return int(value)


def check_finite(name: str, values: Any) -> None:
    """No NaN or inf among ``values`` (a NumPy array or something it converts).

    Raises:
        ValueError: naming the first offending entry.
    """
    arr = np.asarray(values)
    bad = ~np.isfinite(arr)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{name} must be finite (no NaN/inf); entry {where} is {arr[where]}")


def x64(fn: F) -> F:
    """Run ``fn`` with float64 enabled locally (see the module docstring).

    Raises:
        RuntimeError: if x64 is globally disabled and ``fn`` is called on traced
            values (inside the caller's own ``jit``/``grad``), where a local switch
            cannot take effect.
    """

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        if jax.config.jax_enable_x64:
            return fn(*args, **kwargs)
        if _has_tracer((args, kwargs)):
            raise RuntimeError(
                f"betaverify.numeric.{fn.__qualname__} was called on traced values with float64 disabled; "
                "wrap the transformation in `with jax.enable_x64(True):` so it traces in float64"
            )
        with jax.enable_x64(True):
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def is_concrete(x: Any) -> bool:
    """True when ``x`` holds values (not a tracer), so value checks can run eagerly."""
    return not _has_tracer(x)


def as_float(name: str, value: Any, *, ndim: int | None = None) -> jax.Array:
    """``value`` as a float64 array, checked for rank and (when concrete) finiteness.

    Raises:
        ValueError: wrong rank, or NaN/inf entries.
    """
    if not isinstance(value, jax.core.Tracer):
        check_real_dtype(name, np.asarray(value).dtype)
    x = jnp.asarray(value, dtype=jnp.float64)
    if ndim is not None and x.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s); got shape {tuple(x.shape)}")
    if is_concrete(x):
        check_finite(name, x)
    return x


def check_vertices(name: str, vertices: Any, *, min_count: int = 4) -> jax.Array:
    """Control vertices ``(n, d)`` with ``n >= min_count`` and ``d >= 1``.

    ``d = 1`` is a functional spline: values ``y`` over the uniform parameter ``t``
    (as scipy's ``BSpline`` with integer knots); it has values and derivatives but
    no curve geometry (:func:`check_geometric`).

    Raises:
        ValueError: wrong shape, too few vertices, NaN/inf.
    """
    v = as_float(name, vertices)
    if v.ndim != 2:
        raise ValueError(f"{name} must have shape (n, d); got shape {tuple(v.shape)}")
    if v.shape[1] < 1:
        raise ValueError(f"{name} must have dimension d >= 1; got d = {v.shape[1]}")
    if v.shape[0] < min_count:
        raise ValueError(f"{name}: a curve needs at least {min_count} control vertices; got {v.shape[0]}")
    return v


def check_geometric(what: str, dim: int) -> None:
    """Curve geometry (tangent, curvature) needs a curve in a space of ``d >= 2``.

    Raises:
        ValueError: for a 1-D (functional) spline, saying what to use instead.
    """
    if dim < 2:
        raise ValueError(
            f"{what} needs a curve of dimension d >= 2; this is a 1-D (functional) spline y(t): "
            "use derivatives(), or stack (t, y) into a 2-D curve for the graph's geometry"
        )


def check_positive(name: str, x: jax.Array) -> None:
    """``beta1 > 0`` (the basis needs it); skipped for traced values.

    Raises:
        ValueError: naming the first offending entry.
    """
    if is_concrete(x):
        arr = np.asarray(x)
        bad = ~(arr > 0)
        if bad.any():
            where = tuple(int(i) for i in np.argwhere(np.atleast_1d(bad))[0]) if arr.ndim else ()
            value = arr[where] if arr.ndim else arr
            why = "" if name == "beta1" else " (each is a joint's beta1, which must be > 0)"
            raise ValueError(f"{name} must be > 0{why}; got {value}" + (f" at index {where}" if where else ""))


def check_index(name: str, index: Any, count: int, check: bool = True) -> jax.Array:
    """``index`` (segments, patches) as int32; with ``check`` and concrete values, integers in
    ``[0, count - 1]``.

    Raises:
        ValueError: a non-integer dtype or an index out of range, naming it.
    """
    index = jnp.asarray(index)
    if check and is_concrete(index):
        arr = np.asarray(index)
        if not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"{name} must be integer; got dtype {arr.dtype}")
        if arr.size and (arr.min() < 0 or arr.max() > count - 1):
            raise ValueError(f"{name} must lie in [0, {count - 1}]; got {arr.min()}..{arr.max()}")
    return index.astype(jnp.int32)


def check_broadcast(names: tuple[str, ...], *arrays: jax.Array) -> None:
    """That ``arrays`` broadcast against each other (checked on their shapes; nothing is
    materialised, the evaluation broadcasts inside its ``jit``).

    Raises:
        ValueError: naming the parameters and their shapes when they do not broadcast.
    """
    try:
        np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        shapes = ", ".join(f"{n} {tuple(a.shape)}" for n, a in zip(names, arrays))
        together = f"{', '.join(names[:-1])} and {names[-1]}"
        raise ValueError(f"{together} must broadcast together; got shapes {shapes}") from None


def check_domain(name: str, t: jax.Array, upper: float) -> None:
    """``0 <= t <= upper`` for every concrete entry (NaN fails too).

    Raises:
        ValueError: with the first offending value.
    """
    if is_concrete(t):
        arr = np.asarray(t)
        lo, hi = (float(arr.min()), float(arr.max())) if arr.size else (0.0, 0.0)
        if not (lo >= 0.0 and hi <= upper):  # NaN compares false
            bad = ~((arr >= 0.0) & (arr <= upper))
            first = np.asarray(arr[bad]).ravel()[0]
            raise ValueError(f"{name} must lie in the parameter domain [0, {upper}]; got {first}")
