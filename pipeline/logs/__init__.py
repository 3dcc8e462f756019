"""Haptic demonstration recordings, in every form a lab has: the data model, the containers, the
encodings, the message shapes, reading and writing.

One concept per module:

* :mod:`pipeline.logs.haptic_log` -- the data model (:class:`~pipeline.logs.haptic_log.Topics`,
  :class:`~pipeline.logs.haptic_log.HapticLog`), the ROS 2 type names and the two clocks;
* :mod:`pipeline.logs.sources` -- what ``data.files`` names (files, rosbag2 directories, globs) as
  recordings, each read once, each its own case;
* :mod:`pipeline.logs.stream` -- what every container is read into: per-topic streams of serialised
  messages in file order (:class:`~pipeline.logs.stream.BagData`);
* :mod:`pipeline.logs.bags` -- opening ``.mcap`` files, rosbag2 directories (MCAP or sqlite3 storage,
  split files in order), ``.db3`` files and ROS 1 ``.bag`` files;
* :mod:`pipeline.logs.typestore` -- the message definitions: the bag's own, the haptic drivers' shipped
  in ``msgdefs/``, the user's ``msg_paths``, and the standard ROS types;
* :mod:`pipeline.logs.scan` -- reading an MCAP file in one CRC-validated pass, classifying a break
  (truncation vs corruption) and salvaging the messages before it;
* :mod:`pipeline.logs.cdr` -- the ROS 2 CDR codec: message definitions (``MSGDEFS``), the fast
  vectorised PoseStamped encode/decode and the checked generic decoder/encoder;
* :mod:`pipeline.logs.json_codec` -- the JSON sample schema (``HAPTIC_SAMPLE_SCHEMA``) and its codec;
* :mod:`pipeline.logs.shapes` -- the pose, button, wrench and joints in the message shapes real drivers
  publish;
* :mod:`pipeline.robots.haptic_devices` -- device models whose forward kinematics give the pose of a
  joints-only log;
* :mod:`pipeline.logs.modes` -- the reader's modes (:class:`~pipeline.logs.modes.StampSource`,
  :class:`~pipeline.logs.modes.OnTruncated`);
* :mod:`pipeline.logs.reader` -- :func:`~pipeline.logs.reader.read_log`, recording -> ``HapticLog``;
* :mod:`pipeline.logs.writer` -- :func:`~pipeline.logs.writer.write_log`, ``HapticLog`` -> MCAP file.

Import from the modules (``from pipeline.logs.reader import read_log``); this file re-exports
nothing, so importing one module does not pull in the others.  The package depends only on
:mod:`pipeline.runtime.errors` within the project.
"""
