"""companion.logs: flown trajectories out of eight real, externally produced logs.

The logs are read where they live (../shared/data/logs, see its README for
origin and licence); nothing is copied into the repository. Damaged variants
(cut short, bytes overwritten, LOCAL_POSITION_NED removed) are written to
tmp_path.

Every expected figure below was computed independently of companion code, by
a scratch script that looped over the raw files with pymavlink 2.4.50
(`mavutil.mavlink_connection(path, dialect="ardupilotmega").recv_match()`,
`DFReader.DFReader_binary/_text(path).recv_msg()`) and pyulog 1.3.0
(`ULog(path).data_list`), counting messages and taking min/max of the raw
position fields; for GPS-only logs it projected lat/lon with a plain
equirectangular formula (not companion.core.frames). Times are seconds from the
first message of the log.
"""


import numpy as np
import pytest

from companion.core.errors import LogError
from companion.logs import NoPosition, read_trajectory, sniff
from tests.shared_data import LOGS as SHARED_LOGS

LOGS = SHARED_LOGS
DRONEKIT = LOGS / "arducopter_quad_flight_dronekit.tlog"
FSBATT = LOGS / "arducopter_quad_ground_fsbatt.tlog"
QUADPLANE = LOGS / "arduplane_quadplane_sitl_vtol.tlog"
LOG171 = LOGS / "arducopter_quad_flight_log171.bin"
MECHFAIL = LOGS / "arducopter31_quad_mechanical_fail.log"
PX4_EVENTS = LOGS / "px4_sitl_quad_takeoff_land_events.ulg"
PX4_RTL = LOGS / "px4_sitl_quad_takeoff_rtl.ulg"
CUBEORANGE = LOGS / "px4_cubeorange_vtol_hover.ulg"

pytestmark = pytest.mark.skipif(not LOGS.is_dir(), reason="real logs not present")


@pytest.fixture(scope="module")
def dronekit():
    return read_trajectory(DRONEKIT)


@pytest.fixture(scope="module")
def quadplane():
    return read_trajectory(QUADPLANE)


@pytest.fixture(scope="module")
def log171():
    return read_trajectory(LOG171)


@pytest.fixture(scope="module")
def mechfail():
    return read_trajectory(MECHFAIL)


@pytest.fixture(scope="module")
def ulogs():
    return {path.name: read_trajectory(path) for path in (PX4_EVENTS, PX4_RTL, CUBEORANGE)}


def extent(t):
    e = t.extent()
    return [e.north_min_m, e.north_max_m, e.east_min_m, e.east_max_m, e.down_min_m, e.down_max_m]


# ---- dronekit tlog: a real ArduCopter quad, 1314 corrupt chunks, cut short ----------

def test_dronekit_tlog_track_comes_from_local_position_ned(dronekit):
    # pymavlink: 1161 LOCAL_POSITION_NED, first at 461.843 s, last at 1037.427 s.
    assert dronekit.source == "LOCAL_POSITION_NED"
    assert len(dronekit) == 1161
    assert dronekit.time_s[0] == pytest.approx(461.843, abs=1e-3)
    assert dronekit.time_s[-1] == pytest.approx(1037.427, abs=1e-3)
    assert dronekit.origin is None                    # the autopilot's own local frame


def test_dronekit_tlog_extent_matches_the_raw_messages(dronekit):
    # pymavlink min/max of LOCAL_POSITION_NED x, y, z.
    assert extent(dronekit) == pytest.approx([-1.591, 39.906, -25.146, 22.271, -12.919, 1.078], abs=2e-3)
    assert dronekit.vn_m_s is not None and len(dronekit.vn_m_s) == 1161


def test_dronekit_tlog_counts_match_pymavlink(dronekit):
    # pymavlink: 75477 good messages of 35 types, 1314 BAD_DATA, 1377.029 s first to last.
    s = dronekit.stats
    assert s.format == "tlog"
    assert s.packets == 75477
    assert s.corrupt_chunks == 1314
    assert len(s.message_counts) == 35
    assert s.message_counts["GLOBAL_POSITION_INT"] == 2833
    assert s.message_counts["PARAM_VALUE"] == 497
    assert s.log_duration_s == pytest.approx(1377.029, abs=1e-3)


def test_dronekit_tlog_is_cut_inside_its_last_record_and_says_so(dronekit):
    # The file is exactly 665 x 4096 bytes; its last record (a HEARTBEAT of 25
    # bytes) has only 19 (checked by hand with a hex dump).
    assert DRONEKIT.stat().st_size == 665 * 4096
    assert dronekit.stats.truncated
    assert any("ends inside a record" in w for w in dronekit.warnings)


def test_dronekit_tlog_vehicle_is_a_quadrotor_not_the_gcs(dronekit):
    # HEARTBEATs: 1/1 type 2 autopilot 3 (ArduPilot) x1047, 255/0 type 6 (GCS) x1374.
    assert dronekit.vehicle == "QUADROTOR" and dronekit.mav_type == 2
    assert dronekit.is_multicopter is True
    assert not any("not a multicopter" in w for w in dronekit.warnings)
    assert not dronekit.stats.has_companion


def test_without_local_position_ned_the_global_fallback_matches_the_ekf_track(dronekit, tmp_path):
    # Given the dronekit log with every LOCAL_POSITION_NED record removed
    # (GLOBAL_POSITION_INT about the first fix is a frame that differs from the EKF's
    # by its origin only)
    stripped = tmp_path / "no_lpn.tlog"
    stripped.write_bytes(without_message(DRONEKIT.read_bytes(), LOCAL_POSITION_NED_ID))

    # When it is read
    fallback = read_trajectory(stripped)

    # Then the track falls back to GLOBAL_POSITION_INT about the first fix
    assert fallback.source == "GLOBAL_POSITION_INT about the first fix"
    assert len(fallback) == 2684           # pymavlink: GLOBAL_POSITION_INT with lat/lon != 0
    assert fallback.origin is not None

    # And after a constant offset it agrees with the EKF track to better than a metre
    residual = fallback.at(dronekit.time_s) - dronekit.positions_ned()
    residual -= residual.mean(axis=0)
    assert np.abs(residual).max() < 1.0


LOCAL_POSITION_NED_ID = 32


def without_message(data: bytes, msg_id: int) -> bytes:
    """The tlog minus every record of one MAVLink 1 message id. A plain walk
    by the length byte: every record of this file frames (its 1314 corrupt
    chunks are whole packets with a bad CRC), except the cut last one."""
    out, pos = bytearray(), 0
    while pos + 8 + 6 <= len(data):
        assert data[pos + 8] == 0xFE, pos        # MAVLink 1 only in this log
        end = pos + 8 + 6 + data[pos + 9] + 2
        if data[pos + 13] != msg_id:
            out += data[pos:end]
        pos = end
    return bytes(out)


# ---- fs-batt: a tlog named .log, on the ground without a GPS fix ------------------

def test_content_not_the_name_decides_the_format(tmp_path):
    # Given the fs-batt log, named fs-batt.log where it came from, though it is a tlog
    renamed = tmp_path / "fs-batt.log"
    renamed.write_bytes(FSBATT.read_bytes())

    # Then its content, not its name, says tlog
    assert sniff(renamed) == "tlog"


def test_a_log_without_any_fix_is_a_clear_error_that_still_carries_what_was_read():
    # Given a log whose 26 GLOBAL_POSITION_INT are all lat=lon=0, GPS_RAW_INT fix_type 1,
    # no LOCAL_POSITION_NED; 1280 messages of 31 types over 20.235 s (pymavlink)
    # When it is read
    # Then there is no usable position, and the error names the file and carries what was read
    with pytest.raises(NoPosition, match="no usable position") as caught:
        read_trajectory(FSBATT)
    err = caught.value
    assert err.file == str(FSBATT)
    assert err.stats.packets == 1280 and len(err.stats.message_counts) == 31
    assert err.stats.log_duration_s == pytest.approx(20.235, abs=1e-3)
    assert err.vehicle == "QUADROTOR"


# ---- QuadPlane SITL: a fixed-wing HEARTBEAT ---------------------------------------

def test_quadplane_is_read_but_warned_about_as_not_a_multicopter(quadplane):
    # pymavlink: HEARTBEAT 1/1 type 1 (FIXED_WING) x199 only.
    assert quadplane.vehicle == "FIXED_WING" and quadplane.is_multicopter is False
    assert any("not a multicopter" in w for w in quadplane.warnings)


def test_quadplane_track_matches_the_raw_messages(quadplane):
    # pymavlink: 807 LOCAL_POSITION_NED from 0.009 s to 207.602 s; 23894 messages, 41 types.
    assert len(quadplane) == 807
    assert quadplane.time_s[0] == pytest.approx(0.009, abs=1e-3)
    assert quadplane.time_s[-1] == pytest.approx(207.602, abs=1e-3)
    assert extent(quadplane) == pytest.approx([-255.866, 311.225, -124.278, 53.597, -63.350, 2.680], abs=2e-3)
    assert quadplane.stats.packets == 23894 and len(quadplane.stats.message_counts) == 41
    assert quadplane.stats.corrupt_chunks == 0 and not quadplane.stats.truncated


# ---- DataFlash ------------------------------------------------------------------

def test_log171_bin_track_comes_from_ekf1_without_pos(log171):
    # DFReader: no POS; EKF1 x2383 from 0.019 s, PN -0.045..79.123, PE -26.195..7.913,
    # PD -11.106..15.264; 91530 messages of 37 types over 242.612 s.
    assert log171.source == "EKF1 PN/PE/PD"
    assert len(log171) == 2383
    assert log171.time_s[0] == pytest.approx(0.019, abs=1e-3)
    assert extent(log171) == pytest.approx([-0.045, 79.123, -26.195, 7.913, -11.106, 15.264], abs=2e-3)
    assert log171.stats.format == "dataflash-bin"
    assert log171.stats.packets == 91530 and len(log171.stats.message_counts) == 37
    assert log171.stats.log_duration_s == pytest.approx(242.612, abs=1e-3)
    assert log171.stats.corrupt_chunks == 0 and not log171.stats.truncated


def test_log171_vehicle_is_the_copter_firmware(log171):
    # MSG "APM:Copter V3.3-dev (ae3192b8)", "Frame: QUAD".
    assert log171.vehicle.startswith("APM:Copter V3.3-dev") and "QUAD" in log171.vehicle
    assert log171.is_multicopter is True


def test_text_dataflash_track_comes_from_gps_about_the_first_fix(mechfail):
    # DFReader_text: 7772 messages of 16 types; GPS x551 all with Status 3, over
    # 110.139 s; equirectangular projection about the first fix: north
    # -1.712..608.436 m, east -0.077..158.528 m, down -103.0..0.0 m.
    assert mechfail.source == "GPS about the first fix"
    assert len(mechfail) == 551
    assert mechfail.duration_s == pytest.approx(110.139, abs=1e-3)
    assert extent(mechfail) == pytest.approx([-1.712, 608.436, -0.077, 158.528, -103.0, 0.0], abs=0.5)
    assert mechfail.stats.format == "dataflash-text"
    assert mechfail.stats.packets == 7772 and len(mechfail.stats.message_counts) == 16
    assert mechfail.vehicle.startswith("ArduCopter V3.1") and mechfail.is_multicopter is True
    assert any("no per-line clock" in w for w in mechfail.warnings)


# ---- ULog -------------------------------------------------------------------------

@pytest.mark.parametrize("name, samples, span_s, down", [
    # pyulog: vehicle_local_position sample count, last - first timestamp, z min/max.
    ("px4_sitl_quad_takeoff_land_events.ulg", 313, 31.104, (-2.1595, 0.4210)),
    ("px4_sitl_quad_takeoff_rtl.ulg", 555, 56.283, (-2.4903, 0.2785)),
    ("px4_cubeorange_vtol_hover.ulg", 636, 6.496, (-1.1831, -0.1325)),
])
def test_ulog_track_comes_from_vehicle_local_position(ulogs, name, samples, span_s, down):
    t = ulogs[name]
    assert t.source == "vehicle_local_position"
    assert len(t) == samples
    assert t.duration_s == pytest.approx(span_s, abs=1e-3)
    e = t.extent()
    assert (e.down_min_m, e.down_max_m) == pytest.approx(down, abs=1e-3)
    assert t.stats.format == "ulog"


def test_ulog_topic_counts_match_pyulog(ulogs):
    # pyulog: len(data_list) 69 / 29 / 70 (topic instances); vehicle_local_position samples.
    assert len(ulogs["px4_sitl_quad_takeoff_land_events.ulg"].stats.message_counts) == 69
    assert len(ulogs["px4_sitl_quad_takeoff_rtl.ulg"].stats.message_counts) == 29
    assert len(ulogs["px4_cubeorange_vtol_hover.ulg"].stats.message_counts) == 70
    assert ulogs["px4_sitl_quad_takeoff_rtl.ulg"].stats.message_counts["vehicle_local_position"] == 555


def test_px4_sitl_quads_are_multicopters_with_their_ekf_origin(ulogs):
    # pyulog: vehicle_status.system_type 2, is_vtol 0; ref_lat 47.3977418 once valid.
    t = ulogs["px4_sitl_quad_takeoff_land_events.ulg"]
    assert t.mav_type == 2 and t.is_multicopter is True
    assert t.origin is not None and t.origin.lat_deg == pytest.approx(47.3977418, abs=1e-6)


def test_cubeorange_vtol_is_warned_about_and_its_early_samples_do_not_underflow(ulogs):
    # pyulog: system_type 22, is_vtol 1; vehicle_status starts 0.088 s and
    # safety 0.865 s before the header's start_timestamp; one `mission` sample
    # 1174 s late. Signed times: the log starts at the earliest sample.
    t = ulogs["px4_cubeorange_vtol_hover.ulg"]
    assert t.mav_type == 22 and t.is_multicopter is False
    assert any("VTOL" in w and "not a multicopter" in w for w in t.warnings)
    assert any("before the header" in w for w in t.warnings)
    assert t.time_s[0] == pytest.approx(0.865353 + 0.012745, abs=1e-5)
    assert t.stats.log_duration_s < 10          # not the 1174 s the stray sample would give
    assert np.all(np.diff(t.time_s) >= 0)


# ---- damage: truncation, corrupt bytes, not a log at all --------------------------

def test_a_truncated_tlog_replays_up_to_the_cut(quadplane, tmp_path):
    # Given a tlog cut in the middle of a record, about t = 100 s
    data = QUADPLANE.read_bytes()
    cut = tmp_path / "cut.tlog"
    cut.write_bytes(data[:len(data) // 2 + 5])        # mid-record, about t = 100 s

    # When it is read
    t = read_trajectory(cut)

    # Then it says it was cut inside a record, and ends early
    assert t.stats.truncated
    assert any("ends inside a record" in w for w in t.warnings)
    assert 0 < len(t) < len(quadplane)
    assert t.time_s[-1] < quadplane.time_s[-1]

    # And up to the cut it is the same track
    assert np.array_equal(t.north_m, quadplane.north_m[:len(t)])


def test_corrupt_bytes_in_a_tlog_are_skipped_and_counted(quadplane, tmp_path):
    # Given a tlog with three 500-byte runs of random bytes written over it
    data = bytearray(QUADPLANE.read_bytes())
    rng = np.random.default_rng(5)
    for start in (100_000, 400_000, 700_000):
        data[start:start + 500] = rng.integers(0, 256, 500, dtype=np.uint8).tobytes()
    damaged = tmp_path / "damaged.tlog"
    damaged.write_bytes(bytes(data))

    # When it is read
    t = read_trajectory(damaged)

    # Then the corrupt chunks are counted and warned about
    assert t.stats.corrupt_chunks >= 3
    assert any("corrupt" in w for w in t.warnings)

    # And three 500-byte holes cost a few dozen records (a position sample or
    # two at most), not the flight
    assert quadplane.stats.packets - 100 < t.stats.packets < quadplane.stats.packets - 20
    assert len(quadplane) - 5 <= len(t) <= len(quadplane)


def test_a_truncated_dataflash_log_replays_up_to_the_cut(log171, tmp_path):
    # Given a binary DataFlash log cut a third of the way in
    data = LOG171.read_bytes()
    cut = tmp_path / "cut.bin"
    cut.write_bytes(data[:len(data) // 3 + 7])

    # When it is read
    t = read_trajectory(cut)

    # Then it says it was cut, and reads the same track up to the cut
    assert t.stats.truncated and any("cut" in w for w in t.warnings)
    assert 0 < len(t) < len(log171)
    assert np.array_equal(t.north_m, log171.north_m[:len(t)])


def test_garbage_inside_a_dataflash_log_is_skipped_and_counted(log171, tmp_path):
    # Given a binary DataFlash log with 300 bytes of zeros written over it
    data = bytearray(LOG171.read_bytes())
    data[1_000_000:1_000_300] = bytes(300)
    damaged = tmp_path / "damaged.bin"
    damaged.write_bytes(bytes(data))

    # When it is read
    t = read_trajectory(damaged)

    # Then the garbage is counted, and only a few samples are lost
    assert t.stats.corrupt_chunks >= 1 and t.stats.corrupt_bytes >= 250
    assert len(log171) - 10 < len(t) <= len(log171)


def test_a_truncated_ulog_replays_up_to_the_cut(ulogs, tmp_path):
    # Given a ULog cut halfway
    full = ulogs["px4_sitl_quad_takeoff_rtl.ulg"]
    data = PX4_RTL.read_bytes()
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[:len(data) // 2 + 3])

    # When it is read
    t = read_trajectory(cut)

    # Then it says it was cut, and keeps the track before it
    assert t.stats.truncated and any("cut" in w for w in t.warnings)
    assert 0 < len(t) < len(full)


def test_an_empty_file_is_an_error_naming_it(tmp_path):
    # Given an empty file
    empty = tmp_path / "empty.tlog"
    empty.write_bytes(b"")

    # Then reading it is an error naming it
    with pytest.raises(LogError, match="empty") as caught:
        read_trajectory(empty)
    assert caught.value.file == str(empty)


@pytest.mark.parametrize("content", [b"hello, this is not a flight log\n", bytes(range(256)) * 40])
def test_an_unknown_file_is_an_error_naming_it(tmp_path, content):
    # Given a file that is no flight log
    junk = tmp_path / "junk.bin"
    junk.write_bytes(content)

    # Then reading it is an error naming it
    with pytest.raises(LogError, match="unknown log format") as caught:
        read_trajectory(junk)
    assert str(junk) in str(caught.value)


def test_a_missing_file_or_a_directory_is_an_error_naming_it(tmp_path):
    with pytest.raises(LogError, match="no such file"):
        read_trajectory(tmp_path / "nope.ulg")
    with pytest.raises(LogError, match="directory"):
        read_trajectory(tmp_path)


@pytest.mark.parametrize("path, size", [(LOG171, 4000), (PX4_RTL, 3000), (MECHFAIL, 2500)])
def test_a_log_cut_right_after_its_header_never_crashes(tmp_path, path, size):
    # Given a log cut so soon after its header that there is no position at all
    stub = tmp_path / ("stub" + path.suffix)
    stub.write_bytes(path.read_bytes()[:size])

    # Then reading it is a LogError, not a traceback
    with pytest.raises(LogError):
        read_trajectory(stub)


def test_undecodable_bytes_in_a_text_dataflash_log_are_skipped_and_counted(mechfail, tmp_path):
    # Given a text DataFlash log with bytes that are not UTF-8
    data = bytearray(MECHFAIL.read_bytes())
    data[150_000:150_040] = bytes([0xFF, 0xFE] * 20)     # not UTF-8: DFReader_text alone would raise
    damaged = tmp_path / "damaged.log"
    damaged.write_bytes(bytes(data))

    # When it is read
    t = read_trajectory(damaged)

    # Then the bad line is counted and warned about, and a sample or two lost at most
    assert t.stats.corrupt_chunks == 1 and any("corrupt" in w for w in t.warnings)
    assert len(mechfail) - 2 <= len(t) <= len(mechfail)


def test_a_truncated_text_dataflash_log_replays_up_to_the_cut(mechfail, tmp_path):
    # Given a text DataFlash log cut in the middle of a line
    data = MECHFAIL.read_bytes()
    cut = tmp_path / "cut.log"
    cut.write_bytes(data[:len(data) // 2 + 11])           # mid-line

    # When it is read
    t = read_trajectory(cut)

    # Then it says it was cut, and keeps the track before it
    assert t.stats.truncated and any("cut" in w for w in t.warnings)
    assert 0 < len(t) < len(mechfail)


@pytest.mark.parametrize("path", [QUADPLANE, LOG171, MECHFAIL, PX4_EVENTS])
@pytest.mark.parametrize("fraction", [0.013, 0.071])
def test_any_cut_gives_a_trajectory_or_a_log_error_never_a_crash(tmp_path, path, fraction):
    # Given a log cut early on
    data = path.read_bytes()
    cut = tmp_path / ("cut" + path.suffix)
    cut.write_bytes(data[:int(len(data) * fraction)])

    # When it is read
    # Then the result is a finite track, or a LogError naming the file: never a crash
    try:
        t = read_trajectory(cut)
    except LogError as exc:
        assert exc.file == str(cut)
    else:
        assert len(t) > 0 and np.all(np.isfinite(t.positions_ned()))


# ---- DataFlash position sources, on a small log built here -----------------------

DF_FORMATS = {   # type id: (name, format, columns) as ArduPilot declares them in FMT
    0x81: ("MSG", "QZ", "TimeUS,Message"),
    0x82: ("POS", "QLLf", "TimeUS,Lat,Lng,Alt"),
    0x83: ("XKF1", "QBffffff", "TimeUS,C,VN,VE,VD,PN,PE,PD"),
    0x84: ("ORGN", "QBLLe", "TimeUS,Type,Lat,Lng,Alt"),
}
DF_STRUCT = {"Q": "Q", "Z": "64s", "L": "i", "f": "f", "B": "B", "e": "i"}


def dataflash(records) -> bytes:
    """A binary DataFlash log: FMT records, then (type id, values) records."""
    import struct
    out = bytearray()
    for type_id, (name, fmt, columns) in DF_FORMATS.items():
        body = "<" + "".join(DF_STRUCT[c] for c in fmt)
        out += struct.pack("<BBB", 0xA3, 0x95, 0x80) + struct.pack(
            "<BB4s16s64s", type_id, struct.calcsize(body) + 3, name.encode(), fmt.encode(), columns.encode())
    for type_id, values in records:
        body = "<" + "".join(DF_STRUCT[c] for c in DF_FORMATS[type_id][1])
        out += struct.pack("<BBB", 0xA3, 0x95, type_id) + struct.pack(body, *values)
    return bytes(out)


def test_dataflash_prefers_pos_about_the_ekf_origin(tmp_path):
    # Given a DataFlash log with ORGN (type 0 = EKF origin) at -35.0, 149.0; POS 0.0001 deg north of it
    # (11.12 m); and XKF1 saying something else, which must be ignored when POS exists
    log = tmp_path / "pos.bin"
    log.write_bytes(dataflash([
        (0x81, (1_000_000, b"ArduCopter V4.5.0 (abcdef12)")),
        (0x84, (1_000_000, 0, -350000000, 1490000000, 60000)),
        *[(0x82, (1_000_000 + k * 100_000, -350000000 + k * 1000, 1490000000, 610.0)) for k in range(3)],
        *[(0x83, (1_000_000 + k * 100_000, 0, 0, 0, 0, 99.0, 99.0, 99.0)) for k in range(3)],
    ]))

    # When it is read
    t = read_trajectory(log)

    # Then the track is POS about the EKF origin, and the firmware names the vehicle
    assert t.source == "POS about the EKF origin (ORGN)"
    assert t.origin.lat_deg == pytest.approx(-35.0) and t.origin.alt_m == pytest.approx(600.0)
    assert t.north_m == pytest.approx([0.0, 11.119, 22.239], abs=1e-3)
    assert t.down_m == pytest.approx([-10.0] * 3, abs=1e-4)
    assert t.vehicle.startswith("ArduCopter V4.5.0") and t.is_multicopter is True


def test_dataflash_xkf1_keeps_the_first_ekf_core(tmp_path):
    # Given a DataFlash log with XKF1 from two EKF cores
    log = tmp_path / "xkf.bin"
    log.write_bytes(dataflash([
        (0x81, (1_000_000, b"ArduCopter V4.5.0 (abcdef12)")),
        *[(0x83, (1_000_000 + k * 100_000, core, 0, 0, 0, float(k) + 10 * core, 0.0, -2.0))
          for k in range(4) for core in (0, 1)],
    ]))

    # When it is read
    t = read_trajectory(log)

    # Then the track is the first core's
    assert t.source == "XKF1 PN/PE/PD" and len(t) == 4
    assert t.north_m.tolist() == [0.0, 1.0, 2.0, 3.0]


def test_an_arduplane_dataflash_log_is_warned_about(tmp_path):
    # Given a DataFlash log of ArduPlane
    log = tmp_path / "plane.bin"
    log.write_bytes(dataflash([
        (0x81, (1_000_000, b"ArduPlane V4.5.0 (abcdef12)")),
        *[(0x83, (1_000_000 + k * 100_000, 0, 0, 0, 0, float(k), 0.0, -20.0)) for k in range(3)],
    ]))

    # When it is read
    t = read_trajectory(log)

    # Then it is warned about as not a multicopter
    assert t.is_multicopter is False and any("not a multicopter" in w for w in t.warnings)
