"""A stage's independent cases in parallel worker processes, results in submission order.

The stages hand :func:`map_ordered` a module-level function and its argument tuples; with ``jobs=1``
it calls them here, in order, without starting a process; otherwise joblib's ``loky`` workers (kept
alive between stages, so each worker imports numba's compiled kernels and pybullet once) run them, BLAS
single-threaded in every worker (the matrices are small: extra BLAS threads only spin and
oversubscribe the cores), and the results come back in the order the tasks were given.  Since every
task is a pure function of its arguments, the stage's artifacts are the same whatever ``jobs`` is.
"""

from __future__ import annotations

import logging
import os
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from joblib import Parallel, delayed, parallel_config
from threadpoolctl import threadpool_limits

from pipeline.runtime.progress import progress

#: Whether this process has started its worker processes (a parallel :func:`map_ordered`): they stay
#: alive, so later work can be handed to one without paying a start-up.
_workers_started = False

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
    global _workers_started
    _workers_started = True
    with parallel_config(backend="loky", inner_max_num_threads=1):
        runner = Parallel(n_jobs=min(jobs, len(tasks)), return_as="generator")
        return list(progress(runner(delayed(_single_threaded)(fn, *task) for task in tasks), **bar))


def workers_started() -> bool:
    """Whether a parallel :func:`map_ordered` of this process has started the worker processes."""
    return _workers_started


class _Collect(logging.Handler):
    """Keeps a worker's log records, formatted, to be handled again in the parent."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        record.msg, record.args = record.getMessage(), None  # plain, so it pickles
        record.exc_info = record.exc_text = None
        self.records.append(record)


def _logged(
    level: int, fn: Callable[..., Any], *args: Any
) -> tuple[list[logging.LogRecord], Any, BaseException | None]:
    """``fn(*args)`` in a worker, with what it logs (and warns) at ``level`` or above kept."""
    root, handler = logging.getLogger(), _Collect()
    previous = root.level
    root.addHandler(handler)
    root.setLevel(level)
    logging.captureWarnings(True)
    try:
        with threadpool_limits(limits=1):
            return handler.records, fn(*args), None
    except Exception as exc:  # handed to the parent with the records logged before it
        exc.add_note(f"(in worker process {os.getpid()})\n{traceback.format_exc()}")
        return handler.records, None, exc
    finally:
        root.removeHandler(handler)
        root.setLevel(previous)


class Detached:
    """A call running in one of the worker processes; :meth:`result` waits for it."""

    def __init__(self, outputs: Iterator[Any]) -> None:
        self._outputs: Iterator[Any] | None = outputs
        self._value: tuple[Any, BaseException | None] = (None, None)

    def result(self) -> Any:
        """The call's value, once it has returned; what it logged is logged here first (records of
        the worker, handled by this process's loggers); what it raised is raised here."""
        if self._outputs is not None:
            records, value, error = next(self._outputs)
            self._outputs = None
            for record in records:
                logging.getLogger(record.name).handle(record)
            self._value = (value, error)
        value, error = self._value
        if error is not None:
            raise error
        return value


def detach(fn: Callable[..., Any], *args: Any, jobs: int) -> Detached:
    """Start ``fn(*args)`` in one of the (started) worker processes and return at once.

    ``fn`` is a module-level function; the pool is the one :func:`map_ordered` uses with ``jobs``
    workers, so a started pool is reused, not restarted.
    """
    level = logging.getLogger().getEffectiveLevel()
    with parallel_config(backend="loky", inner_max_num_threads=1):
        # joblib dispatches the task before it returns the generator; the result is read on demand
        outputs = Parallel(n_jobs=jobs, return_as="generator")([delayed(_logged)(level, fn, *args)])
    return Detached(iter(outputs))
