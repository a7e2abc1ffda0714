"""Read .tlog files (8-byte big-endian UNIX-microsecond timestamp + one MAVLink
packet per record, as MAVProxy, Mission Planner, QGroundControl and
companion.mavlink.recorder write them) with the wildlife dialect, robustly.

    reader = read_tlog("flight.tlog")
    for time_s, msg in reader:
        ...
    reader.stats   # packets, unknown, corrupt chunks/bytes, truncated, first/last time

MAVLink 1 and 2 packets both decode. Messages our dialect does not define
(e.g. ArduPilot's own AHRS, MEMINFO) are counted as `unknown` and skipped
(`read_tlog(path).records()` yields them raw). A record whose packet fails
its CRC, or bytes that frame as nothing, are skipped and counted; the reader
re-synchronises on the next record whose timestamp is plausible (within 3
days of the last good one, as pymavlink's mavlogfile does) and whose packet
passes its CRC. A file that ends inside a record sets `truncated`.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from companion.core.errors import LogError
from companion.mavlink import codec as mavcodec
from companion.mavlink import dialect
from companion.mavlink.framing import (
    BAD_CRC,
    BAD_FRAMING,
    INCOMPLETE,
    KNOWN,
    MAGIC_V1,
    MAGIC_V2,
    UNKNOWN,
    next_magic,
    probe,
)

logger = logging.getLogger(__name__)

TIMESTAMP_LEN = 8
MAX_TIME_JUMP_S = 3 * 24 * 3600.0


@dataclass
class TlogStats:
    packets: int = 0            # decoded messages of our dialect
    unknown: int = 0            # well-framed packets of ids our dialect lacks
    bad_crc: int = 0            # whole records whose packet failed its CRC
    corrupt_chunks: int = 0     # runs of bytes skipped to find the next good record
    corrupt_bytes: int = 0
    rejected: int = 0           # framed and CRC-valid but undecodable
    truncated: bool = False     # the file ends inside a record
    first_time_s: float | None = None
    last_time_s: float | None = None

    @property
    def skipped_chunks(self) -> int:
        """Bad-CRC records plus corrupt runs: what pymavlink reports as BAD_DATA."""
        return self.bad_crc + self.corrupt_chunks

    @property
    def duration_s(self) -> float:
        if self.first_time_s is None or self.last_time_s is None:     # both set by the first record
            return 0.0
        return self.last_time_s - self.first_time_s


@dataclass(frozen=True)
class TlogRecord:
    time_s: float
    raw: bytes                  # the packet exactly as logged
    message: dialect.MAVLink_message | None     # None when the id is unknown to our dialect


class TlogReader:
    """Iterate (time_s, message); `records()` also yields unknown packets."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.stats = TlogStats()
        if not self.path.is_file():
            raise LogError(str(self.path), "no such file")
        if self.path.stat().st_size == 0:
            raise LogError(str(self.path), "empty file")

    def __iter__(self) -> Iterator[tuple[float, dialect.MAVLink_message]]:
        for record in self.records():
            if record.message is not None:
                yield record.time_s, record.message

    def records(self) -> Iterator[TlogRecord]:
        self.stats = stats = TlogStats()
        data = self.path.read_bytes()
        codec = mavcodec.Codec(255, 0)      # decoder only: no signing key, accepts all
        n, pos, last_us = len(data), 0, None
        while pos < n:
            kind, total, stamp_us = _record_at(data, pos, last_us)
            # A CRC-valid packet stands on its own; an unknown id or a bad CRC
            # only if the next record starts right after it.
            if kind == KNOWN or (kind in (UNKNOWN, BAD_CRC) and
                                 _next_is_record(data, pos + TIMESTAMP_LEN + total, stamp_us)):
                start = pos + TIMESTAMP_LEN
                pos = start + total
                if kind == BAD_CRC:
                    stats.bad_crc += 1
                    continue
                raw = data[start:pos]
                message = None
                if kind == KNOWN:
                    packet = codec.decode_frame(raw)
                    if packet is None or packet.message is None:    # (message: never None when KNOWN)
                        stats.rejected += 1
                        continue
                    message = packet.message
                    # as pymavlink's mavlogfile sets it: an attribute the generated class does not declare
                    message._timestamp = stamp_us * 1e-6  # type: ignore[attr-defined]
                    stats.packets += 1
                else:
                    stats.unknown += 1
                last_us = stamp_us
                time_s = stamp_us * 1e-6
                if stats.first_time_s is None:
                    stats.first_time_s = time_s
                stats.last_time_s = time_s
                yield TlogRecord(time_s, raw, message)
                continue
            if kind == INCOMPLETE and _resync(data, pos + 1, last_us) == n:
                stats.truncated = True          # the last record is cut off
                stats.corrupt_bytes += n - pos
                break
            resume = _resync(data, pos + 1, last_us)
            stats.corrupt_chunks += 1
            stats.corrupt_bytes += resume - pos
            pos = resume
        if stats.packets == 0 and stats.unknown == 0:
            raise LogError(str(self.path), "no MAVLink packets found: not a tlog?")
        if stats.corrupt_chunks or stats.bad_crc or stats.truncated:
            logger.info("%s: %d corrupt chunks (%d bytes), %d bad CRC records%s", self.path,
                        stats.corrupt_chunks, stats.corrupt_bytes, stats.bad_crc,
                        ", truncated" if stats.truncated else "")


def read_tlog(path: str | os.PathLike[str]) -> TlogReader:
    """A reader over `path`: iterate it for (time_s, message); see TlogReader."""
    return TlogReader(path)


def _plausible(stamp_us: int, last_us: int | None) -> bool:
    return last_us is None or abs(stamp_us - last_us) * 1e-6 <= MAX_TIME_JUMP_S


def _record_at(data: bytes, pos: int, last_us: int | None) -> tuple[str, int, int]:
    """(kind, packet length, timestamp) of a record starting at `pos`."""
    start = pos + TIMESTAMP_LEN
    if start >= len(data):
        return INCOMPLETE, 0, 0
    stamp_us = int.from_bytes(data[pos:start], "big")
    if data[start] not in (MAGIC_V1, MAGIC_V2) or not _plausible(stamp_us, last_us):
        return "bad", 0, stamp_us
    kind, total = probe(data, start)
    return kind, total, stamp_us


def _next_is_record(data: bytes, pos: int, stamp_us: int) -> bool:
    """Trust a record's length only if the data ends there or another record
    starts there. Without it a corrupt length byte would swallow good records."""
    if pos >= len(data):
        return pos == len(data)
    kind, _, _ = _record_at(data, pos, stamp_us)
    return kind != "bad" and kind != BAD_FRAMING


def _resync(data: bytes, start: int, last_us: int | None) -> int:
    """Position of the next record with a plausible timestamp and a CRC-valid
    packet, or len(data) if there is none."""
    j = next_magic(data, start + TIMESTAMP_LEN)
    while j < len(data):
        pos = j - TIMESTAMP_LEN
        if _record_at(data, pos, last_us)[0] == KNOWN:
            return pos
        j = next_magic(data, j + 1)
    return len(data)
