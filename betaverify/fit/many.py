"""Fit many curves of different sizes in one process.

:func:`fit_many` fits a list of problems one after another with
:func:`~betaverify.fit.core.fit_shape`. Nothing is recompiled between problems that share
a *bucket*: the same vertex count, options and sample size bucket
(:func:`~betaverify.fit.core.sample_bucket`), since every program of a fit is compiled
once per process for its shapes and the samples are padded to their bucket. So a font's
contours, a directory of scans, a sweep of sample counts cost one compile per bucket,
then only their solves. (:func:`~betaverify.fit.batch.fit_batch` is the other way: many
problems of *one* shape with known parameters, vmapped into one program and sharded over
devices.)

Errors. A problem that cannot be fitted (:class:`~betaverify.fit.FitError`: malformed or
underdetermined input, a non-finite result) is either raised (``errors="raise"``, the
problems before it already yielded) or yielded in place of its result
(``errors="keep"``), so one bad file among many costs only itself.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any

from .core import fit_shape
from .options import FitError, FitOptions, FitResult

__all__ = ["fit_many"]


def fit_many(
    problems: Iterable[tuple[Any, ...]],
    *,
    options: FitOptions | None = None,
    errors: str = "raise",
    progress=None,
) -> Iterator[tuple[int, FitResult | FitError]]:
    """Fit each problem, yielding ``(index, result)`` in the given order as each finishes.

    Args:
        problems: ``(vertices, samples)``, ``(vertices, samples, params)`` or ``(vertices,
            samples, params, options)`` tuples, the arguments of
            :func:`~betaverify.fit.core.fit_shape` (``vertices`` a count or an ``(n, d)``
            array, ``params`` ``None`` to estimate them, ``options`` this problem's own);
            any sizes. An iterable is consumed lazily, so problems can be loaded as they
            are fitted.
        options: the :class:`FitOptions` of the problems that bring none.
        errors: ``"raise"``: a :class:`FitError` ends the iteration; ``"keep"``: it is
            yielded as the problem's result and the next problem is fitted.
        progress: passed to :func:`~betaverify.fit.core.fit_shape` as
            ``progress(stage, cost)``.

    Raises:
        ValueError: ``errors`` is neither ``"raise"`` nor ``"keep"``, or a problem is not a
            tuple of two or three items.
        FitError: with ``errors="raise"``, the first problem that cannot be fitted.
    """
    if errors not in ("raise", "keep"):
        raise ValueError(f"errors must be 'raise' or 'keep'; got {errors!r}")
    for index, problem in enumerate(problems):
        if not isinstance(problem, tuple) or len(problem) not in (2, 3, 4):
            raise ValueError(f"problem {index} must be (vertices, samples[, params[, options]])")
        vertices, samples, params, own = (*problem, None, None)[:4]
        try:
            result: FitResult | FitError = fit_shape(vertices, samples, params, options=own or options,
                                                     progress=progress)
        except FitError as exc:
            if errors == "raise":
                raise
            result = exc
        yield index, result
