"""PX4 ULog (.ulg) through pyulog: vehicle_local_position, else vehicle_global_position.

ULog timestamps are microseconds since boot (uint64). PX4's logger writes the
last known sample of every topic when it subscribes, so some samples are older
than the header's start time, and a never-published topic can carry
timestamp 0 (px4_cubeorange_vtol_hover.ulg has both, and one sample 1174 s
late): we take every timestamp as signed int64, and span the log with the
topics that have at least two non-zero samples.

pyulog stops quietly at a cut record and resyncs quietly after garbage, so a
cheap framing walk over the message headers (uint16 size, uint8 type; the
ULog File Format page on docs.px4.io) counts what was skipped or cut.
"""

from __future__ import annotations

import contextlib
import io
import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pyulog import ULog

from companion.core.errors import LogError
from companion.core.frames import GeoOrigin
from companion.logs import NoPosition
from companion.logs.trajectory import MULTICOPTER_MAV_TYPES, LogStats, Trajectory, from_geodetic, mav_type_name

log = logging.getLogger(__name__)

FILE_HEADER_LEN = 16          # magic (7) + version (1) + timestamp (8)
MESSAGE_TYPES = frozenset(b"BFIMPQARDLCSO")
MAX_MESSAGE_LEN = 10000       # pyulog's own corruption threshold (_check_packet_corruption)
LATE_SAMPLE_S = 60.0          # a header end this far past the data is a stray timestamp


def frame_ulog(data: bytes) -> tuple[int, int, int, bool]:
    """(messages, corrupt_chunks, corrupt_bytes, truncated) of a ULog's message stream."""
    n, pos = len(data), FILE_HEADER_LEN
    messages = chunks = bad = 0
    while pos + 3 <= n:
        size = data[pos] | (data[pos + 1] << 8)
        kind = data[pos + 2]
        if kind in MESSAGE_TYPES and 0 < size <= MAX_MESSAGE_LEN:
            if pos + 3 + size > n:
                return messages, chunks, bad, True
            messages += 1
            pos += 3 + size
            continue
        resume = data.find(ULog.SYNC_BYTES, pos + 1)
        if resume == -1:
            return messages, chunks + 1, bad + n - pos, False
        chunks += 1
        bad += resume - pos
        pos = resume
    return messages, chunks, bad, n - pos > 0


def read_ulog_trajectory(path: Path, progress: Callable[[float], None] | None = None) -> Trajectory:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise LogError(str(path), f"cannot read: {exc.strerror or exc}") from None
    captured = io.StringIO()
    try:
        with contextlib.redirect_stdout(captured), contextlib.redirect_stderr(captured):
            ulog = ULog(io.BytesIO(data))
    except Exception as exc:     # pyulog raises ULogException, struct.error, ValueError...
        raise LogError(str(path), f"ULog reader failed: {type(exc).__name__}: {exc}") from None
    for line in captured.getvalue().splitlines()[:20]:
        log.info("%s: pyulog: %s", path, line)
    if progress is not None:
        progress(0.8)
    messages, chunks, bad, truncated = frame_ulog(data)
    warnings: list[str] = []
    topics = {(d.name, d.multi_id): d for d in ulog.data_list}
    counts = {}
    for (name, multi_id), d in topics.items():
        key = name if multi_id == 0 else f"{name}[{multi_id}]"
        counts[key] = int(len(d.data["timestamp"]))
    start_us, end_us = _span(ulog, warnings)
    if chunks or ulog.file_corruption:
        warnings.append(f"skipped {chunks} corrupt chunks ({bad} bytes)")
    if truncated:
        warnings.append(f"file ends inside a record: replayed up to the cut "
                        f"(t={(end_us - start_us) / 1e6:.1f} s)")
    if ulog.dropouts:
        lost_ms = sum(d.duration for d in ulog.dropouts)
        warnings.append(f"logger dropped data {len(ulog.dropouts)} times ({lost_ms} ms in all)")
    stats = LogStats(format="ulog", packets=messages, corrupt_chunks=chunks, corrupt_bytes=bad,
                     truncated=truncated, message_counts=counts, log_start_s=start_us / 1e6,
                     log_duration_s=(end_us - start_us) / 1e6)
    vehicle, mav_type, is_multi = _vehicle(ulog, topics, warnings)
    common = dict(file=str(path), stats=stats, vehicle=vehicle, mav_type=mav_type,
                  is_multicopter=is_multi)
    if progress is not None:
        progress(1.0)
    local = topics.get(("vehicle_local_position", 0))
    if local is not None:
        trajectory = _from_local(local, start_us, warnings, common)
        if trajectory is not None:
            return trajectory
    glob = topics.get(("vehicle_global_position", 0))
    if glob is not None:
        d = glob.data
        t = d["timestamp"].astype(np.int64)
        ok = np.isfinite(d["lat"]) & np.isfinite(d["lon"]) & np.isfinite(d["alt"]) & (t > 0)
        if np.any(ok):
            origin, name = _home(topics)
            warnings.append(f"no vehicle_local_position: projected vehicle_global_position about {name}")
            return from_geodetic((t[ok] - start_us) / 1e6, d["lat"][ok], d["lon"][ok], d["alt"][ok],
                                 origin=origin, source=f"vehicle_global_position about {name}",
                                 warnings=warnings, **common)
    raise NoPosition(str(path), "no usable position: neither vehicle_local_position nor "
                     "vehicle_global_position has a finite sample", stats=stats, vehicle=vehicle,
                     warnings=tuple(warnings))


def _span(ulog: ULog, warnings: list[str]) -> tuple[int, int]:
    firsts, lasts = [], []
    for d in ulog.data_list:
        t = d.data["timestamp"].astype(np.int64)
        t = t[t > 0]
        if t.size >= 2:
            firsts.append(int(t.min()))
            lasts.append(int(t.max()))
    header_start = int(ulog.start_timestamp)
    if not firsts:
        return header_start, int(ulog.last_timestamp)
    start, end = min(firsts), max(lasts)
    if start < header_start:
        warnings.append(f"samples start {(header_start - start) / 1e6:.3f} s before the header's "
                        "start time (PX4 logs each topic's last sample at subscription)")
    if int(ulog.last_timestamp) - end > LATE_SAMPLE_S * 1e6:
        warnings.append(f"header end time is {(int(ulog.last_timestamp) - header_start) / 1e6:.0f} s "
                        f"after start but the data span only {(end - start) / 1e6:.1f} s: "
                        "ignored a stray late timestamp")
    return start, end


def _vehicle(ulog: ULog, topics, warnings: list[str]):
    """MAV_TYPE from vehicle_status.system_type (else the MAV_TYPE parameter);
    a VTOL (is_vtol) is not a pure multicopter even when it hovers like one."""
    status = topics.get(("vehicle_status", 0))
    mav_type = None
    is_vtol = False
    if status is not None and "system_type" in status.data:
        mav_type = int(status.data["system_type"][-1])
        if "is_vtol" in status.data:
            is_vtol = bool(np.any(status.data["is_vtol"]))
    if mav_type is None and "MAV_TYPE" in ulog.initial_parameters:
        mav_type = int(ulog.initial_parameters["MAV_TYPE"])
    name = ulog.msg_info_dict.get("sys_name", "PX4")
    hardware = ulog.msg_info_dict.get("ver_hw", "")
    if mav_type is None:
        warnings.append("no vehicle_status.system_type or MAV_TYPE: vehicle type unknown")
        return f"{name} {hardware}".strip(), None, None
    vehicle = f"{mav_type_name(mav_type)} ({name} {hardware})".replace(" )", ")")
    is_multi = mav_type in MULTICOPTER_MAV_TYPES and not is_vtol
    if not is_multi:
        why = "a VTOL" if is_vtol or 19 <= mav_type <= 25 else mav_type_name(mav_type)
        warnings.append(f"vehicle is {why} (MAV_TYPE {mav_type}), not a multicopter: the "
                        "keep-out model assumes a multirotor that can stop and hover")
    return vehicle, mav_type, is_multi


def _from_local(local, start_us: int, warnings: list[str], common: dict) -> Trajectory | None:
    d = local.data
    t = d["timestamp"].astype(np.int64)
    ok = np.isfinite(d["x"]) & np.isfinite(d["y"]) & np.isfinite(d["z"]) & (t > 0)
    if not np.any(ok):
        return None
    if "xy_valid" in d:
        invalid = int(np.sum(d["xy_valid"][ok] == 0))
        if invalid:
            warnings.append(f"{invalid} of {int(np.sum(ok))} vehicle_local_position samples have "
                            "xy_valid=0 (no horizontal estimate: x/y are dead-reckoned or held)")
    velocity = {}
    if all(k in d for k in ("vx", "vy", "vz")):
        v_ok = np.isfinite(d["vx"][ok]) & np.isfinite(d["vy"][ok]) & np.isfinite(d["vz"][ok])
        if np.all(v_ok):
            velocity = dict(vn_m_s=d["vx"][ok], ve_m_s=d["vy"][ok], vd_m_s=d["vz"][ok])
    return Trajectory.from_samples((t[ok] - start_us) / 1e6, d["x"][ok], d["y"][ok], d["z"][ok],
                                   origin=_reference(d), source="vehicle_local_position",
                                   warnings=warnings, **velocity, **common)


def _reference(d) -> GeoOrigin | None:
    """The EKF's geodetic origin (ref_lat/ref_lon/ref_alt) once it is valid."""
    if not all(k in d for k in ("ref_lat", "ref_lon", "ref_alt")):
        return None
    valid = np.isfinite(d["ref_lat"]) & np.isfinite(d["ref_lon"]) & ((d["ref_lat"] != 0) | (d["ref_lon"] != 0))
    if "xy_global" in d:
        valid &= d["xy_global"] != 0
    if not np.any(valid):
        return None
    i = int(np.argmax(valid))
    return GeoOrigin(float(d["ref_lat"][i]), float(d["ref_lon"][i]), float(d["ref_alt"][i]))


def _home(topics) -> tuple[GeoOrigin | None, str]:
    home = topics.get(("home_position", 0))
    if home is not None and all(k in home.data for k in ("lat", "lon", "alt")):
        d = home.data
        ok = np.isfinite(d["lat"]) & np.isfinite(d["lon"]) & ((d["lat"] != 0) | (d["lon"] != 0))
        if np.any(ok):
            i = int(np.argmax(ok))
            return GeoOrigin(float(d["lat"][i]), float(d["lon"][i]), float(d["alt"][i])), "home_position"
    return None, "the first fix"


__all__ = ["read_ulog_trajectory", "frame_ulog"]
