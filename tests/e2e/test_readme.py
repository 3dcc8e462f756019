"""The README is a five-minute read, and every command it shows is run by a test.

The README's commands are the lines of its ```` ```bash ```` blocks (a trailing ``  # ...`` is a comment).
Each one is

- run here as a user types it (``RUN_HERE``: the Touch bag, ``idmp-make-data``), or
- run by the test named in ``RUN_BY``, whose source must hold the command's distinctive part, or
- listed in ``NOT_RUN`` with the reason it cannot run in CI.

A command added to the README without one of these fails ``test_every_readme_command_is_run_by_a_test``.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import idmp
from idmp import sizing
from pipeline.contracts import plan as plan_contract
from pipeline.contracts.plan import demo_id
from pipeline.processing.preprocess import samples_for
from tests.conftest import REPO, env

README = REPO / "README.md"
MAX_LINES = 200

#: Commands this file runs itself (see the tests below).
RUN_HERE = {
    "idmp-touch-bag recordings/touch_session": "test_own_touch_bag_as_typed",
    "idmp-inspect recordings/touch_session data.button_field=grey_button": "test_own_touch_bag_as_typed",
    "idmp-run experiment=own data.files=[recordings/touch_session] data.button_field=grey_button": (
        "test_own_touch_bag_as_typed"
    ),
    "idmp-make-data --out data": "test_make_data_as_typed",
}

#: Command -> (the test that runs it, its python -m or in-process form on a small config; a string that
#: test's file must contain, so the mapping cannot silently drift from what the test does).
RUN_BY = {
    "make run": (  # = python -m pipeline stage=all (test_make_targets_are_what_the_readme_says)
        "tests/e2e/test_results_unchanged.py::test_scores_equal_the_tables_before_the_redesign[quick]",
        '"quick"',
    ),
    "idmp-run stage=all experiment=obstacle": (
        "tests/e2e/test_results_unchanged.py::test_scores_equal_the_tables_before_the_redesign[obstacle]",
        '"obstacle"',
    ),
    "idmp-run stage=grow_idmp idmp.max_increments=40": (
        "tests/e2e/test_pipeline.py::test_one_stage_reuses_the_earlier_stages_artifacts",
        '"stage=grow_idmp"',
    ),
    "idmp-run -m dmp.n_kernels=5,20 idmp.max_increments=10,30": (
        "tests/e2e/test_pipeline.py::test_joblib_sweep_gives_one_run_dir_per_variant_and_compare_reads_them",
        "multirun=True",
    ),
    "idmp-run -m hydra/launcher=joblib hydra.launcher.n_jobs=2 dmp.n_kernels=5,20": (
        "tests/e2e/test_pipeline.py::test_joblib_sweep_gives_one_run_dir_per_variant_and_compare_reads_them",
        '"hydra/launcher=joblib"',
    ),
    "idmp-compare multirun/<date>/<time>": (
        "tests/pipeline/tools/test_compare.py::test_writes_csv_markdown_and_png",
        "compare.main([str(sweep)",
    ),
    "dvc exp run -S idmp.max_increments=20": (
        "tests/e2e/test_dvc.py::test_repro_then_exp_run_reaches_the_code",
        '"-S"',
    ),
    "idmp-run experiment=grow_obstacle skill=obstacle data.files=[data/obstacle/blocks_1.mcap]": (
        "tests/pipeline/skills/test_skill_sessions.py::test_three_sessions_equal_the_in_run_chain",
        '"experiment=grow_obstacle"',
    ),
    "idmp-skills history obstacle": (
        "tests/pipeline/skills/test_skills_cli.py::test_history_prints_the_table_and_writes_the_figure",
        '"history"',
    ),
    "idmp-screenshots runs/quick/default/recording.rrd --out shots": (
        "tests/pipeline/tools/test_viewer_screenshots.py::test_every_tab_of_a_run_shows_data",
        '"pipeline.tools.viewer_screenshots"',
    ),
}

#: Commands no CI run can make, and why.
NOT_RUN = {
    # The whole suite: it is what CI itself runs (.ci/run calls make test).
    "make test": "the test suite itself",
    # Needs the `ray` extra in a venv of its own (hydra-ray-launcher pins cloudpickle<3); tested by hand
    # with a local 2-CPU Ray, as docs/running.md says.
    "idmp-run -m hydra/launcher=ray idmp.max_increments=3,5": "a Ray cluster",
    # Opens rerun's desktop viewer, a GUI; tests/pipeline/tools/test_viewer_screenshots.py opens
    # recordings in rerun's web viewer under headless Chromium instead.
    "rerun multirun/<date>/<time>/compare.rrd": "a GUI viewer",
}


def commands(text: str) -> list[str]:
    """The commands of a Markdown text: each line of its ```bash blocks, without its ``  # comment``."""
    found = []
    for block in re.findall(r"^```bash\n(.*?)^```", text, flags=re.MULTILINE | re.DOTALL):
        for line in block.splitlines():
            command = line.split("  #", 1)[0].strip()
            if command and not command.startswith("#"):
                found.append(command)
    return found


def readme_commands() -> list[str]:
    return commands(README.read_text(encoding="utf-8"))


def scripts() -> dict[str, str]:
    """``[project.scripts]``: console script -> the module ``python -m`` runs."""
    table = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["scripts"]
    return {name: target.split(":")[0].removesuffix(".__main__") for name, target in table.items()}


def argv(command: str) -> list[str]:
    """A README command as a process's argv: the venv's console script when installed, else the
    ``python -m`` form of the same module (the two run the same ``main``)."""
    name, *rest = shlex.split(command)
    installed = Path(sys.executable).with_name(name)
    if installed.exists():
        return [str(installed), *rest]
    return [sys.executable, "-m", scripts()[name], *rest]


def run(command: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(argv(command), cwd=cwd, env=env(), capture_output=True, text=True, timeout=600)


def test_readme_is_a_five_minute_read() -> None:
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= MAX_LINES, f"README.md has {len(lines)} lines (at most {MAX_LINES})"


def test_the_readme_shows_its_commands() -> None:
    """The extraction finds the commands (a README reformatted out of ```bash blocks would pass the
    test below by showing none)."""
    found = readme_commands()
    assert "make run" in found and "make test" in found
    assert len(found) == len(set(found)) >= 15


def test_every_readme_command_is_run_by_a_test() -> None:
    shown = set(readme_commands())
    lists = [set(RUN_HERE), set(RUN_BY), set(NOT_RUN)]
    assert not (lists[0] & lists[1] or lists[0] & lists[2] or lists[1] & lists[2])
    listed = set().union(*lists)
    assert not shown - listed, f"README commands no test runs: {sorted(shown - listed)}"
    assert not listed - shown, f"listed here but no longer in the README: {sorted(listed - shown)}"
    here = Path(__file__).read_text(encoding="utf-8")
    for name in set(RUN_HERE.values()):
        assert f"def {name}(" in here
    for command, (node, marker) in RUN_BY.items():
        path, _, name = node.partition("::")
        source = (REPO / path).read_text(encoding="utf-8")
        assert f"def {name.split('[')[0]}(" in source, f"{command!r}: {node} does not exist"
        assert marker in source, f"{command!r}: {path} no longer holds {marker}"


def test_the_console_scripts_the_readme_names_exist() -> None:
    table = scripts()
    named = {c.split()[0] for c in readme_commands() if c.startswith("idmp-")}
    assert named and named <= set(table), sorted(named - set(table))


def test_make_targets_are_what_the_readme_says() -> None:
    makefile = (REPO / "Makefile").read_text(encoding="utf-8")
    targets = dict(re.findall(r"^(\w+):[^\n]*\n((?:\t[^\n]*\n)+)", makefile, flags=re.MULTILINE))
    assert "-m pipeline stage=all" in targets["run"]  # idmp-run stage=all
    assert "-m pytest" in targets["test"]
    assert "pip install" in makefile and "'.[dev,bench]'" in makefile


def test_library_quick_start_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    text = README.read_text(encoding="utf-8")
    code = text[text.index("## The library in a minute") :].split("```python", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)  # it saves skill.npz
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["skill"].n_increments_ == 30 and (tmp_path / "skill.npz").exists()


def test_own_touch_bag_as_typed(tmp_path: Path) -> None:
    """The README's Touch-bag commands and docs/data.md's "three commands", on the bag
    ``idmp-touch-bag`` writes, as a user types them."""
    shown = readme_commands()
    make, with_field, learn = (c for c in shown if "touch_session" in c)
    three = commands((REPO / "docs" / "data.md").read_text(encoding="utf-8"))
    three = [c for c in three if "touch_session" in c]
    assert len(three) == 3 and three[1:] == [with_field, learn]  # the pages show the same commands

    made = run(make, tmp_path)
    assert made.returncode == 0, made.stderr
    first, second, third = (run(c, tmp_path) for c in three)
    # step 1 lists what is in the bag, then exits 2: with the default button field it cuts nothing
    assert first.returncode == 2, first.stderr
    assert "no demonstration could be cut with this config" in first.stderr.splitlines()[-1]
    assert "omni_msgs/msg/OmniButtonEvent" in first.stdout and "has no field 'data'" in first.stdout
    assert re.search(
        r"/phantom/pose\s+geometry_msgs/msg/PoseStamped\s+\d+\s+[\d.]+\s+-1699999187\.5", first.stdout
    )
    assert second.returncode == 0, second.stderr
    assert "demonstrations (button): 3" in second.stdout
    assert (tmp_path / "inspect" / "touch_session.png").exists()
    assert third.returncode == 0, third.stderr[-3000:]
    (run_dir,) = (tmp_path / "runs" / "own").iterdir()
    scores = (run_dir / "scores.csv").read_text()
    assert (run_dir / "report.md").exists()
    # executed about its own goal (sim.anchor=lowest): on the writing plane, inside the envelope
    nn = {
        m: float(v)
        for _, case, method, m, v in (r.split(",") for r in scores.splitlines()[1:])
        if case == "touch_session" and method == "incremental_nn"
    }
    assert nn["envelope_violations"] == 0 and nn["rmse_m"] < 5e-4 and nn["completed"] == 1
    _sized_by_the_demonstration(run_dir, "touch_session")


def _sized_by_the_demonstration(run_dir: Path, case: str) -> None:
    """experiment=own sizes the grid, the DMP and the growth from the demonstration (idmp.sizing)."""
    demo = plan_contract.load_aligned(run_dir / "align")[demo_id(case, 0)]
    t, x = demo.t, demo.x
    assert len(t) == samples_for(t[-1])
    dmp = idmp.load(run_dir / "fit_dmp" / "models" / f"{case}.dmp.npz")
    n = dmp.n_kernels
    assert (dmp.K, dmp.D) == sizing.gains_for(n)
    ladder = sizing.kernel_ladder(sizing.kernels_for(t[-1]))

    def rms(k: int) -> float:  # the DMP of k kernels refitted here, as the preset builds it
        K, D = sizing.gains_for(k)
        y = idmp.DMP(k, K=K, D=D).fit(t, x, demo.xd, demo.xdd).rollout(t)
        return float(np.sqrt(np.mean(np.sum((y - x) ** 2, axis=1))))

    assert n in ladder and rms(n) <= 3.5e-4 < (rms(ladder[ladder.index(n) - 1]) if n > 20 else 1.0)
    skill = idmp.load(run_dir / "grow_idmp" / "skills" / f"{case}.idmp.npz")
    assert skill.criterion == "rms" and skill.tol == 2.5e-4
    assert skill.errors_[-1] < skill.tol or skill.n_increments_ == sizing.increments_for(n)
    assert (skill.errors_[:-1] >= skill.tol).all()  # it grew only while the tolerance was not met


def test_make_data_as_typed(tmp_path: Path) -> None:
    """``idmp-make-data --out data`` writes every log that is committed under data/ (that they are the
    same bytes is tests/pipeline/datagen/test_make_data.py's business)."""
    (command,) = (c for c in readme_commands() if c.startswith("idmp-make-data"))
    proc = run(command, tmp_path)
    assert proc.returncode == 0, proc.stderr

    def logs(root: Path) -> set[str]:
        return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file() and p.name != "README.md"}

    assert logs(tmp_path / "data") == logs(REPO / "data")
