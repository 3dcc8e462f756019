"""``idmp-run`` (or ``python -m pipeline``): run the stages named by ``stage`` for one configuration (or a
sweep, ``-m``).

Examples::

    idmp-run stage=all                                # the default experiment, every stage
    idmp-run stage=grow_idmp idmp.max_increments=40   # one stage on the earlier stages' artifacts
    idmp-run 'stage=[fit_dmp,grow_idmp]'
    idmp-run experiment=obstacle
    idmp-run -m dmp.n_kernels=5,20 idmp.max_increments=10,30
    idmp-run -m hydra/launcher=joblib hydra.launcher.n_jobs=2 dmp.n_kernels=5,20
    idmp-run --help                                   # the configuration groups and every key
    idmp-run --cfg job experiment=obstacle            # the composed configuration, without running

This module only parses the command line; the application is :mod:`pipeline.app`.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

#: ``conf/`` beside the package.  Absolute: Hydra resolves a relative ``config_path`` against this file
#: under ``python -m pipeline``, but against the *package* ``pipeline`` (``pkg://conf``, which does not
#: exist) when a console script imports this module by name.
CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def main(cfg: DictConfig) -> None:
    """Run the configured stages (Hydra composes ``cfg`` from ``conf/`` and the command line)."""
    # Imported here, not at the top: in a sweep with a parallel launcher this process only composes
    # and dispatches the variants, and the application's imports are its workers' to pay.
    from pipeline import app

    app.main(cfg)


if __name__ == "__main__":
    main()
