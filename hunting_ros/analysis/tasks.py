"""
Running many independent tasks: serially, on local processes, or on a Dask cluster.

A task is ``(function, args)`` with plain, picklable arguments (a flat config dict, a
case, speeds), so the same work gives identical results wherever it runs. Sweeps, maps,
continuation and paper-figures all run their points through :func:`run_tasks`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from typing import Any

Task = tuple[Callable, tuple]


def _call(task: Task) -> Any:
    func, args = task
    return func(*args)


def run_tasks(tasks: Sequence[Task], jobs: int = 1, scheduler: Any = None,
              progress: Callable[[int], None] | None = None,
              on_result: Callable[[int, Any], None] | None = None) -> list:
    """Run ``(function, args)`` tasks serially, on ``jobs`` processes or on a Dask
    scheduler (an address or a ``Client``); results in task order. ``progress(n)`` is
    called as tasks finish, and ``on_result(index, result)`` with each result as it comes
    (to keep it at once).
    """
    results: list = [None] * len(tasks)

    def keep(i: int, result: Any) -> None:
        results[i] = result
        if on_result is not None:
            on_result(i, result)
        if progress:
            progress(1)
    if scheduler:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        client = Client(scheduler) if isinstance(scheduler, str) else scheduler
        try:
            futures = client.map(_call, list(tasks), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for future in dask_completed(futures):
                keep(index[future.key], future.result())
        finally:
            if isinstance(scheduler, str):
                client.close()
        return results
    if jobs <= 1 or len(tasks) <= 1:
        for i, task in enumerate(tasks):
            keep(i, _call(task))
        return results
    with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("fork")) as pool:
        futures = {pool.submit(_call, task): i for i, task in enumerate(tasks)}
        for future in as_completed(futures):
            keep(futures[future], future.result())
    return results
