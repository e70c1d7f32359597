"""Many-curve fits on a Dask cluster: one task per bucket-batch (the optional extra ``betaverify[dask]``).

:func:`fit_distributed` takes the problems of :func:`~betaverify.fit.many.fit_many` and a
scheduler. The problems are grouped by *bucket*: the same vertex count and dimension, the
same options, parameters given or not, and the same sample size bucket
(:func:`~betaverify.fit.core.sample_bucket`), i.e. the problems that share every compiled
program of a fit. Each group is cut into batches (:func:`plan`: spread over the cluster's
worker threads, at most :data:`MAX_BATCH` problems, or ``batch_size``) and each batch is
one task, which fits its problems with :func:`~betaverify.fit.many.fit_many` in the
worker's process: a worker traces and compiles a bucket's programs at most once (and
not at all when its machine's cache, ``$BETAVERIFY_JAX_CACHE``, has them), then only solves.
Results are yielded as their tasks finish, so a caller can write each one at once.

The scheduler is an address (``tcp://host:8786``: the scheduler a user started with
``dask scheduler``, its workers with ``dask worker tcp://host:8786``), a
``distributed.Client``, or ``"local"`` / ``"local:N"``: a ``LocalCluster`` of ``N``
single-threaded worker processes on loopback (default 2), made for the call and closed
after it.

Dask is imported only here, when a distributed fit is asked for; without it the call
raises :class:`~betaverify.fit.FitError` naming the extra to install. ``"local"`` starts
worker processes by spawning, which imports the calling script again: a script that
calls it keeps its work under ``if __name__ == "__main__":`` (the ``betaverify`` command does).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np

from .core import sample_bucket
from .options import FitError, FitOptions, FitResult

__all__ = ["bucket_of", "fit_distributed", "plan"]

#: Worker processes of ``scheduler="local"``.
LOCAL_WORKERS = 2
#: The most problems of one task when the caller gives no batch size.
MAX_BATCH = 64
#: Seconds to wait for a scheduler before giving up on it.
CONNECT_TIMEOUT = 20


def bucket_of(problem: tuple[Any, ...], options: FitOptions) -> tuple:
    """The key of the problems that share every compiled program with ``problem`` (a
    ``(vertices, samples[, params[, options]])`` tuple, ``options`` its default options)."""
    vertices, samples, params, own = (*problem, None, None)[:4]
    opts = own or options
    samples = np.asarray(samples)
    count = samples.shape[0] if samples.ndim == 2 else -1
    n = int(vertices) if isinstance(vertices, (int, np.integer)) else np.shape(vertices)[0]
    dim = samples.shape[1] if samples.ndim == 2 else -1
    return n, dim, sample_bucket(count) if opts.bucket and count > 0 else count, params is None, opts


def plan(problems: Iterable[tuple[Any, ...]], options: FitOptions, batch_size: int | None,
         workers: int = 1) -> list[list[tuple[int, tuple]]]:
    """The tasks of a distributed fit: ``(index, problem)`` lists, each of one bucket
    (:func:`bucket_of`), buckets in order of first appearance. A task holds at most
    ``batch_size`` problems; ``None``: a bucket is spread over the ``workers`` (each worker
    compiles a bucket's programs once, so more tasks than workers would only add overhead),
    at most :data:`MAX_BATCH` problems a task.

    Raises:
        ValueError: a problem is not a tuple of two to four items.
    """
    groups: dict[tuple, list[tuple[int, tuple[Any, ...]]]] = {}
    for index, problem in enumerate(problems):
        if not isinstance(problem, tuple) or len(problem) not in (2, 3, 4):
            raise ValueError(f"problem {index} must be (vertices, samples[, params[, options]])")
        groups.setdefault(bucket_of(problem, options), []).append((index, problem))
    tasks = []
    for group in groups.values():
        size = batch_size or min(MAX_BATCH, -(-len(group) // max(workers, 1)))
        tasks += [group[i : i + size] for i in range(0, len(group), size)]
    return tasks


def _fit_batch_task(batch: list[tuple[int, tuple[Any, ...]]], options: FitOptions, cache: str | None):
    """A worker's task: fit one bucket-batch, errors kept as results; ``[(index, result)]``."""
    from .command import enable_compilation_cache
    from .many import fit_many

    enable_compilation_cache(cache)
    indices = [index for index, _ in batch]
    return [(indices[i], result) for i, result in fit_many((p for _, p in batch), options=options, errors="keep")]


@contextlib.contextmanager
def _client(scheduler):
    """A ``distributed.Client`` for ``scheduler`` (module docstring), closed on exit when made here."""
    try:
        import distributed
    except ImportError:
        raise FitError("a distributed fit needs Dask: pip install 'betaverify[dask]'") from None
    if isinstance(scheduler, distributed.Client):
        yield scheduler
        return
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise FitError(f"scheduler must be an address (tcp://host:8786), 'local' or 'local:N'; got {scheduler!r}")
    text = scheduler.strip()
    with contextlib.ExitStack() as stack:
        if text == "local" or text.startswith("local:"):
            workers = text.partition(":")[2] or str(LOCAL_WORKERS)
            if not (workers.isdigit() and workers.isascii() and int(workers) >= 1):
                raise FitError(f"scheduler {text!r}: 'local:N' needs a worker count N >= 1")
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=int(workers), threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address=None, silence_logs=50))
            address = cluster.scheduler_address
        else:
            address = text
        try:
            client = stack.enter_context(distributed.Client(address, timeout=CONNECT_TIMEOUT))
        except (OSError, TimeoutError, ValueError) as exc:
            raise FitError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
        yield client


def fit_distributed(
    problems: Iterable[tuple[Any, ...]],
    *,
    scheduler="local",
    options: FitOptions | None = None,
    errors: str = "raise",
    batch_size: int | None = None,
    cache: str | None = None,
) -> Iterator[tuple[int, FitResult | FitError]]:
    """Fit each problem on a Dask cluster, yielding ``(index, result)`` as the tasks finish.

    Args:
        problems: as :func:`~betaverify.fit.many.fit_many` (any sizes); ``index`` is the
            problem's position in this iterable (the order of the results is the order in
            which their tasks finish).
        scheduler: an address, a ``distributed.Client``, ``"local"`` or ``"local:N"``
            (module docstring).
        options: the :class:`FitOptions` of the problems that bring none.
        errors: ``"raise"``: the first problem that cannot be fitted raises its
            :class:`FitError` (the tasks still queued are cancelled; the results yielded
            before stay); ``"keep"``: it is yielded as the problem's result.
        batch_size: the most problems of one bucket in one task; ``None``: each bucket spread
            over the cluster's worker threads (:func:`plan`).
        cache: the workers' compilation cache folder (default: each worker's
            ``$BETAVERIFY_JAX_CACHE`` or ``~/.cache/betaverify/jax``; ``"off"`` to disable).

    Raises:
        FitError: Dask is not installed, the scheduler cannot be reached, or (``errors="raise"``)
            a problem cannot be fitted.
        ValueError: ``errors`` or ``batch_size`` is invalid, or a problem is not a tuple of
            two to four items.
    """
    if errors not in ("raise", "keep"):
        raise ValueError(f"errors must be 'raise' or 'keep'; got {errors!r}")
    if batch_size is not None and not (isinstance(batch_size, int) and batch_size >= 1):
        raise ValueError(f"batch_size must be None or an integer >= 1; got {batch_size!r}")
    options = options or FitOptions()
    problems = list(problems)
    if not problems:
        return
    with _client(scheduler) as client:
        from distributed import as_completed

        batches = plan(problems, options, batch_size, workers=sum(client.nthreads().values()))
        futures = [client.submit(_fit_batch_task, batch, options, cache, pure=False) for batch in batches]
        try:
            for future in as_completed(futures):
                for index, result in future.result():
                    if isinstance(result, FitError) and errors == "raise":
                        raise result
                    yield index, result
        finally:
            client.cancel(futures)
