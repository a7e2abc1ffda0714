"""The tlog reader: our own logs round-trip (ANIMAL_TRACK included), real
third-party logs read with the counts pymavlink gets, and damaged files are
skipped, counted and reported instead of crashing."""

import collections
import struct

import pytest
from pymavlink import mavutil

from companion.core.errors import LogError
from companion.core.messages import AnimalObservation, Setpoint
from companion.mavlink import codec as c
from companion.mavlink.recorder import TlogRecorder
from companion.mavlink.tlog import read_tlog
from tests.shared_data import LOGS as SHARED_LOGS

LOGS = SHARED_LOGS
DRONEKIT = LOGS / "arducopter_quad_flight_dronekit.tlog"
FSBATT = LOGS / "arducopter_quad_ground_fsbatt.tlog"
T0 = 1_765_645_502.0

needs_logs = pytest.mark.skipif(not DRONEKIT.exists(), reason="shared real logs not present")


def write_log(path, count=20, start=T0):
    sender = c.Codec(1, 1)
    raw = [sender.encode(c.setpoint_to_message(Setpoint(k, float(k), 0, -5), 1)) for k in range(count)]
    with TlogRecorder(path, fsync=False) as rec:
        for k, packet in enumerate(raw):
            rec.record(start + 0.1 * k, packet)
    return raw


def record(t, packet):
    return struct.pack(">Q", round(t * 1e6)) + packet


# ---- our own logs ---------------------------------------------------------------

def test_own_log_reads_back_every_message_with_its_time(tmp_path):
    # Given our own log of 20 setpoints, 0.1 s apart
    write_log(tmp_path / "own.tlog")

    # When it is read
    reader = read_tlog(tmp_path / "own.tlog")
    got = list(reader)

    # Then every message comes back with its time, and the stats say so
    assert [m.x for _, m in got] == [float(k) for k in range(20)]
    assert [t for t, _ in got] == pytest.approx([T0 + 0.1 * k for k in range(20)])
    assert got[3][1]._timestamp == pytest.approx(T0 + 0.3)
    s = reader.stats
    assert (s.packets, s.skipped_chunks, s.truncated) == (20, 0, False)
    assert s.first_time_s == pytest.approx(T0) and s.duration_s == pytest.approx(1.9)


def test_animal_track_decodes_from_a_log(tmp_path):
    # Given a log holding one ANIMAL_TRACK
    obs = AnimalObservation(T0, 9, "black_rhinoceros", 50.0, -20.0, 0.0, confidence=0.75)
    raw = c.Codec(1, 191).encode(c.observation_to_animal_track(obs))
    (tmp_path / "track.tlog").write_bytes(record(T0, raw))

    # When it is read
    [(_, msg)] = list(read_tlog(tmp_path / "track.tlog"))

    # Then the track decodes, back to the observation it came from
    assert msg.get_type() == "ANIMAL_TRACK" and msg.species == "black_rhinoceros"
    assert c.animal_track_to_observation(msg).north_m == 50.0


def test_records_yields_raw_packets_exactly_as_logged(tmp_path):
    # Given our own log of three packets
    raw = write_log(tmp_path / "own.tlog", count=3)

    # Then its records are the packets exactly as logged
    assert [r.raw for r in read_tlog(tmp_path / "own.tlog").records()] == raw


def test_garbage_inside_the_file_is_skipped_and_counted(tmp_path):
    # Given our own log with junk bytes in the middle
    raw = write_log(tmp_path / "own.tlog", count=10)
    data = bytearray((tmp_path / "own.tlog").read_bytes())
    cut = 5 * (8 + len(raw[0]))
    data[cut:cut] = b"\x00\xfd\xfe\x17junk" * 7
    (tmp_path / "junk.tlog").write_bytes(bytes(data))

    # When it is read
    reader = read_tlog(tmp_path / "junk.tlog")

    # Then every message is read, and the junk counted once, byte for byte
    assert [m.x for _, m in reader] == [float(k) for k in range(10)]
    assert reader.stats.corrupt_chunks == 1 and reader.stats.corrupt_bytes == 56


def test_record_with_bad_crc_is_skipped_alone(tmp_path):
    # Given our own log with one payload byte flipped
    raw = write_log(tmp_path / "own.tlog", count=5)
    data = bytearray((tmp_path / "own.tlog").read_bytes())
    data[2 * (8 + len(raw[0])) + 8 + 14] ^= 0xFF      # payload byte of record 2
    (tmp_path / "crc.tlog").write_bytes(bytes(data))

    # When it is read
    reader = read_tlog(tmp_path / "crc.tlog")

    # Then only that record is skipped, and its bad CRC counted
    assert [m.x for _, m in reader] == [0.0, 1.0, 3.0, 4.0]
    assert reader.stats.bad_crc == 1 and reader.stats.corrupt_chunks == 0


def test_corrupt_length_byte_does_not_swallow_the_following_records(tmp_path):
    # Given our own log in which one record claims a 250-byte payload
    raw = write_log(tmp_path / "own.tlog", count=6)
    data = bytearray((tmp_path / "own.tlog").read_bytes())
    data[1 * (8 + len(raw[0])) + 8 + 1] = 250           # record 1 claims a 250-byte payload
    (tmp_path / "len.tlog").write_bytes(bytes(data))

    # When it is read
    reader = read_tlog(tmp_path / "len.tlog")

    # Then only that record is skipped, and the rest read
    assert [m.x for _, m in reader] == [0.0, 2.0, 3.0, 4.0, 5.0]
    assert reader.stats.skipped_chunks == 1


def test_truncated_file_reads_up_to_the_cut_and_says_so(tmp_path):
    # Given our own log cut inside its last record
    write_log(tmp_path / "own.tlog", count=8)
    data = (tmp_path / "own.tlog").read_bytes()
    (tmp_path / "cut.tlog").write_bytes(data[:-10])

    # When it is read
    reader = read_tlog(tmp_path / "cut.tlog")

    # Then the records up to the cut are read, and it says it was truncated
    assert len(list(reader)) == 7
    assert reader.stats.truncated


def test_file_cut_inside_a_timestamp_is_truncated_too(tmp_path):
    # Given our own log followed by part of a timestamp
    write_log(tmp_path / "own.tlog", count=3)
    data = (tmp_path / "own.tlog").read_bytes()
    (tmp_path / "cut.tlog").write_bytes(data + b"\x00\x06\x2f")

    # When it is read
    reader = read_tlog(tmp_path / "cut.tlog")

    # Then every record is read, and it says it was truncated
    assert len(list(reader)) == 3 and reader.stats.truncated


def test_missing_empty_and_non_tlog_files_are_log_errors_naming_the_file(tmp_path):
    # When the file is missing, empty or text
    # Then reading it is a LogError that names it and says what is wrong
    with pytest.raises(LogError, match="nope.tlog: no such file"):
        read_tlog(tmp_path / "nope.tlog")
    (tmp_path / "empty.tlog").write_bytes(b"")
    with pytest.raises(LogError, match="empty file"):
        read_tlog(tmp_path / "empty.tlog")
    (tmp_path / "text.tlog").write_text("this is a text file, not telemetry\n" * 20)
    with pytest.raises(LogError, match="text.tlog: no MAVLink packets"):
        list(read_tlog(tmp_path / "text.tlog"))


# ---- real logs ------------------------------------------------------------------

@pytest.fixture(scope="module")
def dronekit():
    reader = read_tlog(DRONEKIT)
    counts = collections.Counter(m.get_type() for _, m in reader)
    return reader.stats, counts


@needs_logs
def test_dronekit_mavlink1_log_reads_with_the_counts_pymavlink_gets(dronekit):
    # Figures from pymavlink 2.4.50's mavlogfile on the same file (see
    # ../shared/data/logs/README.md): 76791 records, 1314 BAD_DATA (bad CRC),
    # 1161 LOCAL_POSITION_NED, 2833 GLOBAL_POSITION_INT, 1377 s.
    stats, counts = dronekit
    assert stats.packets + stats.unknown + stats.bad_crc == 76791
    assert stats.bad_crc == 1314 and stats.skipped_chunks == 1314
    assert counts["LOCAL_POSITION_NED"] == 1161
    assert counts["GLOBAL_POSITION_INT"] == 2833
    assert counts["HEARTBEAT"] == 2421 and counts["ATTITUDE"] == 2829
    assert stats.duration_s == pytest.approx(1377, abs=1)


@needs_logs
def test_dronekit_log_ends_in_a_cut_heartbeat(dronekit):
    stats, _ = dronekit
    assert stats.truncated and stats.corrupt_bytes == 19


@needs_logs
def test_ground_log_matches_pymavlink_type_by_type_and_has_no_local_position():
    # When the same ground log is counted by us and by pymavlink
    ours = collections.Counter(m.get_type() for _, m in read_tlog(FSBATT))
    log = mavutil.mavlink_connection(str(FSBATT))
    theirs = collections.Counter()
    while (msg := log.recv_msg()) is not None:
        theirs[msg.get_type()] += 1
    log.close()

    # Then it has no local position, and every type we read counts as pymavlink counts it
    assert "LOCAL_POSITION_NED" not in ours
    assert ours["GLOBAL_POSITION_INT"] == 26
    assert {k: v for k, v in theirs.items() if k in ours} == dict(ours)
    assert set(ours) <= set(theirs)
