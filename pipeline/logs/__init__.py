"""Haptic demonstration logs stored as MCAP: the data model, the two encodings, reading, writing.

One concept per module:

* :mod:`pipeline.logs.haptic_log` -- the data model (:class:`~pipeline.logs.haptic_log.Topics`,
  :class:`~pipeline.logs.haptic_log.HapticLog`), the ROS 2 type names and the time base;
* :mod:`pipeline.logs.cdr` -- the ROS 2 CDR codec: message definitions (``MSGDEFS``), the fast
  vectorised PoseStamped encode/decode and the checked generic decoder/encoder;
* :mod:`pipeline.logs.json_codec` -- the JSON sample schema (``HAPTIC_SAMPLE_SCHEMA``),
  ``JsonDecoderFactory`` and the JSON sample encode/decode;
* :mod:`pipeline.logs.scan` -- reading a file in one CRC-validated pass, classifying a break
  (truncation vs corruption) and salvaging the messages before it;
* :mod:`pipeline.logs.reader` -- :func:`~pipeline.logs.reader.read_log`, scan -> ``HapticLog``;
* :mod:`pipeline.logs.writer` -- :func:`~pipeline.logs.writer.write_log`, ``HapticLog`` -> file.

Import from the modules (``from pipeline.logs.reader import read_log``); this file re-exports
nothing, so importing one module does not pull in the others.  The package depends only on
:mod:`pipeline.errors` within the project.
"""
