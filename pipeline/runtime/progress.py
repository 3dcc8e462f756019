"""Progress bars for the loops a user waits on (logs, cases, increments, sweep variants)."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from tqdm.auto import tqdm

T = TypeVar("T")


def progress(
    items: Iterable[T], *, desc: str, unit: str = "it", enabled: bool = True, **kwargs
) -> Iterator[T]:
    """``tqdm`` over ``items`` on stderr; silent when disabled or when stderr is not a terminal
    (so the logs of batch jobs and launcher workers are not flooded with carriage returns)."""
    yield from tqdm(
        items, desc=desc, unit=unit, disable=_disabled(enabled), leave=False, file=sys.stderr, **kwargs
    )


def _disabled(enabled: bool) -> bool:
    return not enabled or not sys.stderr.isatty()


def shown(enabled: bool) -> bool:
    """Whether a bar is shown: enabled, and stderr is a terminal (for a library's own ``progress=``)."""
    return not _disabled(enabled)


class SweepProgress:
    """Hydra callback: a bar over the variants of a sweep (``-m``).

    The bar lives in the process that launches the sweep; with the basic launcher every job ends there
    and advances it.  Launchers that run jobs elsewhere (joblib, Ray, SLURM) report per job instead.
    """

    def __init__(self) -> None:
        self._bar: tqdm | None = None
        self._pid = 0

    def on_multirun_start(self, config, **kwargs) -> None:
        import math
        import os

        from hydra.core.override_parser.overrides_parser import OverridesParser

        overrides = OverridesParser.create().parse_overrides(list(config.hydra.overrides.task))
        sizes = [len(list(o.sweep_string_iterator())) for o in overrides if o.is_sweep_override()]
        self._pid = os.getpid()
        self._bar = tqdm(
            total=math.prod(sizes),
            desc="sweep",
            unit="variant",
            leave=True,
            file=sys.stderr,
            disable=_disabled(True),
        )

    def on_job_end(self, config, job_return, **kwargs) -> None:
        import os

        if self._bar is not None and os.getpid() == self._pid:
            self._bar.update(1)

    def on_multirun_end(self, config, **kwargs) -> None:
        if self._bar is not None:
            self._bar.close()

    # Hydra calls these too; nothing to do.
    def on_run_start(self, config, **kwargs) -> None: ...
    def on_run_end(self, config, **kwargs) -> None: ...
    def on_job_start(self, config, **kwargs) -> None: ...
    def on_compose_config(self, config, config_name, overrides) -> None: ...
