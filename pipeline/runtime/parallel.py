"""A stage's independent cases in parallel worker processes, results in submission order.

The stages hand :func:`map_ordered` a module-level function and its argument tuples; with ``jobs=1``
it calls them here, in order, without starting a process; otherwise joblib's ``loky`` workers (kept
alive between stages, so each worker imports numba's compiled kernels and pybullet once) run them, BLAS
single-threaded in every worker (the matrices are small: extra BLAS threads only spin and
oversubscribe the cores), and the results come back in the order the tasks were given.  Since every
task is a pure function of its arguments, the stage's artifacts are the same whatever ``jobs`` is.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

from joblib import Parallel, delayed, parallel_config
from threadpoolctl import threadpool_limits

from pipeline.runtime.progress import progress

#: Fewer tasks than this per worker are done here: starting the workers (each imports numpy, numba's
#: kernels, pybullet and rerun: seconds) would cost more than they save.
MIN_TASKS_PER_WORKER = 4


def effective_jobs(requested: int | None, *, in_parallel_sweep: bool) -> int:
    """The number of worker processes: ``requested``, or (None) every core -- but one inside a sweep
    whose launcher already runs the variants in parallel, so the machine is not oversubscribed."""
    if requested is not None:
        if requested < 1:
            raise ValueError(f"jobs must be >= 1 (or null for every core), got {requested}")
        return int(requested)
    return 1 if in_parallel_sweep else max(1, os.cpu_count() or 1)


def _single_threaded(fn: Callable[..., Any], *args: Any) -> Any:
    with threadpool_limits(limits=1):
        return fn(*args)


def map_ordered(
    fn: Callable[..., Any],
    tasks: Sequence[tuple[Any, ...]],
    *,
    jobs: int,
    desc: str,
    unit: str,
    enabled: bool = True,
) -> list[Any]:
    """``[fn(*task) for task in tasks]``, in ``jobs`` processes, with a progress bar over the tasks.

    Parameters
    ----------
    fn : callable
        A module-level function (workers import it by name).
    tasks : sequence of tuples
        The argument tuples, one per task; the results keep their order.
    jobs : int
        Worker processes; 1 (or fewer than :data:`MIN_TASKS_PER_WORKER` tasks per worker) runs every
        task here.
    desc, unit, enabled
        The progress bar (:func:`pipeline.runtime.progress.progress`).
    """
    bar = {"desc": desc, "unit": unit, "enabled": enabled, "total": len(tasks)}
    if jobs <= 1 or len(tasks) < MIN_TASKS_PER_WORKER * jobs:
        return list(progress((fn(*task) for task in tasks), **bar))
    with parallel_config(backend="loky", inner_max_num_threads=1):
        runner = Parallel(n_jobs=min(jobs, len(tasks)), return_as="generator")
        return list(progress(runner(delayed(_single_threaded)(fn, *task) for task in tasks), **bar))
