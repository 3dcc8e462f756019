"""Shared fixtures of the pipeline tests: the repository, the demonstration logs, a small config, and
a helper that runs ``python -m pipeline`` in a subprocess the way a user does."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PY = sys.executable


def env() -> dict[str, str]:
    """The subprocess environment: the repository importable, no analytics, headless plots."""
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), e.get("PYTHONPATH", "")) if p)
    e.update(DVC_NO_ANALYTICS="1", MPLBACKEND="Agg", HYDRA_FULL_ERROR="0")
    return e


@pytest.fixture(scope="session")
def data_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``data/`` of the repository; made by ``pipeline.datagen.make_data`` into a temporary directory if
    absent."""
    if (REPO / "data" / "lasa" / "Angle.mcap").exists() and (REPO / "data" / "letters" / "A.mcap").exists():
        return REPO / "data"
    out = tmp_path_factory.mktemp("data")
    subprocess.run(
        [PY, "-m", "pipeline.datagen.make_data", "--out", str(out)],
        cwd=REPO,
        env=env(),
        check=True,
        capture_output=True,
    )
    return out


@dataclass
class Pipeline:
    """Runs ``python -m pipeline`` with a small configuration and a private run root."""

    run_root: Path
    small: list[str]

    def __call__(
        self, *overrides: str, check: bool = True, multirun: bool = False
    ) -> subprocess.CompletedProcess:
        args = [
            PY,
            "-m",
            "pipeline",
            *(["-m"] if multirun else []),
            *self.small,
            f"run_root={self.run_root}",
            "progress=false",
            *overrides,
        ]
        proc = subprocess.run(args, cwd=REPO, env=env(), capture_output=True, text=True, timeout=300)
        if check and proc.returncode != 0:
            raise AssertionError(
                f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
            )
        return proc

    def run_dirs(self) -> list[Path]:
        return sorted(p.parent for p in self.run_root.rglob(".hydra"))


def small_overrides(data_root: Path) -> list[str]:
    """Experiment 1 on one LASA shape and the letter A, 200 samples, 3 increments: seconds, not minutes."""
    return [
        f"data.files=[{data_root}/lasa/Angle.mcap,{data_root}/letters/A.mcap]",
        "data.demos=[0,1]",
        "align.n_samples=200",
        "dmp.n_kernels=10",
        "idmp.max_increments=3",
    ]


@pytest.fixture
def pipeline(tmp_path: Path, data_root: Path) -> Pipeline:
    return Pipeline(tmp_path / "runs", small_overrides(data_root))


@pytest.fixture(scope="session")
def finished_run(tmp_path_factory: pytest.TempPathFactory, data_root: Path) -> Path:
    """One complete ``stage=all`` run of the small config, shared by the read-only tests."""
    p = Pipeline(tmp_path_factory.mktemp("shared") / "runs", small_overrides(data_root))
    p("stage=all")
    (run_dir,) = p.run_dirs()
    return run_dir


@dataclass
class InProcess:
    """Runs the stages in this process (no interpreter start-up): for tests of run-dir bookkeeping."""

    run_root: Path
    small: list[str]

    def compose(self, *overrides: str):
        from hydra import compose, initialize_config_dir

        import pipeline.config  # noqa: F401  (the schema)

        with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
            return compose(
                "config", overrides=[*self.small, f"run_root={self.run_root}", "progress=false", *overrides]
            )

    def __call__(self, variant: str, *overrides: str) -> Path:
        from pipeline.app import execute

        cfg = self.compose(*overrides)
        run_dir = self.run_root / cfg.exp.name / variant
        execute(cfg, run_dir, str(run_dir), [run_dir.parent])
        return run_dir


@pytest.fixture
def inprocess(tmp_path: Path, data_root: Path) -> InProcess:
    return InProcess(tmp_path / "runs", small_overrides(data_root))
