"""A run as one session in a stored skill's life: what it takes from the store, and what it saves there.

``skill=NAME`` (or ``NAME@vK``) on the command line makes the run a session of that skill
(:mod:`pipeline.skills.store`):

* :func:`resolve`, before any stage runs: the version grown from (the latest, or ``vK``) is fixed in
  ``skills.name`` / ``skills.version``, and every method setting -- the ``dmp``, ``idmp`` and
  ``controller`` sections -- is taken from the stored version's composed config, so a skill keeps
  its kernels, scaling, seeds and gains whatever this run's config says; an override of one on the
  command line that differs is reported, and not used.  A name not in the store is created.
* :func:`publish`, once ``score`` has run: the next version is saved -- the grown skill (or, when
  creating, the base DMP as ``v1``), the incremental controller's network after the run, the scores
  and the lineage (parent, logs with their sha256, demonstrations, composed config, commit).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from pipeline.contracts import demos as demos_contract
from pipeline.contracts import models, runs, scores
from pipeline.contracts import plan as plan_contract
from pipeline.logs.sources import expand
from pipeline.runtime.errors import ConfigError
from pipeline.runtime.rundir import RunDir
from pipeline.skills.store import SkillStore, StoredVersion, log_record, parse_ref

log = logging.getLogger(__name__)

#: The sections a stored skill carries into every session that grows it: the primitive's and the growth's
#: settings, and the adaptive controller's (its network's widths and gains), not which controllers run.
SKILL_SECTIONS = ("dmp", "idmp", "controller.envelope", "controller.nn")


def resolve(cfg: DictConfig, overrides: list[str]) -> DictConfig:
    """``cfg`` with ``skills.name``/``skills.version`` fixed and the stored method settings in place.

    Parameters
    ----------
    cfg : DictConfig
        The composed config; ``cfg.skill`` is ``NAME`` or ``NAME@vK`` (or None: returned as is).
    overrides : list of str
        The command line's overrides (Hydra's ``overrides.task``): the settings the user chose.
    """
    if not cfg.skill:
        return cfg
    try:
        ref = parse_ref(str(cfg.skill))
    except ValueError as exc:
        raise ConfigError(f"skill={cfg.skill}: {exc}") from None
    store = SkillStore(cfg.skills.store)
    cfg = cfg.copy()
    OmegaConf.update(cfg, "skills.name", ref.name)
    if ref.version is None and store.latest(ref.name) is None:
        log.info("skill %s is not in %s: this run creates it (v1: the base DMP)", ref.name, store.root)
        return cfg
    stored = store.get(ref)
    OmegaConf.update(cfg, "skills.version", stored.version)
    learnt = stored.lineage.get("config", {})
    for section in SKILL_SECTIONS:
        theirs = _get(learnt, section)
        if theirs is None:
            continue
        for key, value in _differing(OmegaConf.select(cfg, section), theirs, section, overrides):
            log.warning(
                "%s=%s is not used: skill %s was learnt with %s=%s, and keeps its method settings",
                key,
                value,
                stored.ref,
                key,
                _get(theirs, key[len(section) + 1 :]),
            )
        OmegaConf.update(cfg, section, OmegaConf.merge(OmegaConf.select(cfg, section), theirs), merge=False)
    log.info("skill %s: growing version %d (%s)", ref.name, stored.version, stored.directory)
    return cfg


def _get(node: Any, dotted: str) -> Any:
    """``node[a][b]...`` for ``"a.b..."``; None where a key is missing."""
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _differing(
    current: DictConfig, learnt: dict, section: str, overrides: list[str]
) -> list[tuple[str, Any]]:
    """The command-line overrides inside ``section`` whose value is not the stored skill's."""
    mine_all = OmegaConf.to_container(current, resolve=True, enum_to_str=True)
    out = []
    for item in overrides:
        key = item.split("=", 1)[0].lstrip("+~")
        if not key.startswith(section + "."):
            continue
        inner = key[len(section) + 1 :]
        mine, theirs = _get(mine_all, inner), _get(learnt, inner)
        if theirs is not None and str(mine) != str(theirs):
            out.append((key, mine))
    return out


def publish(rd: RunDir, cfg: DictConfig) -> StoredVersion | None:
    """Save the run as the next version of ``skills.name`` (needs ``score`` complete); None if no skill."""
    if not cfg.skills.name or not rd.is_complete("score"):
        return None
    plan = plan_contract.load_plan(rd.stage_dir("align"))
    if plan.creates_skill:
        stage, case = "fit_dmp", plan.tasks[0].case
    else:
        stage, case = "grow_idmp", plan.tasks[-1].case  # the chain's last skill holds every state
    model = rd.stage_dir(stage) / models.load_index(rd.stage_dir(stage)).file(case)
    network = rd.stage_dir("simulate") / runs.NETWORK
    demos = demos_contract.load(rd.stage_dir("ingest"))
    lineage = {
        "logs": [log_record(f) for r in expand(cfg.data.files) for f in _log_files(r.path)],
        "demos": [{"case": d.source, "index": int(d.index)} for d in demos],
        "config": OmegaConf.to_container(cfg, resolve=True, enum_to_str=True),
        "run": str(rd.path),
        "arm": "pipeline/sim/phantom.urdf (PHANToM 1.5 parameters)",
        "scene": str(cfg.sim.scene),
        "cases": [t.case for t in plan.tasks],
    }
    saved = SkillStore(cfg.skills.store).save(
        str(cfg.skills.name),
        model=model,
        lineage=lineage,
        network=network if network.exists() else None,
        scores=rd.stage_dir("score") / scores.SCORES,
        parent=plan.skill_version,
    )
    log.info("skill %s saved (parent %s): %s", saved.ref, plan.skill_version, saved.directory)
    return saved


def _log_files(path: Path) -> list[Path]:
    """The files of a recording (a rosbag2 directory's splits, or the file itself)."""
    return sorted(p for p in path.iterdir() if p.is_file()) if path.is_dir() else [path]
