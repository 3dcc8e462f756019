"""The application behind ``python -m pipeline``: run the selected stages of one configuration in its
run directory, publish its tables, and rebuild its recording.

The run directory is Hydra's output directory, derived from the experiment and the overrides (see
:mod:`pipeline.runtime.rundir`); ``run_dir=...`` fixes it (DVC does).  ``params_file=params.yaml`` replaces
the
method sections (``exp data align dmp idmp controller sim``) by those of a composed file, so that
DVC's ``dvc exp run -S`` reaches the code.

The composed configuration is validated (:func:`pipeline.config.validation.validate`) before any stage
runs.  What the user must fix -- a value out of range, bad data, a missing input, or a parameter the
library refuses during a stage (:class:`idmp.ParameterError`) -- is printed as ``error: ...`` with exit
status 2, not a traceback.
"""

from __future__ import annotations

import logging
import shutil
import sys
import time
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException
from threadpoolctl import threadpool_limits

from idmp.errors import ParameterError
from pipeline import config, registry
from pipeline.config import validation as config_checks
from pipeline.contracts import report as report_contract
from pipeline.contracts import scores
from pipeline.report.markdown import relocate
from pipeline.runtime import artifacts
from pipeline.runtime.errors import ConfigError, DataError
from pipeline.runtime.parallel import detach, effective_jobs, workers_started
from pipeline.runtime.rundir import MissingInputError, RunDir, stage_keys
from pipeline.skills import session as skill_session
from pipeline.viz import recording

__all__ = ["ConfigError", "execute", "load_params", "main", "publish_results", "search_roots"]

log = logging.getLogger("pipeline")


def load_params(cfg: DictConfig, path: str) -> DictConfig:
    """``cfg`` with its method sections taken from a composed ``params.yaml``, validated by the schema."""
    loaded = OmegaConf.load(path)
    missing = [k for k in config.METHOD_SECTIONS if k not in loaded]
    if missing:
        raise ConfigError(f"{path} lacks the section(s) {missing}: is it a params.yaml composed from conf/?")
    method = {k: loaded[k] for k in config.METHOD_SECTIONS}
    schema = OmegaConf.structured(config.Config)
    control = {k: cfg[k] for k in cfg if k not in config.METHOD_SECTIONS}
    try:
        return OmegaConf.merge(schema, control, method)
    except OmegaConfBaseException as exc:  # a key or type the schema refuses
        raise ConfigError(f"{path}: {exc}") from None


def publish_results(rd: RunDir) -> None:
    """Expose the score stage's tables and the report at the run directory's top level (DVC metrics,
    compare) -- or withdraw them when their stage is not complete, so no stale table outlives the
    artifacts it scored."""
    complete = rd.is_complete("score")
    for name in (scores.SCORES, scores.METRICS):
        src, dst = rd.stage_dir("score") / name, rd.path / name
        if complete:
            artifacts.write_with(dst, lambda tmp, src=src: shutil.copyfile(src, tmp))
        else:
            dst.unlink(missing_ok=True)
    dst = rd.path / report_contract.REPORT
    if not rd.is_complete("report"):
        dst.unlink(missing_ok=True)
        return
    text = (rd.stage_dir("report") / report_contract.REPORT).read_text(encoding="utf-8")
    artifacts.save_text(dst, relocate(text, "report/"))


def execute(
    cfg: DictConfig, run_path: Path, recording_id: str, search: list[Path], *, in_parallel_sweep: bool = False
) -> list[str]:
    """Run the selected stages in ``run_path``; always rebuild the recording of what is complete.

    The stages run their cases in ``jobs`` processes (:func:`pipeline.runtime.parallel.effective_jobs`: one
    inside a sweep whose launcher runs the variants in parallel).  Once they have started those
    processes, a last stage that does not use them (``report``) runs in one of them while the
    recording of the others is written here; what it logs is logged here and what it raises is
    raised once the recording (without its tab) is written.
    """
    try:
        names = registry.select(
            OmegaConf.to_object(cfg.stage) if OmegaConf.is_config(cfg.stage) else cfg.stage
        )
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    try:
        jobs = effective_jobs(cfg.jobs, in_parallel_sweep=in_parallel_sweep)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    rd = RunDir(run_path, registry.specs(), stage_keys(cfg, registry.specs()))
    run_path.mkdir(parents=True, exist_ok=True)
    log.info("run dir %s: stages %s", run_path, ",".join(names))
    detached: _DetachedStage | None = None
    try:
        for name in names:
            for need, source in rd.ensure_inputs(name, search):
                log.info("%s: adopted up-to-date artifacts of %s from %s", name, need, source)
            if name == names[-1] and _may_detach(registry.BY_NAME[name], cfg, jobs):
                # The recording of the stages before it is written meanwhile, here.
                detached = _DetachedStage(name, rd, cfg, jobs)
                break
            started = time.time()
            try:
                registry.run_stage(registry.BY_NAME[name], rd, cfg, bool(cfg.progress), jobs)
            except ParameterError as exc:  # a value the library refuses that validation let through
                raise ConfigError(f"{name}: {exc}") from exc
            log.info("%s: done in %.2f s", name, time.time() - started)
            if name == "score":  # a session of a stored skill saves its next version once scored
                skill_session.publish(rd, cfg)
    finally:
        try:
            if cfg.record:
                late = detached.name if detached is not None else None
                parts = [_part(rd, n, cfg) for n in rd.complete_stages() if n != late]
                then = detached.finish if detached is not None else None
                recording.write_recording(
                    run_path, recording_id, parts, name=f"{cfg.exp.name} {run_path.name}", then=then
                )
        finally:
            failure = detached.failure() if detached is not None else None
            publish_results(rd)
    if failure is not None:
        raise failure
    return names


def _part(rd: RunDir, name: str, cfg: DictConfig) -> recording.Part:
    return registry.BY_NAME[name].part(rd.stage_dir(name), cfg)


def _may_detach(stage: registry.Stage, cfg: DictConfig, jobs: int) -> bool:
    """Whether the last stage runs in a worker process while the recording is written: only with the
    workers already started by this run (starting them costs more than the overlap saves), a
    recording to write, and a stage that does not use the workers itself."""
    return bool(cfg.record) and jobs > 1 and not stage.uses_workers and workers_started()


class _DetachedStage:
    """The last stage of a run, running in a worker process (:func:`pipeline.runtime.parallel.detach`)."""

    def __init__(self, name: str, rd: RunDir, cfg: DictConfig, jobs: int) -> None:
        self.name, self.rd, self.cfg, self.started = name, rd, cfg, time.time()
        self._call = detach(registry.run_named_stage, name, rd, cfg, bool(cfg.progress), jobs=jobs)
        self._error: BaseException | None = None
        self._joined = False

    def _join(self) -> None:
        if self._joined:
            return
        self._joined = True
        try:
            self._call.result()
        except ParameterError as exc:
            self._error = ConfigError(f"{self.name}: {exc}")
        except Exception as exc:  # raised once the recording of the rest is written
            self._error = exc
        else:
            log.info("%s: done in %.2f s", self.name, time.time() - self.started)

    def finish(self) -> list[recording.Part]:
        """Wait for the stage; its part of the recording if it completed."""
        self._join()
        return [_part(self.rd, self.name, self.cfg)] if self.rd.is_complete(self.name) else []

    def failure(self) -> BaseException | None:
        """Wait for the stage; what it raised, if it failed."""
        self._join()
        return self._error


def search_roots(cfg: DictConfig, run_path: Path) -> list[Path]:
    """Where up-to-date artifacts of earlier stages may already exist (sibling variants)."""
    if not cfg.adopt:
        return []
    unique: list[Path] = []
    for root in (run_path.parent, Path(cfg.run_root) / cfg.exp.name):
        if root.resolve() not in [u.resolve() for u in unique]:
            unique.append(root)
    return unique


def main(cfg: DictConfig) -> None:
    """Everything ``python -m pipeline`` does once Hydra has composed ``cfg``."""
    hc = HydraConfig.get()
    # Library warnings (a degenerate goal, a salvaged truncated log) belong in the job log too.
    logging.captureWarnings(True)
    multirun = hc.mode == RunMode.MULTIRUN
    try:
        if cfg.params_file:
            cfg = load_params(cfg, cfg.params_file)
        config_checks.validate(cfg)
        cfg = skill_session.resolve(cfg, list(hc.overrides.task))
        if multirun and cfg.run_dir:
            raise ConfigError("run_dir fixes one directory; a sweep needs one per variant: drop run_dir")
        run_path = Path(cfg.run_dir) if cfg.run_dir else Path(hc.runtime.output_dir)
        # The basic launcher runs a sweep's variants one after the other; any other runs them at once.
        parallel_sweep = multirun and not str(hc.launcher._target_).endswith("BasicLauncher")
        with threadpool_limits(limits=cfg.threads):
            execute(
                cfg, run_path, str(run_path), search_roots(cfg, run_path), in_parallel_sweep=parallel_sweep
            )
    except (MissingInputError, DataError, ConfigError) as exc:
        if multirun:
            raise  # the launcher reports the failed variant
        # A clean message and a non-zero exit, not a traceback: these are the user's to fix.
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
