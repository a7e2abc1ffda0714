"""ArduPilot DataFlash logs, binary (.bin) and text (.log), through pymavlink's DFReader.

Position, in the order the issue asks for (ArduPilot log message reference,
ardupilot.org/copter/docs/logmessages.html):

1. POS  (Lat, Lng, Alt: the EKF's blended position, global) projected about
   the EKF origin (ORGN Type 0) or the first POS;
2. XKF1 / NKF1 (PN, PE, PD: EKF3 / EKF2 core position in local NED; core C=0),
   then EKF1 (the original EKF, ArduCopter 3.2-3.3, no core field);
3. GPS Lat/Lng/Alt with a 3-D fix (Status >= 3) about the first fix.

DFReader prints to stderr when it skips garbage; we capture that and log it,
and count corrupt and truncated bytes ourselves with a cheap framing pass over
the binary records (HEAD1 0xA3, HEAD2 0x95, type, body of the FMT length).
Text logs have no per-line clock: DFReader makes timestamps up from the GPS
messages, and we say so in a warning.
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pymavlink import DFReader

from companion.core.errors import LogError
from companion.core.frames import GeoOrigin
from companion.logs import NoPosition
from companion.logs.trajectory import MULTICOPTER_MAV_TYPES, LogStats, Trajectory, from_geodetic, mav_type_name

log = logging.getLogger(__name__)

HEAD1, HEAD2 = 0xA3, 0x95
# pymavlink treats up to 528 bytes of garbage at the end of a log as normal
# (block logs are padded to a page); so do we, unless it is a cut record.
TAIL_GARBAGE_BYTES = 528
EKF_LOCAL = ("XKF1", "NKF1", "EKF1")
GPS_FIX_3D = 3
ORGN_EKF_ORIGIN = 0
WANTED = ["POS", "ORGN", "GPS", "MSG", "VER", *EKF_LOCAL]


@dataclass
class _Framing:
    packets: int = 0
    corrupt_chunks: int = 0
    corrupt_bytes: int = 0
    truncated: bool = False


def frame_binary(data: bytes, lengths: dict[int, int]) -> _Framing:
    """Count whole records, corrupt runs and a cut last record in binary DataFlash."""
    out, n, pos = _Framing(), len(data), 0
    while pos + 3 <= n:
        length = lengths.get(data[pos + 2]) if data[pos] == HEAD1 and data[pos + 1] == HEAD2 else None
        if length:
            if pos + length > n:
                out.truncated = True
                return out
            out.packets += 1
            pos += length
            continue
        resume = data.find(bytes((HEAD1, HEAD2)), pos + 1)
        while resume != -1 and (resume + 3 > n or data[resume + 2] not in lengths):
            resume = data.find(bytes((HEAD1, HEAD2)), resume + 1)
        if resume == -1:
            tail = data[pos:]
            if len(tail) >= TAIL_GARBAGE_BYTES and tail.strip(b"\x00\xff"):
                out.corrupt_chunks += 1
                out.corrupt_bytes += len(tail)
            return out
        out.corrupt_chunks += 1
        out.corrupt_bytes += resume - pos
        pos = resume
    if 0 < n - pos and data[pos:pos + 1] == bytes((HEAD1,)):
        out.truncated = True
    return out


def _clean_text(data: bytes) -> tuple[bytes, int, int]:
    """Drop lines that are not UTF-8 (DFReader_text would raise on them)."""
    kept, bad_lines, bad_bytes = [], 0, 0
    for line in data.split(b"\n"):
        try:
            line.decode("utf-8")
        except UnicodeDecodeError:
            bad_lines += 1
            bad_bytes += len(line) + 1
            continue
        kept.append(line)
    return b"\n".join(kept), bad_lines, bad_bytes


def read_dataflash_trajectory(path: Path, binary: bool,
                              progress: Callable[[float], None] | None = None) -> Trajectory:
    data = _read(path)
    warnings: list[str] = []
    captured = io.StringIO()
    cleaned_path = None
    try:
        with contextlib.redirect_stderr(captured), contextlib.redirect_stdout(captured):
            # DFReader indexes the whole file first, calling back with a percentage.
            indexing = (lambda pct: progress(0.6 * pct / 100)) if progress is not None else None
            if binary:
                reader = DFReader.DFReader_binary(str(path), progress_callback=indexing)
            else:
                cleaned, bad_lines, bad_bytes = _clean_text(data)
                source = str(path)
                if bad_lines:
                    fd, cleaned_path = tempfile.mkstemp(suffix=".log")
                    with os.fdopen(fd, "wb") as f:
                        f.write(cleaned)
                    source = cleaned_path
                reader = DFReader.DFReader_text(source, progress_callback=indexing)
            if progress is not None:
                progress(0.6)
            rows = _collect(reader)
    except Exception as exc:      # DFReader has no error types of its own: anything is "unreadable"
        raise LogError(str(path), f"DataFlash reader failed: {type(exc).__name__}: {exc}") from None
    finally:
        if cleaned_path is not None:
            os.unlink(cleaned_path)
    for line in captured.getvalue().splitlines()[:20]:
        log.info("%s: DFReader: %s", path, line)
    if progress is not None:
        progress(0.9)

    if binary:
        lengths = {t: f.len for t, f in reader.formats.items() if isinstance(t, int) and f.len > 0}
        framing = frame_binary(data, lengths)
        packets, corrupt, corrupt_bytes = framing.packets, framing.corrupt_chunks, framing.corrupt_bytes
        truncated = framing.truncated
        counts = {reader.id_to_name[t]: c for t, c in enumerate(reader.counts)
                  if c > 0 and t in reader.id_to_name}
    else:
        counts = dict(reader.counts)
        packets = sum(counts.values())
        corrupt, corrupt_bytes = bad_lines, bad_bytes
        truncated = bool(data) and not data.endswith(b"\n")
        warnings.append("text DataFlash has no per-line clock: times are pymavlink's estimate "
                        "from the GPS messages")
    if corrupt:
        warnings.append(f"skipped {corrupt} corrupt chunks ({corrupt_bytes} bytes)")
    if truncated:
        warnings.append(f"file ends inside a record: replayed up to the cut "
                        f"(t={rows.last_s - rows.first_s:.1f} s)")
    stats = LogStats(format="dataflash-bin" if binary else "dataflash-text", packets=packets,
                     corrupt_chunks=corrupt, corrupt_bytes=corrupt_bytes, truncated=truncated,
                     message_counts=counts, log_start_s=rows.first_s,
                     log_duration_s=rows.last_s - rows.first_s)
    if progress is not None:
        progress(1.0)
    return _build(path, rows, reader.mav_type, stats, warnings)


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise LogError(str(path), f"cannot read: {exc.strerror or exc}") from None


class _Rows:
    def __init__(self) -> None:
        self.by_type: dict[str, list] = {name: [] for name in WANTED}
        self.firmware: str | None = None
        self.frame: str | None = None
        self.first_s = float("inf")
        self.last_s = float("-inf")


def _collect(reader) -> _Rows:
    rows = _Rows()
    # The first and last timestamps of any message span the log.
    first = reader.recv_msg()
    if first is not None:
        rows.first_s = rows.last_s = first._timestamp
    reader.rewind()
    while True:
        m = reader.recv_match(type=WANTED)
        if m is None:
            break
        kind = m.get_type()
        rows.by_type[kind].append((m._timestamp, m))
        if kind == "MSG":
            text = str(getattr(m, "Message", ""))
            if rows.firmware is None and any(k in text for k in ("Copter", "Plane", "Rover", "Sub")):
                rows.firmware = text
            if text.startswith("Frame:"):
                rows.frame = text.split(":", 1)[1].strip()
    try:
        rows.last_s = max(rows.last_s, reader.last_timestamp())
    except Exception:         # an empty or cut log: keep the last message we saw
        pass
    for series in rows.by_type.values():
        for t, _m in series:
            rows.first_s, rows.last_s = min(rows.first_s, t), max(rows.last_s, t)
    if not np.isfinite(rows.first_s):
        rows.first_s = rows.last_s = 0.0
    return rows


def _primary_core(series: list) -> list:
    """XKF1/NKF1 log one row per EKF core (field C); keep the first core."""
    cores = {getattr(m, "C", 0) for _t, m in series}
    if len(cores) <= 1:
        return series
    core = min(cores)
    return [(t, m) for t, m in series if getattr(m, "C", 0) == core]


def _build(path: Path, rows: _Rows, mav_type: int, stats: LogStats, warnings: list[str]) -> Trajectory:
    firmware = rows.firmware or "unknown firmware"
    vehicle = firmware + (f" ({rows.frame})" if rows.frame else "")
    is_multi = mav_type in MULTICOPTER_MAV_TYPES if rows.firmware else None
    if is_multi is False:
        warnings.append(f"vehicle is {vehicle} ({mav_type_name(mav_type)}), not a multicopter: the "
                        "keep-out model assumes a multirotor that can stop and hover")
    elif is_multi is None:
        warnings.append("no firmware MSG in the log: vehicle type unknown")
    common = dict(file=str(path), stats=stats, vehicle=vehicle, mav_type=mav_type if rows.firmware else None,
                  is_multicopter=is_multi)
    t0 = rows.first_s

    pos = rows.by_type["POS"]
    if pos:
        origin = next((GeoOrigin(m.Lat, m.Lng, m.Alt) for _t, m in rows.by_type["ORGN"]
                       if getattr(m, "Type", ORGN_EKF_ORIGIN) == ORGN_EKF_ORIGIN and (m.Lat or m.Lng)), None)
        name = "the EKF origin (ORGN)" if origin else "the first POS"
        return from_geodetic(np.array([t for t, _ in pos]) - t0, [m.Lat for _, m in pos],
                             [m.Lng for _, m in pos], [m.Alt for _, m in pos], origin=origin,
                             source=f"POS about {name}", warnings=warnings, **common)
    for kind in EKF_LOCAL:
        series = _primary_core(rows.by_type[kind])
        if series:
            warnings.append(f"no POS message: position from {kind} PN/PE/PD (EKF local frame)")
            return Trajectory.from_samples(
                np.array([t for t, _ in series]) - t0, [m.PN for _, m in series],
                [m.PE for _, m in series], [m.PD for _, m in series],
                vn_m_s=[m.VN for _, m in series], ve_m_s=[m.VE for _, m in series],
                vd_m_s=[m.VD for _, m in series],
                source=f"{kind} PN/PE/PD", warnings=warnings, **common)
    gps = [(t, m) for t, m in rows.by_type["GPS"] if getattr(m, "Status", 0) >= GPS_FIX_3D
           and (m.Lat or m.Lng)]
    if gps:
        warnings.append("no POS or EKF position: projected GPS 3-D fixes about the first fix")
        return from_geodetic(np.array([t for t, _ in gps]) - t0, [m.Lat for _, m in gps],
                             [m.Lng for _, m in gps], [m.Alt for _, m in gps],
                             source="GPS about the first fix", warnings=warnings, **common)
    raise NoPosition(str(path), f"no usable position: no POS, {'/'.join(EKF_LOCAL)} messages and "
                     f"no GPS 3-D fix among {len(rows.by_type['GPS'])} GPS messages",
                     stats=stats, vehicle=vehicle, warnings=tuple(warnings))


__all__ = ["read_dataflash_trajectory", "frame_binary"]
