"""The JSON encoding (pipeline.logs.json_codec): round trip, the schema in the file, mcap's
decoder-factory interface, and a bad field named with its stamp."""

from __future__ import annotations

import json

import pytest
from mcap.reader import make_reader
from mcap.writer import Writer as McapWriter
from numpy.testing import assert_array_equal

from pipeline.logs.json_codec import HAPTIC_SAMPLE_SCHEMA, HAPTIC_SAMPLE_SCHEMA_NAME, JsonDecoderFactory
from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.runtime.errors import DataError
from tests._data_helpers import T0, assert_same_log, synthetic_log


def test_json_round_trip(tmp_path):
    p = tmp_path / "log.json.mcap"
    log = synthetic_log(joints=False)
    # JSON carries button state per sample: put the events on sample times
    log.button_t = log.t[[100, 600, 800, 1300]]
    write_log(p, log, encoding="json", button_field="grey")
    back = read_log(p, button_field="grey")
    assert_same_log(log, back, joints=False)
    assert back.topics_found == {"/phantom/pose": HAPTIC_SAMPLE_SCHEMA_NAME}
    with open(p, "rb") as fh:
        summary = make_reader(fh).get_summary()
    (schema,) = summary.schemas.values()
    assert (schema.encoding, json.loads(schema.data)) == ("jsonschema", HAPTIC_SAMPLE_SCHEMA)


def test_json_decoder_factory_plugs_into_mcap(tmp_path):
    p = tmp_path / "log.json.mcap"
    log = synthetic_log(n=20, joints=False)
    write_log(p, log, encoding="json")
    with open(p, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[JsonDecoderFactory()])
        msgs = [m.decoded_message for m in reader.iter_decoded_messages()]
    assert_array_equal([m["position"] for m in msgs], log.position)


def test_json_sample_follows_schema(tmp_path):
    p = tmp_path / "log.json.mcap"
    write_log(p, synthetic_log(n=5, joints=False), encoding="json")
    with open(p, "rb") as fh:
        msgs = [json.loads(m.data) for _, _, m in make_reader(fh).iter_messages()]
    props = HAPTIC_SAMPLE_SCHEMA["properties"]
    for m in msgs:
        assert set(HAPTIC_SAMPLE_SCHEMA["required"]) <= set(m) <= set(props)
        assert len(m["position"]) == 3 and len(m["force"]) == 3
        assert isinstance(m["buttons"]["data"], bool)


def test_json_bad_field_names_field_and_time(tmp_path):
    p = tmp_path / "j.mcap"
    with open(p, "wb") as fh:
        w = McapWriter(fh)
        w.start()
        schema = json.dumps(HAPTIC_SAMPLE_SCHEMA).encode()
        sid = w.register_schema(HAPTIC_SAMPLE_SCHEMA_NAME, "jsonschema", schema)
        cid = w.register_channel("/phantom/pose", "json", sid)
        w.add_message(
            cid,
            log_time=T0,
            publish_time=T0,
            data=json.dumps(
                {"stamp": {"sec": 1700000000, "nanosec": 500000000}, "position": [0.1, 0.2]}
            ).encode(),
        )
        w.finish()
    with pytest.raises(
        DataError,
        match=r"j.mcap: topic /phantom/pose: field 'position' at stamp 1700000000.500000000 s "
        r"is \[0.1, 0.2\]; expected 3 numbers",
    ):
        read_log(p)
