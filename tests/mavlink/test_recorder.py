"""The tlog recorder writes the standard framing that pymavlink and MAVProxy
read, stamps records with the injected clock and flushes at least every second."""

import struct

from pymavlink import mavutil

from companion.core.messages import AnimalObservation, Setpoint
from companion.mavlink import codec as c
from companion.mavlink import dialect
from companion.mavlink.recorder import TlogRecorder, run_log_name

T0 = 1_765_645_502.25   # 2025-12-13 17:05:02.25 UTC


def packets(count=5):
    sender = c.Codec(1, 191)
    return [sender.encode(c.setpoint_to_message(Setpoint(i, float(i), 0, -5), 1)) for i in range(count)]


def test_each_record_is_a_big_endian_microsecond_stamp_then_the_raw_packet(tmp_path):
    # Given two packets
    raw = packets(2)

    # When they are recorded half a second apart
    with TlogRecorder(tmp_path / "a.tlog") as rec:
        rec.record(T0, raw[0])
        rec.record(T0 + 0.5, raw[1])

    # Then the file holds, for each, its big-endian microsecond stamp and then the packet as it was
    data = (tmp_path / "a.tlog").read_bytes()
    assert data == struct.pack(">Q", 1_765_645_502_250_000) + raw[0] + \
        struct.pack(">Q", 1_765_645_502_750_000) + raw[1]


def test_pymavlink_reads_our_tlog_with_our_timestamps(tmp_path):
    # Given a heartbeat, a position and an animal track
    sender = c.Codec(1, 191)
    obs = AnimalObservation(T0, 3, "lion", 10.0, 20.0, 0.0)
    raw = [sender.encode(c.heartbeat_onboard_controller()),
           sender.encode(dialect.MAVLink_local_position_ned_message(5000, 1.5, -2.5, -10.0, 0.1, 0.2, 0.3)),
           sender.encode(c.observation_to_animal_track(obs))]

    # When they are recorded a second apart
    with TlogRecorder(tmp_path / "b.tlog") as rec:
        for k, packet in enumerate(raw):
            rec.record(T0 + k, packet)

    # And pymavlink reads the log back
    log = mavutil.mavlink_connection(str(tmp_path / "b.tlog"))
    got = []
    while (msg := log.recv_msg()) is not None:
        got.append(msg)
    log.close()

    # Then it gets them with our stamps; its global dialect does not know ANIMAL_TRACK:
    # it frames it as unknown, intact
    assert [m.get_type() for m in got] == ["HEARTBEAT", "LOCAL_POSITION_NED", "UNKNOWN_15500"]
    assert [m._timestamp for m in got] == [T0, T0 + 1, T0 + 2]
    assert got[1].x == 1.5 and got[1].z == -10.0
    assert bytes(got[2].get_msgbuf()) == raw[2]


def test_records_reach_the_file_once_a_second_of_log_time_has_passed(tmp_path):
    # Given a recorder without fsync
    path = tmp_path / "c.tlog"
    raw = packets(4)
    rec = TlogRecorder(path, fsync=False)

    # When records come within the first second of log time
    rec.record(T0, raw[0])
    rec.record(T0 + 0.4, raw[1])
    rec.record(T0 + 0.9, raw[2])

    # Then they are not all on disk yet
    on_disk_before = path.stat().st_size
    assert on_disk_before < sum(8 + len(p) for p in raw)

    # And the record at one second flushes them all
    rec.record(T0 + 1.0, raw[3])
    assert path.stat().st_size == sum(8 + len(p) for p in raw)
    rec.close()


def test_quiet_link_is_flushed_by_the_loop_calling_maybe_flush(tmp_path):
    # Given a recorder on a quiet link, two records in
    path = tmp_path / "d.tlog"
    [raw] = packets(1)
    rec = TlogRecorder(path, fsync=False)
    rec.record(T0, raw)
    rec.record(T0 + 0.2, raw)

    # When the loop calls maybe_flush, and a second of log time has passed
    rec.maybe_flush(T0 + 0.5)
    rec.maybe_flush(T0 + 1.2)

    # Then both records are on disk
    assert path.stat().st_size == 2 * (8 + len(raw))
    rec.close()


def test_close_flushes_everything(tmp_path):
    # Given a recorder with three records
    path = tmp_path / "e.tlog"
    raw = packets(3)
    rec = TlogRecorder(path)
    for packet in raw:
        rec.record(T0, packet)

    # When it is closed
    rec.close()

    # Then everything is on disk
    assert path.stat().st_size == sum(8 + len(p) for p in raw)

    # And a record after closing is ignored, without a crash
    rec.record(T0 + 5, raw[0])      # after close: ignored, no crash
    assert rec.records == 3


def test_one_file_per_run_named_by_its_utc_start_time(tmp_path):
    # When two runs start in the same second
    # Then the first's log is named by its UTC start time, and the second gets a file of its own
    assert run_log_name(T0) == "companion-20251213-170502.tlog"
    first = TlogRecorder.for_run(tmp_path / "logs", T0)
    second = TlogRecorder.for_run(tmp_path / "logs", T0)
    assert first.path.name == "companion-20251213-170502.tlog"
    assert second.path.name == "companion-20251213-170502-1.tlog"
    first.close()
    second.close()


def test_write_failure_is_counted_not_raised(tmp_path):
    # Given a recorder whose file cannot be written
    rec = TlogRecorder(tmp_path / "f.tlog")
    rec._file.close()
    rec._file = open(tmp_path / "f.tlog", "rb")    # a file that cannot be written

    # When a packet is recorded
    rec.record(T0, packets(1)[0])

    # Then the failure is counted, not raised
    assert rec.errors == 1 and rec.records == 0
    rec._file.close()


def test_recording_again_to_the_same_path_keeps_only_the_new_run(tmp_path):
    # Given a log already holding a first run's packets
    first, second = packets(3), packets(2)
    with TlogRecorder(tmp_path / "demo.tlog") as rec:
        for k, raw in enumerate(first):
            rec.record(T0 + k, raw)

    # When a second run records to the same path
    with TlogRecorder(tmp_path / "demo.tlog") as rec:
        for k, raw in enumerate(second):
            rec.record(T0 + 100 + k, raw)

    # Then the file holds the second run's packets only
    expected = b"".join(struct.pack(">Q", int(round((T0 + 100 + k) * 1e6))) + raw for k, raw in enumerate(second))
    assert (tmp_path / "demo.tlog").read_bytes() == expected
