"""A skill's life as sessions against the store (pipeline.skills.session): experiment 3's chain 1 -> 2 -> 3
blocks run as three separate runs equals the in-run chain; every earlier state is in the last version;
warm starts from the stored network beat starting from scratch; two grows at once both end as versions;
a method setting given against the stored skill's is reported and not used."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import rerun.chunk as rrc
from numpy.testing import assert_allclose, assert_array_equal

import idmp
from pipeline.contracts import plan as plan_contract
from pipeline.contracts import rollouts
from pipeline.datagen.touch_bag import write_touch_bag
from pipeline.skills.store import SkillStore
from pipeline.stages import fit_dmp, grow_idmp
from tests.conftest import REPO, env

pytestmark = pytest.mark.slow

FAST = ["record=false", "progress=false"]


def _run(root: Path, *overrides: str, check: bool = True) -> subprocess.CompletedProcess:
    args = [sys.executable, "-m", "pipeline", f"run_root={root / 'runs'}", f"skills.store={root / 'skills'}"]
    proc = subprocess.run(
        [*args, *FAST, *overrides], cwd=REPO, env=env(), capture_output=True, text=True, timeout=900
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"{overrides} failed:\n{proc.stderr[-4000:]}")
    return proc


def _session(root: Path, k: int, *extra: str) -> subprocess.CompletedProcess:
    return _run(
        root,
        "experiment=grow_obstacle",
        "skill=obstacle",
        f"data.files=[data/obstacle/blocks_{k}.mcap]",
        *extra,
    )


def _run_dir(root: Path, text: str = "") -> Path:
    """The one run directory under ``root`` whose overrides mention ``text`` (long overrides are
    shortened in directory names, so the overrides file is what is matched)."""
    (d,) = [
        p
        for p in (root / "runs").glob("*/*")
        if (p / ".hydra" / "overrides.yaml").exists()
        and text in (p / ".hydra" / "overrides.yaml").read_text()
    ]
    return d


@pytest.fixture(scope="module")
def sessions(tmp_path_factory) -> Path:
    """The three sessions, simulated (the store's network carried from one to the next)."""
    root = tmp_path_factory.mktemp("sessions")
    for k in (1, 2, 3):
        _session(root, k)
    return root


def test_three_sessions_equal_the_in_run_chain(sessions: Path, tmp_path: Path) -> None:
    _run(tmp_path, "experiment=obstacle", "sim.enabled=false")
    chain_dir = _run_dir(tmp_path) / "grow_idmp"
    store = SkillStore(sessions / "skills")
    assert store.versions("obstacle") == [1, 2, 3]
    v1, v2, v3 = (store.get("obstacle", k) for k in (1, 2, 3))
    assert (v1.parent, v2.parent, v3.parent) == (None, 1, 2)
    assert isinstance(v1.model(), idmp.DMP) and not isinstance(v1.model(), idmp.IDMP)
    chain = idmp.load(chain_dir / "skills" / "blocks_3.idmp.npz")
    grown = v3.model()
    assert grown.n_increments_ == chain.n_increments_ > 0
    t = np.linspace(0.0, 2.5, 400)
    for m in range(chain.n_increments_ + 1):  # every transition state
        assert_allclose(grown.at(m).rollout(t), chain.at(m).rollout(t), rtol=0, atol=1e-9)
    # the session's rollouts (every state at the 3-block demonstration) equal the in-run chain's
    session_dir = _run_dir(sessions, "blocks_3") / "grow_idmp"
    mine = {r.case: r for r in rollouts.load(session_dir) if r.grown}
    theirs = {r.case: r for r in rollouts.load(chain_dir) if r.grown}
    assert_allclose(mine["blocks_3"].history, theirs["blocks_3"].history, rtol=0, atol=1e-9)
    # every earlier version is in the last, bit for bit: v1's DMP is state 0, v2's states the first ones
    assert_array_equal(grown.at(0).rollout(t), v1.model().rollout(t))
    two = v2.model()
    for m in range(two.n_increments_ + 1):
        assert_array_equal(grown.at(m).rollout(t), two.at(m).rollout(t))


def test_warm_starts_beat_scratch_on_the_executed_targets(sessions: Path) -> None:
    """The incremental controller started from the stored network against one started empty, on every
    target executed in sessions 2 and 3: lower first-second tracking error on >= 80 %, envelope kept."""
    lower, total = 0, 0
    for k in (2, 3):
        scores = pd.read_csv(_run_dir(sessions, f"blocks_{k}") / "scores.csv")
        targets = scores[scores.case.str.contains("_t")]
        first = targets[targets.metric == "first_second_rmse_m"].pivot(
            index="case", columns="method", values="value"
        )
        lower += int((first["incremental_nn"] < first["incremental_nn_scratch"]).sum())
        total += len(first)
        violations = targets[(targets.metric == "envelope_violations") & (targets.method == "incremental_nn")]
        assert violations.value.sum() == 0
    assert total == 18 and lower >= 0.8 * total, f"{lower} of {total}"


def test_a_different_method_setting_is_reported_and_not_used(sessions: Path, tmp_path: Path) -> None:
    root = tmp_path
    shutil.copytree(sessions / "skills", root / "skills")
    proc = _session(root, 2, "dmp.n_kernels=7", "sim.enabled=false")
    assert (
        "dmp.n_kernels=7 is not used: skill obstacle@v3 was learnt with dmp.n_kernels="
        in proc.stdout + proc.stderr
    )
    store = SkillStore(root / "skills")
    v4 = store.get("obstacle", 4)
    assert (
        v4.lineage["config"]["dmp"]["n_kernels"]
        == store.get("obstacle", 3).lineage["config"]["dmp"]["n_kernels"]
    )


def test_two_grows_at_once_both_end_as_versions(sessions: Path, tmp_path: Path) -> None:
    shutil.copytree(sessions / "skills", tmp_path / "skills")
    args = [
        sys.executable,
        "-m",
        "pipeline",
        f"skills.store={tmp_path / 'skills'}",
        *FAST,
        "sim.enabled=false",
    ]
    procs = [
        subprocess.Popen(
            [
                *args,
                f"run_root={tmp_path / f'runs{k}'}",
                "experiment=grow_obstacle",
                "skill=obstacle@v1",
                f"data.files=[data/obstacle/blocks_{k}.mcap]",
            ],
            cwd=REPO,
            env=env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for k in (2, 3)
    ]
    outs = [p.communicate(timeout=900) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1][-2000:] for o in outs]
    store = SkillStore(tmp_path / "skills")
    assert store.versions("obstacle") == [1, 2, 3, 4, 5]
    new = [store.get("obstacle", k) for k in (4, 5)]
    assert {v.parent for v in new} == {1}
    assert sorted(v.lineage["cases"][0] for v in new) == ["blocks_2", "blocks_3"]
    for v in new:
        assert v.model().n_increments_ > 0


def test_the_recording_of_a_grow_run_shows_the_lineage(sessions: Path, tmp_path: Path) -> None:
    """Growing v3: the versions on a ``version`` timeline (network size, first-second error, increments),
    and every transition state since v1 on ``increment``, as one growth across the sessions."""
    shutil.copytree(sessions / "skills", tmp_path / "skills")
    proc = _run(
        tmp_path,
        "experiment=grow_obstacle",
        "skill=obstacle@v3",
        "data.files=[data/obstacle/blocks_3.mcap]",
        "sim.enabled=false",
        "record=true",
    )
    assert proc.returncode == 0
    run_dir = _run_dir(tmp_path, "blocks_3")
    chunks: dict[str, list] = {}
    for chunk in rrc.RrdReader(run_dir / "recording.rrd").stream().collect().stream():
        chunks.setdefault(chunk.entity_path, []).append(chunk)
    store = SkillStore(tmp_path / "skills")
    lineage = fit_dmp.lineage_entity("centres")
    centres = [c.to_record_batch().to_pydict() for c in chunks[lineage]]
    assert "version" in chunks[lineage][0].timeline_names
    assert [v for batch in centres for v in batch["version"]] == [1, 2, 3]
    values = [s[0] for batch in centres for s in batch["Scalars:scalars"]]
    assert values[1:] == [len(store.get("obstacle", k).network()["centres"]) for k in (2, 3)]
    # the grown skill's rollout at every state m = 0 .. M, M spanning the three sessions' increments
    rollout = chunks[f"{grow_idmp.case_entity('blocks_3')}/rollout"]
    m = sorted({v for c in rollout for v in c.to_record_batch().to_pydict().get("increment", [])})
    assert (
        m[-1]
        == store.get("obstacle", 4).model().n_increments_
        > store.get("obstacle", 3).model().n_increments_
    )


def test_ones_own_bags_a_session_a_day(tmp_path: Path) -> None:
    """The README's workflow on two Touch bags (pipeline.datagen.touch_bag): v1 created from Monday's, grown
    on
    Tuesday's with the stored network as the controller's start."""
    for day, shape in (("monday", "Angle"), ("tuesday", "Sshape")):
        write_touch_bag(tmp_path / "recordings" / day, shape)
    for day in ("monday", "tuesday"):
        _run(
            tmp_path,
            "experiment=grow",
            "skill=writing",
            f"data.files=[{tmp_path}/recordings/{day}]",
            "data.button_field=grey_button",
        )
    store = SkillStore(tmp_path / "skills")
    v1, v2 = store.get("writing", 1), store.get("writing", 2)
    assert v2.parent == 1 and v2.model().n_increments_ > 0 and isinstance(v1.model(), idmp.DMP)
    assert [log["path"].rsplit("/", 1)[-1] for log in v2.lineage["logs"]] == ["metadata.yaml", "tuesday.mcap"]
    assert all(len(log["sha256"]) == 64 for log in v2.lineage["logs"])
    summary = json.loads((_run_dir(tmp_path, "tuesday") / "simulate" / "summary.json").read_text())
    first = next(r for r in summary["runs"] if r["controller"] == "incremental_nn")
    assert first["reused_from"] == "stored skill"


def test_a_session_adds_a_style_to_a_stored_multi_style_skill(tmp_path: Path) -> None:
    """experiment=grow_letters: v1 the DMP of 'a', v2 grown to style w, v3 with style z added
    (``skills.style`` names it): w's states stay bit for bit, and z's equal growing w and z together."""
    for letter, extra in (("a", []), ("w", []), ("z", ["skills.style=zed"])):
        _run(
            tmp_path,
            "experiment=grow_letters",
            "skill=letters",
            f"data.files=[data/letters/{letter}.mcap]",
            "sim.enabled=false",
            *extra,
        )
    store = SkillStore(tmp_path / "skills")
    v1, v2, v3 = (store.get("letters", k).model() for k in (1, 2, 3))
    assert v2.styles_ == ["w"] and v3.styles_ == ["w", "zed"]
    t = np.linspace(0.0, 3.0, 300)
    for m in range(v2.n_increments_ + 1):
        assert_array_equal(v3.style("w", m).rollout(t), v2.style("w", m).rollout(t))
    aligned = {}
    for letter in ("w", "z"):
        (demo,) = [
            d
            for d in plan_contract.load_aligned(
                _run_dir(tmp_path, f"letters/{letter}.mcap") / "align"
            ).values()
            if d.source == letter and d.index == 0
        ]
        aligned[letter] = demo
    together = idmp.IDMP(v1, max_increments=v2.n_increments_, tol=None, seed=v2.seed).fit_styles(
        {k: d.t for k, d in aligned.items()},
        {k: d.x for k, d in aligned.items()},
        {k: d.xd for k, d in aligned.items()},
        {k: d.xdd for k, d in aligned.items()},
    )
    for m in range(1, v3.n_increments_ + 1):
        assert_allclose(v3.style("zed", m).rollout(t), together.style("z", m).rollout(t), rtol=0, atol=1e-9)
