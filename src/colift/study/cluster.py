"""Where a study runs on Dask: a :class:`~distributed.LocalCluster` of this machine, or
the cluster at a scheduler's address, used as it is.

The local cluster has one process per worker and one thread in each (a plan is
numpy and compiled code holding the GIL part of the time; BLAS is kept to one thread
per worker by Dask's defaults), no dashboard, and its scratch space in a temporary
directory removed when it closes: a sweep leaves no ``dask-worker-space`` behind.
"""

from __future__ import annotations

import logging
import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from ..errors import ColiftError
from .point import plan_batch

__all__ = ["dask_batches", "dask_client", "dask_map", "machine_workers"]


def machine_workers() -> int:
    """The cores this process may run on: the default number of local workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@contextmanager
def _spawn_without_main() -> Iterator[None]:
    """Start worker processes without running the main script again.

    Dask spawns its workers; a spawned process runs the parent's ``__main__`` file
    again unless it is a module (``python -m``). The ``colift`` script is a file without
    a ``__name__ == "__main__"`` guard, so each worker would run the command once more.
    While the cluster lives, ``__main__`` hides its file (our tasks live in
    :mod:`colift.study`, never in ``__main__``).
    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or path is None or getattr(main, "__spec__", None) is not None:
        yield
        return
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


@contextmanager
def dask_client(workers: int, scheduler: str | None = None, timeout: float = 10.0) -> Iterator[Any]:
    """A :class:`distributed.Client` of the cluster at ``scheduler``, or of a new local
    cluster of ``workers`` processes, closed (and its scratch space removed) on exit;
    ``timeout``: the seconds to wait for the scheduler.

    Raises
    ------
    ColiftError
        If the scheduler cannot be reached, or ``workers`` is below 1 for a local cluster.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ColiftError(f"--scheduler {scheduler!r}: cannot connect: {exc}") from None
        try:
            yield client
        finally:
            _close(client)
        return
    if workers < 1:
        raise ColiftError(f"--workers: a local cluster needs at least 1 worker, got {workers}")
    scratch = tempfile.mkdtemp(prefix="colift-dask-")
    quiet = logging.getLogger("distributed")
    level = quiet.level
    # its INFO lines would pass the CLI's root handler, and a Ctrl-C makes its scheduler
    # log closed connections with tracebacks; a task that fails is reported by dask_map
    quiet.setLevel(logging.CRITICAL)
    try:
        with (
            _spawn_without_main(),
            LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                local_directory=scratch,
                dashboard_address=None,
                # the scheduler's HTTP routes on a free port: no clash with another cluster
                scheduler_kwargs={"dashboard": False, "dashboard_address": ":0"},
                silence_logs=logging.ERROR,
            ) as cluster,
        ):
            client = Client(cluster)
            try:
                yield client
            finally:
                _close(client)
    finally:
        quiet.setLevel(level)
        shutil.rmtree(scratch, ignore_errors=True)


def _close(client: Any) -> None:
    """Close ``client``; a loop that distributed already closed is no failure (its
    shutdown race, dask/distributed#1761 and #4115: nothing is left to release)."""
    try:
        client.close()
    except RuntimeError as exc:
        if "IOLoop is closed" not in str(exc):
            raise


def dask_map(
    client: Any, fn: Callable[..., Any], shared: Any, items: Sequence[Any]
) -> Iterator[Any]:
    """``fn(shared, item)`` for each item on the cluster, each result as it completes
    (in completion order); ``shared`` is sent to the workers once. Pending tasks are
    cancelled when the caller stops early (Ctrl-C included)."""
    from distributed import as_completed

    if not items:
        return
    [remote] = client.scatter([shared], broadcast=True)
    futures = [client.submit(fn, remote, it, pure=False) for it in items]
    done = 0
    try:
        for fut in as_completed(futures):
            done += 1
            try:
                result = fut.result()
            except Exception as exc:  # the task itself failed (a worker without colift…)
                raise ColiftError(
                    f"a task failed on the Dask cluster: {type(exc).__name__}: {exc}"
                ) from None
            yield result
    finally:
        if done < len(futures):
            client.cancel(futures)


def dask_batches(
    spec: Any, batches: Sequence[Any], workers: int, scheduler: str | None
) -> Iterator[list[dict[str, Any]]]:
    """The rows of each batch of a sweep (:func:`colift.study.point.plan_batch`), planned
    on Dask, as each task completes."""
    if not batches:
        return
    with dask_client(workers, scheduler) as client:
        yield from dask_map(client, plan_batch, spec, batches)
