"""Bad files (pipeline.logs.scan): truncated and unfinished files salvaged or refused, corruption
located by byte offset, and files that are not logs at all."""

from __future__ import annotations

import pytest
from numpy.testing import assert_array_equal

from pipeline.logs.reader import read_log
from pipeline.logs.writer import write_log
from pipeline.runtime.errors import DataError
from tests._data_helpers import (
    ALL_TOPICS,
    REPO,
    assert_same_log,
    first_offset,
    record_offsets,
    synthetic_log,
    write_cdr_file,
)


@pytest.fixture(scope="module")
def cdr_file(tmp_path_factory):
    return write_cdr_file(tmp_path_factory.mktemp("scan") / "log.mcap")


def test_truncated_file_salvages_the_messages_before_the_break(cdr_file, tmp_path):
    raw = cdr_file.read_bytes()
    p = tmp_path / "cut.mcap"
    p.write_bytes(raw[: len(raw) // 2])
    with pytest.warns(UserWarning, match=r"truncated.*byte offset \d+.*salvaged the \d+ messages"):
        log = read_log(p, ALL_TOPICS)
    full = synthetic_log()
    n = len(log.t)
    assert 0 < n < len(full.t)
    assert_array_equal(log.position, full.position[:n])


def test_salvage_warning_points_at_the_caller_of_read_log(cdr_file, tmp_path):
    raw = cdr_file.read_bytes()
    p = tmp_path / "cut.mcap"
    p.write_bytes(raw[: len(raw) // 2])
    with pytest.warns(UserWarning, match="salvaged") as record:
        read_log(p, ALL_TOPICS)
    assert record[0].filename == __file__


def test_truncated_file_refused(cdr_file, tmp_path):
    raw = cdr_file.read_bytes()
    p = tmp_path / "cut.mcap"
    p.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(
        DataError, match=rf"cut.mcap: truncated MCAP file.*byte offset \d+.*ends at byte {len(raw) // 2}"
    ):
        read_log(p, on_truncated="refuse")


def test_unfinished_file_without_footer(cdr_file, tmp_path):
    raw = cdr_file.read_bytes()
    end = first_offset(raw, 0x0F)  # DataEnd: cut there, as a recorder killed after its last flush
    p = tmp_path / "unfinished.mcap"
    p.write_bytes(raw[:end])
    with pytest.raises(DataError, match=r"unfinished MCAP file: no footer"):
        read_log(p, on_truncated="refuse")
    with pytest.warns(UserWarning, match="no footer"):
        log = read_log(p, ALL_TOPICS)
    assert_same_log(synthetic_log(), log)  # every chunk had been flushed


def test_corrupted_chunk_fails_its_crc(tmp_path):
    p = tmp_path / "plain.mcap"
    write_log(p, synthetic_log(), compression="none")
    raw = bytearray(p.read_bytes())
    chunk = first_offset(bytes(raw), 0x06)
    raw[chunk + 9 + 500] ^= 0xFF
    p.write_bytes(bytes(raw))
    with pytest.raises(DataError, match=rf"plain.mcap: corrupted chunk at byte offset {chunk}: CRC mismatch"):
        read_log(p)


def test_corrupted_record_outside_chunk_crc_fails_the_data_section_crc(tmp_path):
    p = tmp_path / "hdr.mcap"
    write_log(p, synthetic_log())
    raw = bytearray(p.read_bytes())
    chunk = first_offset(bytes(raw), 0x06)
    raw[chunk + 9 + 3] ^= 0x01  # the chunk's message_start_time: covered by the data CRC only
    p.write_bytes(bytes(raw))
    with pytest.raises(
        DataError,
        match=r"hdr.mcap: corrupted MCAP file: data-section CRC mismatch \(DataEnd at byte offset \d+\)",
    ):
        read_log(p)


def test_corrupted_compressed_chunk(cdr_file, tmp_path):
    raw = bytearray(cdr_file.read_bytes())
    chunk = first_offset(bytes(raw), 0x06)
    for k in range(200, 260):
        raw[chunk + k] ^= 0x5A
    p = tmp_path / "bad.mcap"
    p.write_bytes(bytes(raw))
    with pytest.raises(DataError, match=rf"bad.mcap: corrupted chunk at byte offset {chunk}"):
        read_log(p)


def test_not_an_mcap_file(tmp_path):
    p = tmp_path / "notes.mcap"
    p.write_text("this is a text file, not a log\n")
    with pytest.raises(DataError, match=r"notes.mcap: not an MCAP file \(byte 0"):
        read_log(p)


def test_empty_file(tmp_path):
    p = tmp_path / "empty.mcap"
    p.write_bytes(b"")
    with pytest.raises(DataError, match=r"empty.mcap: empty file \(0 bytes\)"):
        read_log(p)


def test_missing_file(tmp_path):
    with pytest.raises(DataError, match="nope.mcap: no such file"):
        read_log(tmp_path / "nope.mcap")


def test_record_offsets_helper_sees_a_whole_file(cdr_file):
    raw = cdr_file.read_bytes()
    ops = [op for _, op, _ in record_offsets(raw)]
    assert ops[0] == 0x01 and ops[-1] == 0x02 and 0x06 in ops and 0x0F in ops


def test_a_damaged_length_in_a_whole_file_is_refused_with_its_offset(tmp_path):
    """A chunk declaring more bytes than the file has, in a file that still ends with its footer, is
    corruption: salvaging it as a truncation would drop the rest of a whole file with exit 0."""
    raw = bytearray((REPO / "data" / "lasa" / "Angle.mcap").read_bytes())
    chunks = [o for o, op, _ in record_offsets(bytes(raw)) if op == 0x06]
    raw[chunks[1] + 1 : chunks[1] + 9] = (10**9).to_bytes(8, "little")
    p = tmp_path / "length.mcap"
    p.write_bytes(raw)
    with pytest.raises(
        DataError, match=rf"corrupted MCAP record at byte offset {chunks[1]} .*a damaged length"
    ):
        read_log(p)


def test_a_cut_inside_the_header_says_so_not_that_a_topic_is_missing(cdr_file, tmp_path):
    p = tmp_path / "header.mcap"
    p.write_bytes(cdr_file.read_bytes()[:30])
    with pytest.raises(DataError, match=r"truncated MCAP file.*byte offset 8.*nothing to salvage"):
        read_log(p)
