"""Where a report comes from: the command line that made the run and the state of the code.

Two runs of one configuration differ only in these lines of ``report.md`` (which is why the
recording leaves ``report.md`` out).
"""

from __future__ import annotations

import shlex
import subprocess
from collections.abc import Sequence
from pathlib import Path

from omegaconf import OmegaConf

#: The repository holding the code (the run directory may be anywhere).
CODE_ROOT = Path(__file__).resolve().parents[2]
#: The ``stage`` the app runs when the command line names none (``conf/config.yaml``).
DEFAULT_STAGE = "stage=all"


def git_commit(repo: Path = CODE_ROOT) -> str:
    """``<sha>`` of the code (``+dirty`` with uncommitted changes to tracked files), or ``unknown``.

    Without git, or outside a repository, the report is still written: provenance is informative,
    not required.
    """

    def git(*args: str) -> str:
        cmd = ["git", "-C", str(repo), *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=10, check=True).stdout.strip()

    try:
        sha = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return sha + ("+dirty" if dirty else "")


def overrides_of(run_dir: Path) -> list[str]:
    """The run's command-line overrides, from Hydra's ``.hydra/overrides.yaml`` ([] if Hydra wrote none)."""
    path = run_dir / ".hydra" / "overrides.yaml"
    if not path.exists():
        return []
    return [str(o) for o in OmegaConf.load(path)]


def is_stage_override(override: str) -> bool:
    """Whether an override sets ``stage`` (also as ``+stage=`` / ``++stage=``)."""
    return override.lstrip("+~").split("=", 1)[0] == "stage"


def command_line(overrides: Sequence[str]) -> str:
    """The command that reproduces the run: ``python -m pipeline <overrides>``, quoted for a shell.

    The user's overrides are shown once, as given; ``stage=all`` (the default) is added only when they
    name no stage, so the line says which stages ran either way.
    """
    args = list(overrides) if any(is_stage_override(o) for o in overrides) else [DEFAULT_STAGE, *overrides]
    return shlex.join(["python", "-m", "pipeline", *args])
