"""``python -m pipeline``: run the stages named by ``stage`` for one configuration (or a sweep, ``-m``).

Examples::

    python -m pipeline stage=all                              # the default experiment, every stage
    python -m pipeline stage=grow_idmp idmp.max_increments=40 # one stage on the earlier stages' artifacts
    python -m pipeline 'stage=[fit_dmp,grow_idmp]'
    python -m pipeline experiment=obstacle
    python -m pipeline -m dmp.n_kernels=5,20 idmp.max_increments=10,30
    python -m pipeline -m hydra/launcher=joblib hydra.launcher.n_jobs=2 dmp.n_kernels=5,20

This module only parses the command line; the application is :mod:`pipeline.app`.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig


@hydra.main(version_base="1.3", config_path="../conf", config_name="config")
def main(cfg: DictConfig) -> None:
    # Imported here, not at the top: in a sweep with a parallel launcher this process only composes
    # and dispatches the variants, and the application's imports (~1 s) are its workers' to pay.
    from pipeline import app

    app.main(cfg)


if __name__ == "__main__":
    main()
