"""The exceptions for what a user must fix: bad input data (:class:`DataError`) and a configuration
the pipeline cannot run (:class:`ConfigError`).

Every problem with a demonstration log or a demonstration -- a truncated or corrupted file, a
missing topic, a NaN sample, a gap, a stuck button -- raises :class:`DataError`.  Messages name
the file, and where it applies the topic, the field, the time (seconds) or byte offset, and what
was expected, so a user can find the fault without a traceback from a third-party library.
"""

from __future__ import annotations


class DataError(ValueError):
    """Bad input data: a log or demonstration that cannot be used as it is.

    Subclasses :class:`ValueError` so callers that already catch ``ValueError`` keep working.
    """


class ConfigError(ValueError):
    """A configuration the schema accepts but the pipeline cannot run: an unknown stage name, a value
    outside its range (:func:`pipeline.config.validation.validate`), a library parameter refused in a stage.

    The message names the key, the value and what was expected.
    """
