"""Read a flown trajectory out of someone else's flight log.

`read_trajectory(path)` sniffs the format from the file's CONTENT (a tlog
named .log is still a tlog) and hands it to one reader:

* MAVLink telemetry `.tlog` (QGroundControl, Mission Planner, MAVProxy, ours)
  -> companion.logs.tlog_track
* ArduPilot DataFlash, binary `.bin` and text `.log` -> companion.logs.dataflash
* PX4 ULog `.ulg` -> companion.logs.ulog

Every reader returns a `companion.logs.trajectory.Trajectory` in local NED with the
log's statistics (corrupt chunks skipped, truncation, message counts) and
warnings (not a multicopter, fallback position source...). A file that is
missing, empty, of no known format or without any position raises LogError
naming the file.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

from companion.core.errors import LogError
from companion.logs.trajectory import LogStats, Trajectory

log = logging.getLogger(__name__)

ULOG_MAGIC = b"ULog\x01\x12\x35"          # ULog file header (docs.px4.io "ULog File Format")
DATAFLASH_HEAD = b"\xa3\x95"               # HEAD_BYTE1/2 of every binary DataFlash record
DATAFLASH_FMT_ID = 0x80                    # the first record defines FMT itself
SNIFF_BYTES = 64 * 1024
FORMATS = ("tlog", "dataflash-bin", "dataflash-text", "ulog")

Progress = Callable[[float], None]


class NoPosition(LogError):
    """The file is a readable log but holds no usable position (e.g. no GPS fix).

    Carries what the reader saw, so a caller can still report it."""

    def __init__(self, file: str, why: str, stats: LogStats | None = None,
                 vehicle: str = "unknown", warnings: tuple[str, ...] = ()) -> None:
        super().__init__(file, why)
        self.stats = stats
        self.vehicle = vehicle
        self.warnings = warnings


def sniff(path: str | Path, head: bytes | None = None) -> str:
    """The log format from the first bytes of the file: one of FORMATS."""
    path = Path(path)
    if head is None:
        head = _head(path)
    if not head:
        raise LogError(str(path), "empty file (0 bytes): not a flight log")
    if head.startswith(ULOG_MAGIC):
        return "ulog"
    if head.startswith(DATAFLASH_HEAD) and len(head) > 2 and head[2] == DATAFLASH_FMT_ID:
        return "dataflash-bin"
    from companion.logs.tlog_track import is_tlog
    if is_tlog(head):
        return "tlog"
    if _is_dataflash_text(head):
        return "dataflash-text"
    raise LogError(str(path), f"unknown log format (first bytes {head[:8].hex()}): expected a MAVLink "
                   ".tlog, an ArduPilot DataFlash .bin/.log or a PX4 .ulg")


def read_trajectory(path: str | Path, progress: Progress | None = None) -> Trajectory:
    """The flown trajectory in local NED; `progress(fraction)` is called as the
    file is read (for a progress bar)."""
    path = Path(path)
    kind = sniff(path)
    log.info("%s: reading as %s", path, kind)
    if kind == "tlog":
        from companion.logs.tlog_track import read_tlog_trajectory
        return read_tlog_trajectory(path, path.stat().st_size, progress)
    if kind == "ulog":
        from companion.logs.ulog import read_ulog_trajectory
        return read_ulog_trajectory(path, progress)
    from companion.logs.dataflash import read_dataflash_trajectory
    return read_dataflash_trajectory(path, binary=(kind == "dataflash-bin"), progress=progress)


def _head(path: Path) -> bytes:
    try:
        with path.open("rb") as f:
            return f.read(SNIFF_BYTES)
    except FileNotFoundError:
        raise LogError(str(path), "no such file") from None
    except IsADirectoryError:
        raise LogError(str(path), "is a directory, not a log file") from None
    except OSError as exc:
        raise LogError(str(path), f"cannot read: {exc.strerror or exc}") from None


def _is_dataflash_text(head: bytes) -> bool:
    """Text DataFlash (the "Tools/LogAnalyzer" .log): ASCII lines, among them
    FMT definitions like "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format"."""
    try:
        text = head.decode("ascii")
    except UnicodeDecodeError:
        return False
    return any(line.startswith("FMT, ") for line in text.splitlines()[:200])


__all__ = ["read_trajectory", "sniff", "NoPosition", "LogError", "FORMATS"]
