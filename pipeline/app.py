"""The application behind ``python -m pipeline``: run the selected stages of one configuration in its
run directory, publish its tables, and rebuild its recording.

The run directory is Hydra's output directory, derived from the experiment and the overrides (see
:mod:`pipeline.runtime.rundir`); ``run_dir=...`` fixes it (DVC does).  ``params_file=params.yaml``
replaces the method sections (``exp data align dmp idmp controller sim``) by those of a composed file,
so that DVC's ``dvc exp run -S`` reaches the code.

The composed configuration is validated (:func:`pipeline.config.validation.validate`) before any stage
runs.  What the user must fix -- a value out of range, bad data, a missing input, or a parameter the
library refuses during a stage (:class:`idmp.ParameterError`) -- is printed as ``error: ...`` with exit
status 2, not a traceback.

A failed run leaves only complete stages: the failed stage's directory is removed, no recording is written
when no stage is complete, and a run directory left with only Hydra's records (``.hydra``, the job log)
is removed -- so nothing adopts, lists or mistakes it for a run.  The error says what was removed.
"""

from __future__ import annotations

import logging
import shutil
import sys
import time
from collections.abc import Collection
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
from pipeline.runtime.parallel import effective_jobs
from pipeline.runtime.rundir import MissingInputError, RunDir, remove_unused_run_dir, stage_keys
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


def log_summary(rd: RunDir) -> None:
    """The run's last log line: where its report is and whether every run kept its envelope (a
    violation must not pass as a "completed" run in a log nobody reads to the end)."""
    if not rd.is_complete("score"):
        return
    line = scores.envelope_summary(scores.read(rd.stage_dir("score") / scores.SCORES))
    report = rd.path / report_contract.REPORT
    where = f"report {report}" if report.exists() else f"scores {rd.path / scores.SCORES}"
    if line is None:
        log.info("summary: %s", where)
    elif line.startswith("every run"):
        log.info("summary: %s; %s", where, line)
    else:
        log.warning("summary: %s; %s", where, line)


def _wrap_up(cfg: DictConfig, rd: RunDir, recording_id: str) -> None:
    """Rebuild the recording of the complete stages and publish (or withdraw) the tables.

    With no stage complete there is nothing to show: no recording is written (an empty one would pass
    for a run's), and a stale one goes.
    """
    try:
        complete = rd.complete_stages()
        if not complete:
            (rd.path / recording.RECORDING).unlink(missing_ok=True)
        elif cfg.record:
            parts = [registry.BY_NAME[n].part(rd.stage_dir(n), cfg) for n in complete]
            recording.write_recording(rd.path, recording_id, parts, name=f"{cfg.exp.name} {rd.path.name}")
    finally:
        publish_results(rd)


def _failure_note(rd: RunDir, discarded: str | None, removed: bool) -> str | None:
    """What a failed run did to its run directory, for the error message; None when it removed nothing."""
    if removed:
        return f"no stage of this run is complete: removed its run directory {rd.path}"
    if discarded is None:
        return None
    complete = rd.complete_stages()
    kept = f"kept the complete stage(s) {', '.join(complete)}" if complete else "no stage there is complete"
    return f"removed the incomplete {discarded}/ from {rd.path}; {kept}"


def execute(
    cfg: DictConfig,
    run_path: Path,
    recording_id: str,
    search: list[Path],
    *,
    in_parallel_sweep: bool = False,
    records: Collection[str] = (),
    notes: list[str] | None = None,
) -> list[str]:
    """Run the selected stages in ``run_path``; always rebuild the recording of what is complete.

    The stages run their cases in ``jobs`` processes (:func:`pipeline.runtime.parallel.effective_jobs`: one
    inside a sweep whose launcher runs the variants in parallel).

    When a stage fails (or is interrupted), its directory is removed and ``run_path`` too if nothing but
    ``records`` (the launcher's files) is left in it; what was removed is logged and appended to ``notes``
    (for the caller's error message: the exception itself is left as it was raised).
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
    running: str | None = None  # the stage whose outputs an exception interrupts
    try:
        for name in names:
            for need, source in rd.ensure_inputs(name, search):
                log.info("%s: adopted up-to-date artifacts of %s from %s", name, need, source)
            running, started = name, time.time()
            try:
                registry.run_stage(registry.BY_NAME[name], rd, cfg, bool(cfg.progress), jobs)
            except ParameterError as exc:  # a value the library refuses that validation let through
                raise ConfigError(f"{name}: {exc}") from exc
            running = None  # complete: its marker is written, nothing of it is to be discarded
            log.info("%s: done in %.2f s", name, time.time() - started)
            if name == "score":  # a session of a stored skill saves its next version once scored
                skill_session.publish(rd, cfg)
    except BaseException:
        # What the failed stage wrote has no marker, so nothing reads it: it goes, as does a run
        # directory left with nothing complete, so no half-made run stays behind to look like one.
        discarded = running if running is not None and rd.discard_incomplete(running) else None
        _wrap_up(cfg, rd, recording_id)
        note = _failure_note(rd, discarded, remove_unused_run_dir(run_path, records))
        if note:
            log.warning("%s", note)
            if notes is not None:
                notes.append(note)
        raise
    _wrap_up(cfg, rd, recording_id)
    log_summary(rd)
    return names


def search_roots(cfg: DictConfig, run_path: Path) -> list[Path]:
    """Where up-to-date artifacts of earlier stages may already exist (sibling variants)."""
    if not cfg.adopt:
        return []
    unique: list[Path] = []
    for root in (run_path.parent, Path(cfg.run_root) / cfg.exp.name):
        if root.resolve() not in [u.resolve() for u in unique]:
            unique.append(root)
    return unique


def _launcher_records(hc: DictConfig) -> tuple[str, ...]:
    """The files Hydra writes into a run directory before any stage runs: its config record
    (``.hydra``) and the job log (``pipeline.log``); on their own they are no run."""
    return (*([hc.output_subdir] if hc.output_subdir else []), f"{hc.job.name}.log")


def main(cfg: DictConfig) -> None:
    """Everything ``python -m pipeline`` does once Hydra has composed ``cfg``."""
    hc = HydraConfig.get()
    # Library warnings (a degenerate goal, a salvaged truncated log) belong in the job log too.
    logging.captureWarnings(True)
    multirun = hc.mode == RunMode.MULTIRUN
    output = Path(hc.runtime.output_dir)
    records = _launcher_records(hc)
    notes: list[str] = []  # what a failure removed, said after the error
    try:
        try:
            if cfg.params_file:
                cfg = load_params(cfg, cfg.params_file)
            config_checks.validate(cfg)
            cfg = skill_session.resolve(cfg, list(hc.overrides.task))
            if multirun and cfg.run_dir:
                raise ConfigError("run_dir fixes one directory; a sweep needs one per variant: drop run_dir")
            run_path = Path(cfg.run_dir) if cfg.run_dir else output
            # The basic launcher runs a sweep's variants one after the other; any other runs them at once.
            parallel_sweep = multirun and not str(hc.launcher._target_).endswith("BasicLauncher")
            # Hydra's records are in its output directory: only there are they the launcher's.
            same = run_path.resolve() == output.resolve()
            with threadpool_limits(limits=cfg.threads):
                execute(
                    cfg,
                    run_path,
                    str(run_path),
                    search_roots(cfg, run_path),
                    in_parallel_sweep=parallel_sweep,
                    records=records if same else (),
                    notes=notes,
                )
        except BaseException:
            # Refused before any stage (a value out of range, say): Hydra's records alone are no run.
            # (After a stage failed, execute has already cleaned up and said so.)
            if remove_unused_run_dir(output, records):
                notes.append(f"no stage of this run is complete: removed its run directory {output}")
                log.warning("%s", notes[-1])  # in a sweep, only the log says it
            raise
    except (MissingInputError, DataError, ConfigError) as exc:
        if multirun:
            raise  # the launcher reports the failed variant
        # A clean message and a non-zero exit, not a traceback: these are the user's to fix.
        print(f"error: {exc}", file=sys.stderr)
        for note in notes:
            print(note, file=sys.stderr)
        sys.exit(2)
