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
from pipeline.runtime.parallel import effective_jobs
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


def execute(
    cfg: DictConfig, run_path: Path, recording_id: str, search: list[Path], *, in_parallel_sweep: bool = False
) -> list[str]:
    """Run the selected stages in ``run_path``; always rebuild the recording of what is complete.

    The stages run their cases in ``jobs`` processes (:func:`pipeline.runtime.parallel.effective_jobs`: one
    inside a sweep whose launcher runs the variants in parallel).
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
    try:
        for name in names:
            for need, source in rd.ensure_inputs(name, search):
                log.info("%s: adopted up-to-date artifacts of %s from %s", name, need, source)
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
                parts = [registry.BY_NAME[n].part(rd.stage_dir(n), cfg) for n in rd.complete_stages()]
                recording.write_recording(
                    run_path, recording_id, parts, name=f"{cfg.exp.name} {run_path.name}"
                )
        finally:
            publish_results(rd)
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
