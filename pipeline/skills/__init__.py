"""The skill store: named skills with immutable, numbered versions (``NAME@v1``, ``NAME@v2``, ...),
each a verified directory of the model, the controller's network, the scores and its lineage.

============  ==================================================================================
``store``     :class:`SkillStore` (save, get, export, remove), :func:`parse_ref`, the on-disk layout
``history``   one row per version (kind, increments, network, first-second error), table and figure
``__main__``  ``python -m pipeline.skills [--store DIR] list | show | history | export | rm``
============  ==================================================================================
"""

from pipeline.skills.store import (
    DEFAULT_ROOT,
    SkillRef,
    SkillStore,
    SkillStoreWarning,
    StoredVersion,
    UnknownSkillError,
    log_record,
    parse_ref,
    read_version,
)

__all__ = [
    "DEFAULT_ROOT",
    "SkillRef",
    "SkillStore",
    "SkillStoreWarning",
    "StoredVersion",
    "UnknownSkillError",
    "log_record",
    "parse_ref",
    "read_version",
]
