"""The configuration: its typed schema (:mod:`.schema`), each field's range rule beside it, and the checks
run once Hydra has composed it (:mod:`.validation`).

Importing this package registers the schema in Hydra's ConfigStore.
"""

from pipeline.config.schema import (
    METHOD_SECTIONS,
    AlignConfig,
    Config,
    ControllerConfig,
    DataConfig,
    DMPConfig,
    ExperimentConfig,
    Goals,
    IDMPConfig,
    OnTruncated,
    ReportKind,
    SceneKind,
    SimConfig,
    SkillsConfig,
    StampSource,
    dump_params,
    library_default,
    register,
)

__all__ = [
    "METHOD_SECTIONS",
    "AlignConfig",
    "Config",
    "ControllerConfig",
    "DMPConfig",
    "DataConfig",
    "ExperimentConfig",
    "Goals",
    "IDMPConfig",
    "OnTruncated",
    "ReportKind",
    "SceneKind",
    "SimConfig",
    "SkillsConfig",
    "StampSource",
    "dump_params",
    "library_default",
    "register",
]
