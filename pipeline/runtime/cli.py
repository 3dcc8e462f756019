"""What every command line of the pipeline shares: the usage line's program name and the one-line description.

Each tool is both a console script (``idmp-compare``, ``[project.scripts]`` in ``pyproject.toml``) and
``python -m pipeline.tools.compare``; its ``--help`` names it the way it was started.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path


def program_name(module: str) -> str:
    """The name a tool's ``usage:`` line shows: the console script's, or ``python -m <module>``.

    argparse's own default is the base name of ``sys.argv[0]``: right for a console script
    (``idmp-compare``), but ``compare.py`` or ``__main__.py`` under ``python -m``, which nobody can type.

    Parameters
    ----------
    module
        The tool's module, as ``python -m`` takes it (``"pipeline.tools.compare"``).

    Returns
    -------
    str
        The console script's name when the process was started as one, else ``"python -m <module>"``.
    """
    invoked = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    # A console script is an extension-less launcher in the venv's bin/; python -m and pytest leave a .py.
    if not invoked or invoked.endswith(".py") or invoked in {"-c", "-m"}:
        return f"python -m {module}"
    return invoked


def summary(doc: str | None) -> str:
    """The first paragraph of a module docstring as one line, without its leading command form.

    The tools' docstrings open with how they are typed (``"``python -m pipeline.skills``: look into ..."``);
    ``--help`` already shows that as its usage line, so the description keeps only what follows.

    Parameters
    ----------
    doc
        The module's ``__doc__``.

    Returns
    -------
    str
        One sentence, capitalised, reStructuredText's double back-quotes removed.
    """
    paragraph = " ".join((doc or "").strip().split("\n\n")[0].split())
    paragraph = re.sub(r"^``[^`]*``:\s*", "", paragraph).replace("``", "")
    return paragraph[:1].upper() + paragraph[1:]


def argument_parser(module: str, doc: str | None) -> argparse.ArgumentParser:
    """An ``ArgumentParser`` named for how the tool was started, described by its docstring's summary.

    Parameters
    ----------
    module
        The tool's module, as ``python -m`` takes it.
    doc
        The module's ``__doc__``.

    Returns
    -------
    argparse.ArgumentParser
        Without arguments yet: the tool adds its own.
    """
    return argparse.ArgumentParser(prog=program_name(module), description=summary(doc))
