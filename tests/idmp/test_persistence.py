"""Saving and loading every kind of model: idmp.load and each class's own load, and the refusals."""

import json

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import idmp
from idmp import DMP, IDMP, DMPPlus, Primitive, TransitionState
from tests._trajectories import curve, curve_3d

T, X = curve()


def bump(height: float) -> np.ndarray:
    return X + np.column_stack([np.zeros_like(T), height * np.exp(-((((T / T[-1]) - 0.5) / 0.12) ** 2))])


STYLES = {"up": bump(0.01), "down": bump(-0.015), "flat": bump(0.002)}


def base() -> DMP:
    return DMP(6).fit(T, X)


def grown() -> IDMP:
    return IDMP(base(), max_increments=5, seed=3).fit(T, bump(0.01))


def multi() -> IDMP:
    return IDMP(base(), max_increments=4, seed=7).fit_styles(T, STYLES)


MODELS = {
    "dmp": base,
    "dmp_3d_random_rotation": lambda: DMP(9, placement="random", scaling="rotation", seed=4).fit(*curve_3d()),
    "dmp_explicit_kernels": lambda: DMP(4, centres=[1, 0.5, 0.2, 0.05], widths=[5, 20, 80, 400]).fit(T, X),
    "dmp_plus_local": lambda: DMPPlus(7, truncation=2.5).fit(T, X),
    "dmp_plus_global": lambda: DMPPlus(7, solver="global").fit(T, X),
    "idmp": grown,
    "idmp_styles": multi,
    "state": lambda: grown().at(3),
    "state_last": lambda: grown().at(5),
    "style": lambda: multi().style("down"),
    "style_at_2": lambda: multi().style("up", 2),
    "interpolation": lambda: multi().interpolate("up", "flat", 0.3),
}


def rollouts(model) -> list[np.ndarray]:
    """Rollouts at the demonstrated and at a generalised start, goal, duration and start velocity.

    For an IDMP, those of every transition state of every style.
    """
    if isinstance(model, IDMP):
        states = [model.at(m, style) for m in range(model.n_increments_ + 1) for style in model.styles_]
        return [r for state in states for r in rollouts(state)]
    t_new = np.linspace(0.0, 2.1, 345)
    return [
        model.rollout(np.linspace(0.0, model.tau_, 300)),
        model.rollout(t_new, x0=model.x0_ + 0.01, g=model.g_ - 0.02, tau=2.1, xd0=0.5 * model.xd0_ + 0.01),
        np.hstack(model.rollout(t_new, tau=2.1, derivatives=True)),
    ]


def assert_same_rollouts(loaded, model) -> None:
    expected = rollouts(model)
    got = rollouts(loaded)
    assert len(got) == len(expected)
    for a, b in zip(got, expected, strict=True):
        assert_array_equal(a, b)


def rewrite_meta(path, change) -> None:
    """Rewrite the JSON metadata of a saved file in place (the arrays stay)."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays.pop("__meta__")))
    change(meta)
    np.savez(path, __meta__=np.array(json.dumps(meta)), **arrays)


@pytest.mark.parametrize("name", MODELS)
def test_every_kind_loads_as_what_it_is_with_the_same_rollouts(name, tmp_path):
    model = MODELS[name]()
    path = tmp_path / f"{name}.npz"
    model.save(path)
    for loaded in (idmp.load(path), type(model).load(path)):
        assert type(loaded) is type(model)
        assert loaded is not model
        assert_same_rollouts(loaded, model)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


def test_a_dmp_keeps_its_parameters_and_a_dmp_plus_loads_as_a_dmp_too(tmp_path):
    plus = MODELS["dmp_plus_global"]()
    plus.save(tmp_path / "plus.npz")
    loaded = DMP.load(tmp_path / "plus.npz")  # a DMPPlus is a DMP
    assert isinstance(loaded, DMPPlus) and loaded.solver == "global" and loaded.truncation == plus.truncation
    assert_same_rollouts(loaded, plus)
    explicit = MODELS["dmp_explicit_kernels"]()
    explicit.save(tmp_path / "explicit.npz")
    again = DMP.load(tmp_path / "explicit.npz")
    assert_array_equal(again.centres, explicit.centres)
    assert_array_equal(again.fit(T, bump(0.01)).weights_, explicit.fit(T, bump(0.01)).weights_)
    rotated = MODELS["dmp_3d_random_rotation"]()
    rotated.save(tmp_path / "rotated.npz")
    back = Primitive.load(tmp_path / "rotated.npz")
    assert (back.scaling, back.placement, back.seed, back.o) == ("rotation", "random", 4, 4.6)
    assert type(back.scaling) is str and type(back.placement) is str  # plain strings, not enum members


def test_a_loaded_skill_keeps_every_transition_state_and_its_styles(tmp_path):
    for skill in (grown(), multi()):
        skill.save(tmp_path / "skill.npz")
        loaded = idmp.load(tmp_path / "skill.npz")
        assert loaded.n_increments_ == skill.n_increments_ and loaded.styles_ == skill.styles_
        assert loaded.at(0) is loaded.dmp and type(loaded.dmp) is DMP
        assert_array_equal(loaded.errors_, skill.errors_)
        assert_array_equal(loaded.W_e_, skill.W_e_)
        for m in range(1, skill.n_increments_ + 1):
            for style in skill.styles_:
                state = loaded.at(m, style)
                assert isinstance(state, TransitionState) and state.base is loaded.dmp
                assert_array_equal(state.theta_U, skill.at(m, style).theta_U)
    assert_same_rollouts(loaded.interpolate("down", "up", 0.75), skill.interpolate("down", "up", 0.75))
    assert_same_rollouts(loaded.interpolate("down", "up", 0.5, m=0), skill.dmp)


def test_a_transition_state_file_holds_its_own_base_dmp(tmp_path):
    skill = grown()
    skill.at(5).save(tmp_path / "ts.npz")
    state = idmp.load(tmp_path / "ts.npz")
    assert isinstance(state.base, DMP) and state.base is not skill.dmp
    assert_same_rollouts(state.base, skill.dmp)
    assert state.zeta == "logistic" and state.n_nodes == 5


@pytest.mark.parametrize("styles", [False, True])
def test_a_loaded_skill_keeps_growing_exactly_like_one_that_never_stopped(styles, tmp_path):
    skill = multi() if styles else grown()
    first = skill.n_increments_
    skill.save(tmp_path / "skill.npz")
    loaded = IDMP.load(tmp_path / "skill.npz")
    if styles:
        newer = {name: x + 0.5 * (bump(0.02) - X) for name, x in STYLES.items()}
        loaded.fit_styles(T, newer)
        skill.fit_styles(T, newer)
    else:
        loaded.fit(T, bump(0.02))
        skill.fit(T, bump(0.02))
    assert loaded.n_increments_ == skill.n_increments_ == 2 * first
    assert_array_equal(loaded.errors_, skill.errors_)
    assert_same_rollouts(loaded, skill)


def test_save_writes_exactly_the_path_given_and_atomically(tmp_path, monkeypatch):
    model = base()
    odd = tmp_path / "model.part"  # callers may save under a temporary name and rename it themselves
    model.save(odd)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.part"]
    assert type(idmp.load(odd)) is DMP
    before = odd.read_bytes()

    def broken_savez(fh, **arrays):
        fh.write(b"PK\x03\x04 half a file")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken_savez)
    with pytest.raises(OSError, match="disk full"):
        grown().save(odd)
    assert odd.read_bytes() == before  # the previous file is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.part"]


def test_files_in_the_current_format_stay_readable(tmp_path):
    """The metadata the pipeline's artifacts hold (format idmp.DMP/1 and idmp.IDMP/1), written literally."""
    model = DMP(5).fit(T, X)
    dmp_meta = (
        '{"format": "idmp.DMP/1", "dmp": {"n_kernels": 5, "K": 156.25, "D": 25.0, "o": 4.6, '
        '"placement": "time", "overlap": 0.5, "scaling": "diagonal", "degenerate_tol": 0.01, "seed": 0, '
        '"kind": "DMP", "tau_": 1.5}}'
    )
    _, arrays = model.get_state()
    np.savez(tmp_path / "old.npz", __meta__=np.array(dmp_meta), **arrays)
    assert_same_rollouts(DMP.load(tmp_path / "old.npz"), model)
    model.save(tmp_path / "new.npz")
    with np.load(tmp_path / "new.npz") as new:
        assert str(new["__meta__"]) == dmp_meta  # what save writes has not changed either
    skill = IDMP(model, max_increments=4, seed=1).fit(T, bump(0.01))
    skill.save(tmp_path / "skill.npz")
    with np.load(tmp_path / "skill.npz") as new:
        assert str(new["__meta__"]) == dmp_meta[:-1].replace("idmp.DMP/1", "idmp.IDMP/1") + (
            ', "idmp": {"max_increments": 4, "tol": null, "zeta": "logistic", "feature_scale": 1.0, '
            '"seed": 1, "rcond": null}, "styles": [""]}'
        )


@pytest.fixture
def files(tmp_path):
    skill = grown()
    paths = {
        "dmp": tmp_path / "dmp.npz",
        "plus": tmp_path / "plus.npz",
        "idmp": tmp_path / "skill.npz",
        "state": tmp_path / "ts.npz",
    }
    skill.dmp.save(paths["dmp"])
    DMPPlus(5).fit(T, X).save(paths["plus"])
    skill.save(paths["idmp"])
    skill.at(2).save(paths["state"])
    return paths


@pytest.mark.parametrize(
    "cls, file, message",
    [
        (
            DMP,
            "idmp",
            r"skill.npz holds an IDMP \(format idmp.IDMP/1\), not a DMP: "
            r"use idmp.load or IDMP.load",
        ),
        (IDMP, "dmp", r"dmp.npz holds a DMP \(format idmp.DMP/1\), not an IDMP: use idmp.load or DMP.load"),
        (
            IDMP,
            "plus",
            r"plus.npz holds a DMPPlus \(format idmp.DMP/1\), not an IDMP: "
            r"use idmp.load or DMPPlus.load",
        ),
        (DMPPlus, "dmp", r"holds a DMP \(format idmp.DMP/1\), not a DMPPlus: use idmp.load or DMP.load"),
        (
            DMP,
            "state",
            r"ts.npz holds a TransitionState \(format idmp.TransitionState/1\), not a DMP: "
            r"use idmp.load or TransitionState.load",
        ),
        (IDMP, "state", r"holds a TransitionState \(format idmp.TransitionState/1\), not an IDMP"),
        (TransitionState, "dmp", r"holds a DMP \(format idmp.DMP/1\), not a TransitionState"),
        (TransitionState, "idmp", r"holds an IDMP \(format idmp.IDMP/1\), not a TransitionState"),
        (Primitive, "idmp", r"holds an IDMP \(format idmp.IDMP/1\), not a Primitive"),
    ],
)
def test_a_file_of_another_kind_is_refused_saying_what_it_holds(files, cls, file, message):
    with pytest.raises(ValueError, match=message):
        cls.load(files[file])


@pytest.mark.parametrize(
    "file, name", [("dmp", "idmp.DMP"), ("idmp", "idmp.IDMP"), ("state", "idmp.TransitionState")]
)
def test_a_newer_format_version_is_refused_saying_which_versions(files, file, name):
    rewrite_meta(files[file], lambda meta: meta.update(format=f"{name}/2"))
    message = rf"holds format {name}/2, newer than this library reads \({name}/1\)"
    with pytest.raises(ValueError, match=message):
        idmp.load(files[file])


def test_files_not_saved_by_idmp_are_refused_naming_the_path(tmp_path, files):
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    not_ours = "is not a skill saved by idmp"
    with pytest.raises(ValueError, match=rf"other.npz {not_ours} \(an .npz file without its metadata\)"):
        idmp.load(tmp_path / "other.npz")
    (tmp_path / "notes.txt").write_text("not an array file")
    with pytest.raises(ValueError, match=rf"notes.txt {not_ours} \(not an .npz file"):
        DMP.load(tmp_path / "notes.txt")
    np.save(tmp_path / "single.npy", np.zeros(3))
    with pytest.raises(ValueError, match=rf"single.npy {not_ours} \(a single .npy array"):
        idmp.load(tmp_path / "single.npy")
    with pytest.raises(ValueError, match=r"no saved skill at \S*missing.npz: no such file"):
        IDMP.load(tmp_path / "missing.npz")
    with pytest.raises(ValueError, match="no saved skill at"):
        idmp.load(tmp_path)  # a directory
    rewrite_meta(files["dmp"], lambda meta: meta.update(format="idmp.ProMP/1"))
    unknown = r"holds format 'idmp.ProMP/1', which this library does not read \(it reads .*idmp.DMP/1"
    with pytest.raises(ValueError, match=unknown):
        idmp.load(files["dmp"])
    rewrite_meta(files["idmp"], lambda meta: meta.pop("format"))
    with pytest.raises(ValueError, match=rf"skill.npz {not_ours} \(its metadata names no format\)"):
        idmp.load(files["idmp"])
    with np.load(files["state"]) as data:
        np.savez(files["state"], **{k: data[k] for k in data.files if k != "theta_U"})
    with pytest.raises(ValueError, match="ts.npz is damaged: its idmp.TransitionState/1 data lacks 'theta_U"):
        idmp.load(files["state"])
