"""``python -m pipeline.config [PATH] [OVERRIDES...]``: write the composed configuration (``params.yaml``).

``PATH`` defaults to ``params.yaml``; ``OVERRIDES`` are the pipeline's own (``experiment=obstacle``,
``dmp.n_kernels=20``).  DVC's stages run on that file (``params_file=params.yaml``).
"""

from __future__ import annotations

import sys

from hydra.errors import HydraException
from omegaconf.errors import OmegaConfBaseException

from pipeline.config.schema import dump_params
from pipeline.runtime.cli import argument_parser

DEFAULT_PATH = "params.yaml"


def main(argv: list[str] | None = None) -> int:
    """Compose ``conf/`` with the overrides and write it; exit status 2, one line, on a bad override.

    Parameters
    ----------
    argv
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status.
    """
    parser = argument_parser("pipeline.config", __doc__)
    parser.add_argument("path", nargs="?", default=DEFAULT_PATH, help=f"the file (default: {DEFAULT_PATH})")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides, KEY=VALUE or GROUP=OPTION")
    args = parser.parse_args(argv)
    path, overrides = args.path, args.overrides
    if "=" in path:  # only overrides given: argparse filled the optional path with the first of them
        path, overrides = DEFAULT_PATH, [path, *overrides]
    try:
        dump_params(path, overrides)
    except (HydraException, OmegaConfBaseException, OSError) as err:
        cause = f" ({err.__cause__})" if err.__cause__ else ""  # Hydra's message names the override, not why
        print(f"error: {err}{cause}", file=sys.stderr)
        return 2
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
