"""MAVLink telemetry logs (.tlog): trajectory and vehicle type.

A tlog is a stream of records, each an 8-byte big-endian microsecond Unix
timestamp followed by one MAVLink 1 or 2 packet (pymavlink's mavlogfile, which
QGroundControl, Mission Planner and companion.mavlink.recorder also write). Framing,
CRC checks, resynchronisation after garbage and truncation are
companion.mavlink.tlog's `read_tlog` (the project's one tlog reader); here we pick
the position and HEARTBEAT messages out of it and count the rest by id.

Packets of ids our wildlife dialect lacks (ArduPilot's AHRS, MEMINFO, ...)
come through raw; we name them with pymavlink's ardupilotmega table for the
message counts only.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as apm

from companion.core.frames import GeoOrigin
from companion.logs import NoPosition
from companion.logs.trajectory import MULTICOPTER_MAV_TYPES, LogStats, Trajectory, from_geodetic, mav_type_name
from companion.mavlink import codec
from companion.mavlink.tlog import read_tlog

log = logging.getLogger(__name__)

TIMESTAMP_LEN = 8
WANTED = frozenset({"HEARTBEAT", "GPS_RAW_INT", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT",
                    "GPS_GLOBAL_ORIGIN", "HOME_POSITION"})
MAV_AUTOPILOT_INVALID = 8          # GCS and companions send this in HEARTBEAT.autopilot
MAV_TYPE_GCS, MAV_TYPE_ONBOARD_CONTROLLER = 6, 18
GPS_FIX_TYPE_3D = 3
PROGRESS_EVERY = 4096              # records between progress callbacks


def _msg_id(raw: bytes) -> int:
    if raw[0] == codec.MAGIC_V2:
        return raw[7] | (raw[8] << 8) | (raw[9] << 16)
    return raw[5]


@dataclass
class _Series:
    time_us: list = field(default_factory=list)
    rows: list = field(default_factory=list)


def read_tlog_trajectory(path: Path, data_size: int,
                         progress: Callable[[float], None] | None = None) -> Trajectory:
    reader = read_tlog(path)
    series = {name: _Series() for name in WANTED}
    heartbeats: Counter = Counter()
    counts: Counter = Counter()
    # Progress by time through the log is not known ahead; by records it is
    # roughly bytes / mean record size (~36 B in the logs we have).
    expected = max(1, data_size // 36)
    for k, record in enumerate(reader.records()):
        if progress is not None and k % PROGRESS_EVERY == 0:
            progress(min(k / expected, 0.99))
        msg = record.message
        if msg is None:
            known = apm.mavlink_map.get(_msg_id(record.raw))
            counts[known.msgname if known is not None else f"id {_msg_id(record.raw)}"] += 1
            continue
        name = msg.get_type()
        counts[name] += 1
        if name not in WANTED:
            continue
        sysid = msg.get_srcSystem()
        if name == "HEARTBEAT":
            heartbeats[(sysid, msg.get_srcComponent(), msg.type, msg.autopilot)] += 1
            continue
        s = series[name]
        s.time_us.append(int(round(record.time_s * 1e6)))
        s.rows.append((sysid, msg))
    if progress is not None:
        progress(1.0)
    c = reader.stats
    first_s = c.first_time_s or 0.0
    stats = LogStats(
        format="tlog", packets=c.packets + c.unknown, corrupt_chunks=c.skipped_chunks,
        corrupt_bytes=c.corrupt_bytes, unknown_packets=sum(v for k, v in counts.items() if k.startswith("id ")),
        truncated=c.truncated, message_counts=dict(counts), log_start_s=first_s,
        log_duration_s=c.duration_s,
        components=tuple(f"{sysid}/{compid} {mav_type_name(kind)} (autopilot {autopilot}): {n} HEARTBEAT"
                         for (sysid, compid, kind, autopilot), n in sorted(heartbeats.items())),
        has_companion=any(kind == MAV_TYPE_ONBOARD_CONTROLLER for (_s, _c, kind, _a) in heartbeats))
    warnings = []
    if c.skipped_chunks:
        warnings.append(f"skipped {c.skipped_chunks} corrupt chunks ({c.bad_crc} records with a bad CRC, "
                        f"{c.corrupt_chunks} runs of unframed bytes)")
    if c.truncated:
        warnings.append(f"file ends inside a record: replayed up to the cut (t={c.duration_s:.1f} s)")
    if c.rejected:
        warnings.append(f"{c.rejected} packets passed their CRC but did not decode")
    vehicle_sys, mav_type = _vehicle(heartbeats)
    return _build(path, series, stats, vehicle_sys, mav_type, warnings)


def _vehicle(heartbeats: Counter) -> tuple[int | None, int | None]:
    """The autopilot's system id and MAV_TYPE: its HEARTBEATs name a real autopilot
    and a vehicle type (GCS and companions say MAV_AUTOPILOT_INVALID)."""
    vehicles = Counter()
    for (sysid, _compid, mav_type, autopilot), count in heartbeats.items():
        if autopilot != MAV_AUTOPILOT_INVALID and mav_type not in (MAV_TYPE_GCS, MAV_TYPE_ONBOARD_CONTROLLER):
            vehicles[(sysid, mav_type)] += count
    if not vehicles:
        return None, None
    (sysid, mav_type), _ = vehicles.most_common(1)[0]
    return sysid, mav_type


def _rows(series: _Series, sysid: int | None):
    keep = [i for i, (s, _m) in enumerate(series.rows) if sysid is None or s == sysid]
    return (np.array([series.time_us[i] for i in keep], dtype=np.int64),
            [series.rows[i][1] for i in keep])


def _build(path: Path, series: dict[str, _Series], stats: LogStats, sysid: int | None,
           mav_type: int | None, warnings: list[str]) -> Trajectory:
    start_us = int(round(stats.log_start_s * 1e6))
    common = dict(file=str(path), stats=stats, mav_type=mav_type,
                  vehicle=mav_type_name(mav_type) if mav_type is not None else "unknown",
                  is_multicopter=None if mav_type is None else mav_type in MULTICOPTER_MAV_TYPES)
    if mav_type is None:
        warnings.append("no autopilot HEARTBEAT: vehicle type unknown")
    elif mav_type not in MULTICOPTER_MAV_TYPES:
        warnings.append(f"vehicle is {mav_type_name(mav_type)} (MAV_TYPE {mav_type}), not a "
                        "multicopter: the keep-out model assumes a multirotor that can stop and hover")
    origin, origin_name = _origin(series, sysid)
    times, msgs = _rows(series["LOCAL_POSITION_NED"], sysid)
    if msgs:
        # LOCAL_POSITION_NED: x/y/z metres, vx/vy/vz m/s in the autopilot's local NED,
        # whose geodetic origin is GPS_GLOBAL_ORIGIN when the log has it.
        return Trajectory.from_samples(
            (times - start_us) / 1e6, [m.x for m in msgs], [m.y for m in msgs], [m.z for m in msgs],
            vn_m_s=[m.vx for m in msgs], ve_m_s=[m.vy for m in msgs], vd_m_s=[m.vz for m in msgs],
            origin=origin if origin_name == "GPS_GLOBAL_ORIGIN" else None,
            source="LOCAL_POSITION_NED", warnings=warnings, **common)
    times, msgs = _rows(series["GLOBAL_POSITION_INT"], sysid)
    fixed = [(t, m) for t, m in zip(times, msgs) if m.lat != 0 or m.lon != 0]
    if fixed:
        # GLOBAL_POSITION_INT: lat/lon degE7, alt mm AMSL, vx/vy/vz cm/s (common.xml).
        t = np.array([f[0] for f in fixed], dtype=np.int64)
        m = [f[1] for f in fixed]
        lat = np.array([x.lat for x in m]) / 1e7
        lon = np.array([x.lon for x in m]) / 1e7
        alt = np.array([x.alt for x in m]) / 1e3
        warnings.append("no LOCAL_POSITION_NED: projected GLOBAL_POSITION_INT about " + origin_name)
        down = None
        if origin is None:
            # About the first fix, down is -relative_alt (mm above home), not AMSL:
            # ArduPilot's first fixes can carry lat/lon before a good altitude
            # (the dronekit tlog's first fix says 1.25 m AMSL; the field is at ~590 m).
            height = np.array([x.relative_alt for x in m]) / 1e3
            origin = GeoOrigin(float(lat[0]), float(lon[0]), float(np.median(alt - height)))
            down = -height
            warnings.append("down is -relative_alt (height above home)")
        return from_geodetic((t - start_us) / 1e6, lat, lon, alt, origin=origin, down_m=down,
                             source=f"GLOBAL_POSITION_INT about {origin_name}", warnings=warnings,
                             vn_m_s=[x.vx / 100 for x in m], ve_m_s=[x.vy / 100 for x in m],
                             vd_m_s=[x.vz / 100 for x in m], **common)
    times, msgs = _rows(series["GPS_RAW_INT"], sysid)
    fixed = [(t, m) for t, m in zip(times, msgs) if m.fix_type >= GPS_FIX_TYPE_3D]
    if fixed:
        t = np.array([f[0] for f in fixed], dtype=np.int64)
        m = [f[1] for f in fixed]
        warnings.append("no LOCAL_POSITION_NED or GLOBAL_POSITION_INT fix: projected GPS_RAW_INT "
                        "3-D fixes about " + origin_name)
        return from_geodetic((t - start_us) / 1e6, np.array([x.lat for x in m]) / 1e7,
                             np.array([x.lon for x in m]) / 1e7, np.array([x.alt for x in m]) / 1e3,
                             origin=origin, source=f"GPS_RAW_INT about {origin_name}",
                             warnings=warnings, **common)
    gpi = len(series["GLOBAL_POSITION_INT"].rows)
    gps = len(series["GPS_RAW_INT"].rows)
    raise NoPosition(str(path), f"no usable position: no LOCAL_POSITION_NED, {gpi} GLOBAL_POSITION_INT "
                     f"all at lat/lon 0 and {gps} GPS_RAW_INT without a 3-D fix", stats=stats,
                     vehicle=common["vehicle"], warnings=tuple(warnings))


def _origin(series: dict[str, _Series], sysid: int | None):
    """Where to put 0,0,0 when only global positions exist: the EKF origin if the
    log has GPS_GLOBAL_ORIGIN (so NED matches what the autopilot would say), else
    HOME_POSITION, else None (from_geodetic then uses the first fix)."""
    _t, msgs = _rows(series["GPS_GLOBAL_ORIGIN"], sysid)
    for m in msgs:
        if m.latitude or m.longitude:
            return GeoOrigin(m.latitude / 1e7, m.longitude / 1e7, m.altitude / 1e3), "GPS_GLOBAL_ORIGIN"
    _t, msgs = _rows(series["HOME_POSITION"], sysid)
    for m in msgs:
        if m.latitude or m.longitude:
            return GeoOrigin(m.latitude / 1e7, m.longitude / 1e7, m.altitude / 1e3), "HOME_POSITION"
    return None, "the first fix"


def is_tlog(head: bytes) -> bool:
    """Do the first bytes hold three consecutive records, each a plausible
    timestamp and a MAVLink packet that frames (and passes its CRC when our
    dialect knows the id), or all of a smaller file? Content, not the file
    name, decides; a few leading garbage bytes are tolerated."""
    starts = [0] + [p - TIMESTAMP_LEN for p in _magics(head, TIMESTAMP_LEN + 1, 4096)]
    for start in starts:
        pos, seen, known, last_us = start, 0, 0, None
        while seen < 3:
            if pos + TIMESTAMP_LEN >= len(head):
                break
            stamp_us = int.from_bytes(head[pos:pos + TIMESTAMP_LEN], "big")
            if last_us is not None and abs(stamp_us - last_us) > 3 * 24 * 3600 * 1_000_000:
                break
            if head[pos + TIMESTAMP_LEN] not in (codec.MAGIC_V1, codec.MAGIC_V2):
                break
            kind, total = codec.probe(head, pos + TIMESTAMP_LEN)
            if kind not in (codec.KNOWN, codec.UNKNOWN):
                break
            seen, known, last_us = seen + 1, known + (kind == codec.KNOWN), stamp_us
            pos += TIMESTAMP_LEN + total
            if pos == len(head) and known:
                return True
        if seen == 3 and known:
            return True
    return False


def _magics(buf: bytes, start: int, stop: int):
    pos = codec.next_magic(buf, start)
    while pos < min(stop, len(buf)):
        yield pos
        pos = codec.next_magic(buf, pos + 1)


__all__ = ["read_tlog_trajectory", "is_tlog"]
