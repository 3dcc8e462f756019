"""The skill store: versions saved atomically and never overwritten, damage refused naming the file,
numbers never reused, two processes saving at once, and the history of a skill."""

from __future__ import annotations

import json
import subprocess
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import idmp
from pipeline.runtime.errors import ConfigError, DataError
from pipeline.skills import history as skill_history
from pipeline.skills.layout import REF_FORM
from pipeline.skills.store import (
    SkillRef,
    SkillStore,
    SkillStoreWarning,
    UnknownSkillError,
    parse_ref,
    read_version,
)
from tests.conftest import PY, REPO, env

T = np.linspace(0.0, 2.0, 400)
X = np.column_stack([np.sin(T), T**2]) * 0.05
BUMP = 0.01 * np.sin(np.pi * T / 2)[:, None] ** 2


def sine_dmp() -> idmp.DMP:
    return idmp.DMP(n_kernels=6).fit(T, X)


def grown(increments: int = 3) -> idmp.IDMP:
    return idmp.IDMP(sine_dmp(), max_increments=increments, tol=None, seed=0).fit(T, X + BUMP)


def network(n: int = 5) -> dict[str, np.ndarray]:
    """An IncrementalRBF.state() of ``n`` centres (6 inputs, 3 joints)."""
    rng = np.random.default_rng(n)
    return {
        "widths": np.full(6, 0.1),
        "centres": rng.normal(size=(n, 6)),
        "weights": rng.normal(size=(n, 3)),
        "add_radius": np.array(1.0),
        "n_original": np.array(0),
    }


def scores_csv(path: Path, first_second_m: float, rmse_m: float) -> Path:
    rows = ["experiment,case,method,metric,value"]
    for case in ("a", "b"):
        rows += [
            f"own,{case},incremental_nn,first_second_rmse_m,{first_second_m!r}",
            f"own,{case},incremental_nn,rmse_m,{rmse_m!r}",
            f"own,{case},pd,first_second_rmse_m,1.0",
        ]
    path.write_text("\n".join(rows) + "\n")
    return path


def lineage(**extra) -> dict:
    return {
        "logs": [{"path": "/data/own/session.mcap", "sha256": "0" * 64}],
        "demos": [{"case": "session", "index": 0}, {"case": "session", "index": 1}],
        "config": {"dmp": {"n_kernels": 6}},
        **extra,
    }


def populated(root: Path, tmp: Path) -> SkillStore:
    """v1 the DMP, v2 grown 3 increments, v3 grown 2 more (with networks and scores)."""
    store = SkillStore(root)
    store.save("sine", model=sine_dmp(), lineage=lineage(), parent=None)
    skill = grown(3)
    s2, s3 = scores_csv(tmp / "s2.csv", 2e-4, 1e-4), scores_csv(tmp / "s3.csv", 1e-4, 5e-5)
    store.save("sine", model=skill, lineage=lineage(), network=network(5), scores=s2, parent=1)
    skill.max_increments = 2  # Algorithm 1 continued: 2 more increments towards a new target
    skill.fit(T, X - BUMP)
    store.save("sine", model=skill, lineage=lineage(), network=network(8), scores=s3, parent=2)
    return store


# -- references ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "text, ref",
    [
        ("obstacle", SkillRef("obstacle", None)),
        ("obstacle@v2", SkillRef("obstacle", 2)),
        ("a.b-c_1@v10", SkillRef("a.b-c_1", 10)),
        ("x.", SkillRef("x.", None)),
    ],
)
def test_parse_ref_reads_names_and_versions(text: str, ref: SkillRef) -> None:
    assert parse_ref(text) == ref
    assert str(ref) == text


@pytest.mark.parametrize(
    "text",
    ["", ".hidden", "a b", "a/b", "obstacle@", "obstacle@2", "obstacle@v0", "obstacle@v01", "o@v2@v3", "é"],
)
def test_parse_ref_refuses_bad_text_naming_it_and_the_form(text: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_ref(text)
    assert repr(text) in str(err.value) and "NAME@vK" in str(err.value)


# -- saving and reading -------------------------------------------------------------------------------
def test_round_trip_rolls_out_bit_for_bit(tmp_path: Path) -> None:
    store = SkillStore(tmp_path / "skills")
    dmp, skill = sine_dmp(), grown(3)
    v1 = store.save("sine", model=dmp, lineage=lineage(), parent=None)
    v2 = store.save("sine", model=skill, lineage=lineage(arm="phantom"), network=network(), parent=1)
    assert (v1.version, v2.version) == (1, 2)
    assert store.versions("sine") == [1, 2] and store.latest("sine") == 2 and store.names() == ["sine"]
    got1, got2 = store.get("sine@v1"), store.get("sine")
    assert got2.version == 2 and got1.parent is None and got2.parent == 1
    assert_array_equal(got1.model().rollout(T), dmp.rollout(T))
    loaded = got2.model()
    assert isinstance(loaded, idmp.IDMP) and loaded.n_increments_ == 3
    assert_array_equal(loaded.rollout(T), skill.rollout(T))
    assert_array_equal(loaded.rollout(T, g=X[-1] + 0.01), skill.rollout(T, g=X[-1] + 0.01))
    for key, value in network().items():
        assert_array_equal(got2.network()[key], value)
    assert got1.network() is None and got1.scores_path is None
    lin = got2.lineage
    assert lin["name"] == "sine" and lin["version"] == 2 and lin["arm"] == "phantom"
    assert lin["demos"][1] == {"case": "session", "index": 1} and lin["commit"]
    assert store.get("sine", 1).version == 1 and store.exists("sine@v2") and not store.exists("sine@v3")


def test_a_model_file_and_a_network_file_are_taken_as_they_are(tmp_path: Path) -> None:
    model, net = tmp_path / "m.npz", tmp_path / "n.npz"
    grown(2).save(model)
    np.savez(net, **network(4))
    stored = SkillStore(tmp_path / "skills").save("s", model=model, lineage={}, network=net, parent=None)
    assert stored.model_path.read_bytes() == model.read_bytes()
    assert stored.files["network.npz"]["size"] == net.stat().st_size


def test_saved_files_are_read_only_and_listed_in_the_manifest(tmp_path: Path) -> None:
    stored = SkillStore(tmp_path).save("s", model=sine_dmp(), lineage={}, parent=None)
    names = sorted(p.name for p in stored.directory.iterdir())
    assert names == ["lineage.json", "manifest.json", "model.npz"]
    assert all(not (p.stat().st_mode & 0o222) for p in stored.directory.iterdir())
    manifest = json.loads((stored.directory / "manifest.json").read_text())
    assert set(manifest["files"]) == {"lineage.json", "model.npz"} and manifest["version"] == 1


def test_a_stale_version_number_never_overwrites(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    store = SkillStore(tmp_path)
    v1 = store.save("s", model=sine_dmp(), lineage={"who": "first"}, parent=None)
    before = {p.name: p.read_bytes() for p in v1.directory.iterdir()}
    # A writer whose view of the store is stale (it looked before v1 appeared) tries v1 first.
    monkeypatch.setattr(SkillStore, "_next", lambda self, name: 1)
    v2 = store.save("s", model=grown(2), lineage={"who": "second"}, parent=1)
    assert v2.version == 2 and v2.lineage["version"] == 2 and v2.lineage["who"] == "second"
    assert {p.name: p.read_bytes() for p in v1.directory.iterdir()} == before
    assert store.get("s@v1").lineage["who"] == "first"
    assert not store.unfinished("s")


def test_version_numbers_are_never_reused(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    for _ in range(2):
        store.save("s", model=sine_dmp(), lineage={}, parent=None)
    assert store.remove("s", 2) == [2]
    assert store.versions("s") == [1] and store.removed("s") == [2]
    assert store.save("s", model=sine_dmp(), lineage={}, parent=1).version == 3
    assert store.remove("s") == [1, 3]
    assert store.names() == [] and store.latest("s") is None
    with pytest.raises(UnknownSkillError, match=r"^s has no version left; removed: v1, v2, v3$"):
        store.get("s")
    assert store.save("s", model=sine_dmp(), lineage={}, parent=None).version == 4
    with pytest.raises(
        UnknownSkillError, match=r"s@v2 was removed \(20\d\d-.*\): s has v4; removed: v1, v2, v3"
    ):
        store.get("s@v2")
    assert json.loads((tmp_path / "s" / "v2" / "removed.json").read_text())["files"]["model.npz"]["size"] > 0


def test_a_parent_that_does_not_exist_is_refused(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    with pytest.raises(UnknownSkillError, match="no parent skill 's'"):
        store.save("s", model=sine_dmp(), lineage={}, parent=1)
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    with pytest.raises(UnknownSkillError, match="parent s@v5 does not exist: s has v1"):
        store.save("s", model=sine_dmp(), lineage={}, parent=5)
    assert store.versions("s") == [1] and not store.unfinished("s")


def test_what_is_not_a_skill_is_refused_and_nothing_is_left(tmp_path: Path) -> None:
    store = SkillStore(tmp_path / "skills")
    junk = tmp_path / "junk.npz"
    np.savez(junk, a=np.zeros(3))
    with pytest.raises(DataError, match="not a model idmp.load reads"):
        store.save("s", model=junk, lineage={}, parent=None)
    with pytest.raises(DataError, match="lacks centres"):
        store.save("s", model=sine_dmp(), lineage={}, network={"widths": np.ones(3)}, parent=None)
    bad = tmp_path / "scores.csv"
    bad.write_text("case,value\na,1\n")
    with pytest.raises(DataError, match="expected experiment,case,method,metric,value"):
        store.save("s", model=sine_dmp(), lineage={}, scores=bad, parent=None)
    with pytest.raises(ConfigError, match="not JSON-able"):
        store.save("s", model=sine_dmp(), lineage={"x": object()}, parent=None)
    with pytest.raises(ConfigError, match="bad skill name"):
        store.save("../up", model=sine_dmp(), lineage={}, parent=None)
    assert store.versions("s") == [] and not store.unfinished("s")


def test_unknown_names_and_versions_list_what_is_there(tmp_path: Path) -> None:
    store = SkillStore(tmp_path / "skills")
    with pytest.raises(UnknownSkillError, match="no store there yet"):
        store.get("s")
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    store.save("t", model=sine_dmp(), lineage={}, parent=None)
    store.save("t", model=sine_dmp(), lineage={}, parent=1)
    with pytest.raises(UnknownSkillError, match=r"no skill 'u' in store .*: it holds s \(v1\), t \(v1, v2\)"):
        store.get("u")
    with pytest.raises(UnknownSkillError, match="t@v7 does not exist: t has v1, v2"):
        store.get("t@v7")
    with pytest.raises(ConfigError, match="name one version"):
        store.get("t@v1", version=2)


# -- damage ---------------------------------------------------------------------------------------------
def _writable(path: Path) -> Path:
    path.chmod(0o644)
    return path


def test_a_flipped_byte_is_refused_naming_the_file_and_version(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    stored = store.save("s", model=grown(3), lineage={}, parent=1)
    model = _writable(stored.model_path)
    data = bytearray(model.read_bytes())
    data[len(data) // 2] ^= 0x01
    model.write_bytes(bytes(data))
    with pytest.raises(DataError, match=r"s@v2 is damaged .*: model.npz differs from its manifest"):
        store.get("s@v2")
    with pytest.raises(DataError, match="model.npz"):
        store.get("s")  # the latest is v2
    assert store.get("s@v1").version == 1  # the other versions stay readable
    model.write_bytes(bytes(data[:-10]))
    with pytest.raises(DataError, match=r"s@v2 is damaged .*: model.npz has \d+ bytes, its manifest says"):
        store.get("s@v2")


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda d: (d / "manifest.json").unlink(), "manifest.json is missing"),
        (lambda d: _writable(d / "manifest.json").write_text("{not json"), "manifest.json cannot be read"),
        (lambda d: _writable(d / "manifest.json").write_text("[]"), "manifest.json is not a"),
        (lambda d: (d / "lineage.json").unlink(), "lineage.json is missing"),
        (lambda d: (d / "extra.txt").write_text("x"), "it holds extra.txt, which its manifest does not list"),
    ],
)
def test_a_damaged_version_is_refused(tmp_path: Path, damage, message: str) -> None:
    store = SkillStore(tmp_path)
    stored = store.save("s", model=sine_dmp(), lineage={}, parent=None)
    damage(stored.directory)
    with pytest.raises(DataError, match=rf"s@v1 is damaged .*{message}"):
        store.get("s@v1")


def test_a_version_moved_by_hand_is_refused(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    (tmp_path / "s" / "v1").rename(tmp_path / "s" / "v4")
    with pytest.raises(DataError, match="manifest.json says it is s@v1, not s@v4"):
        store.get("s@v4")


def test_leftovers_and_wrongly_named_directories_are_ignored(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    crashed = tmp_path / "s" / ".tmp-crashed"
    crashed.mkdir()
    (crashed / "model.npz").write_bytes(b"half")
    assert store.versions("s") == [1] and store.unfinished("s") == [crashed]
    for wrong in ("v01", "version2", "v0"):
        (tmp_path / "s" / wrong).mkdir()
    (tmp_path / "not a name").mkdir()
    with pytest.warns(SkillStoreWarning) as caught:
        assert store.versions("s") == [1]
        assert store.save("s", model=sine_dmp(), lineage={}, parent=1).version == 2
        assert store.names() == ["s"]
    said = {str(w.message).rsplit("/", 1)[-1] for w in caught}
    assert said == {
        "v01 is not a version directory (v1, v2, ...): ignored",
        "v0 is not a version directory (v1, v2, ...): ignored",
        "version2 is not a version directory (v1, v2, ...): ignored",
        f"not a name is not a skill name ({REF_FORM}): ignored",
    }


# -- export -------------------------------------------------------------------------------------------
def test_export_copies_a_verified_version(tmp_path: Path) -> None:
    store = SkillStore(tmp_path / "skills")
    store.save("s", model=sine_dmp(), lineage={}, parent=None)
    skill = grown(3)
    store.save("s", model=skill, lineage={}, network=network(), parent=1)
    out = store.export("s@v2", tmp_path / "out" / "s2")
    assert sorted(out.files) == ["lineage.json", "model.npz", "network.npz"]
    assert_array_equal(idmp.load(out.directory / "model.npz").rollout(T), skill.rollout(T))
    assert read_version(tmp_path / "out" / "s2").ref == SkillRef("s", 2)
    with pytest.raises(ConfigError, match="not an empty directory"):
        store.export("s@v1", tmp_path / "out" / "s2")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["s2"]


# -- two writers at once -------------------------------------------------------------------------------
WRITER = textwrap.dedent(
    """
    import json, logging, sys, time
    from pathlib import Path
    from pipeline.skills.store import SkillStore

    root, tag, model, ready, go, n = sys.argv[1:7]
    collisions = []
    class Count(logging.Handler):
        def emit(self, record):
            collisions.append(record.getMessage())
    logger = logging.getLogger("pipeline.skills.store")
    logger.setLevel(logging.DEBUG)
    logger.addHandler(Count())
    store = SkillStore(root)
    Path(ready).touch()
    deadline = time.monotonic() + 60
    while not Path(go).exists():
        if time.monotonic() > deadline:
            sys.exit("no go signal")
        time.sleep(0.0005)
    saved, parent = [], None
    for i in range(int(n)):
        v = store.save("shared", model=Path(model), lineage={"writer": tag, "i": i}, parent=parent)
        saved.append({"version": v.version, "parent": parent, "i": i})
        parent = v.version
    print(json.dumps({"saved": saved, "collisions": len(collisions)}))
    """
)


def test_two_processes_saving_at_once_each_get_their_own_versions(tmp_path: Path) -> None:
    n = 5
    model = tmp_path / "model.npz"
    grown(3).save(model)
    root, go = tmp_path / "skills", tmp_path / "go"
    procs = {
        tag: subprocess.Popen(
            [PY, "-c", WRITER, str(root), tag, str(model), str(tmp_path / f"ready-{tag}"), str(go), str(n)],
            cwd=REPO,
            env=env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for tag in ("a", "b")
    }
    deadline = time.monotonic() + 120
    while not all((tmp_path / f"ready-{tag}").exists() for tag in procs):
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs.values())
        time.sleep(0.01)
    go.touch()  # both processes are waiting on this: they start saving together
    results = {}
    for tag, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        results[tag] = json.loads(out)
    store = SkillStore(root)
    mine = {tag: [s["version"] for s in r["saved"]] for tag, r in results.items()}
    assert sorted(mine["a"] + mine["b"]) == list(range(1, 2 * n + 1))  # none lost, none shared
    assert store.versions("shared") == list(range(1, 2 * n + 1)) and not store.unfinished("shared")
    for tag, r in results.items():
        assert [s["version"] for s in r["saved"]] == sorted(mine[tag])
        for s in r["saved"]:
            stored = store.get("shared", s["version"])  # every file verified
            assert stored.lineage["writer"] == tag and stored.lineage["i"] == s["i"]
            assert stored.parent == s["parent"]  # each writer's own previous version
            assert isinstance(stored.model(), idmp.IDMP)
    print("collisions retried:", {tag: r["collisions"] for tag, r in results.items()}, "versions:", mine)


# -- history ----------------------------------------------------------------------------------------------
def test_history_rows_follow_the_growth_over_versions(tmp_path: Path) -> None:
    store = populated(tmp_path / "skills", tmp_path)
    rows = skill_history.history(store, "sine")
    assert [(r.version, r.parent, r.kind, r.n_kernels, r.n_increments) for r in rows] == [
        (1, None, "DMP", 6, 0),
        (2, 1, "IDMP", 6, 3),
        (3, 2, "IDMP", 6, 5),
    ]
    assert [r.own_from for r in rows] == [0, 0, 4]
    assert rows[2].errors.size == 6 and rows[0].errors.size == 0
    assert [r.n_centres for r in rows] == [None, 5, 8]
    assert rows[1].first_second_mm == pytest.approx(0.2) and rows[2].rmse_mm == pytest.approx(0.05)
    assert rows[0].logs == ("session.mcap",) and rows[0].demos == ("session[0,1]",)
    text = skill_history.table(rows)
    lines = text.splitlines()
    assert lines[0].split()[:5] == ["version", "parent", "created", "commit", "kind"] and len(lines) == 4
    assert len({len(line) for line in lines[:1]}) == 1 and "first_s_mm" in lines[0]
    assert lines[1].split()[0] == "v1" and "0.200" in lines[2]
    png = skill_history.figure(rows, tmp_path / "h.png", "sine")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_multi_style_skill_is_stored_and_named_so(tmp_path: Path) -> None:
    store = SkillStore(tmp_path)
    multi = idmp.IDMP(sine_dmp(), max_increments=2).fit_styles(T, {"up": X + BUMP, "down": X - BUMP})
    store.save("styles", model=multi, lineage={}, parent=None)
    loaded = store.get("styles").model()
    assert_array_equal(loaded.style("down").rollout(T), multi.style("down").rollout(T))
    assert skill_history.history(store, "styles")[0].kind == "multi-style"


def test_a_missing_input_file_is_named(tmp_path: Path) -> None:
    store = SkillStore(tmp_path / "skills")
    with pytest.raises(DataError, match=r"model .*nowhere.npz: cannot be read \(No such file"):
        store.save("s", model=tmp_path / "nowhere.npz", lineage={}, parent=None)
    with pytest.raises(DataError, match=r"network .*gone.npz: cannot be read"):
        store.save("s", model=sine_dmp(), lineage={}, network=tmp_path / "gone.npz", parent=None)
    assert not store.unfinished("s")
