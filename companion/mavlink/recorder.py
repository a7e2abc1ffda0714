"""Record every MAVLink packet in and out to a .tlog.

The format is the one MAVProxy writes and pymavlink's `mavlogfile` reads:
each record is an 8-byte big-endian timestamp (microseconds since the UNIX
epoch) followed by one raw MAVLink packet, no separators. Readable by
`pymavlink.mavutil.mavlink_connection(path)`, MAVExplorer and
companion.mavlink.tlog.

The clock is injected: `record(time_s, packet)` takes the timestamp. The
file is flushed (and fsync'ed) whenever a record comes >= 1 s after the last
flush, and on `flush()` / `close()`, so a crash loses under a second.
Opening a recorder truncates its file: a log holds one run, never the tail
of an older run's (the demo's fixed out/demo.tlog, a rerun's --record F).
A failing disk is logged and counted, never raised into the daemon.
"""

from __future__ import annotations

import logging
import os
import struct
from datetime import UTC, datetime
from pathlib import Path

logger = logging.getLogger(__name__)

FLUSH_INTERVAL_S = 1.0
_TIMESTAMP = struct.Struct(">Q")


def run_log_name(start_unix_s: float, prefix: str = "companion") -> str:
    """File name for a run that started at `start_unix_s`, e.g.
    companion-20261213-171502.tlog (UTC, sorts by time)."""
    start = datetime.fromtimestamp(start_unix_s, tz=UTC)
    return f"{prefix}-{start:%Y%m%d-%H%M%S}.tlog"


class TlogRecorder:
    def __init__(self, path: str | os.PathLike[str], *, fsync: bool = True) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")     # a fresh log: never appends to an older run's
        self._fsync = fsync
        self._last_flush_s: float | None = None
        self.records = 0
        self.errors = 0
        self._failing = False
        self._dirty = False

    @classmethod
    def for_run(cls, log_dir: str | os.PathLike[str], start_unix_s: float, prefix: str = "companion",
                *, fsync: bool = True) -> TlogRecorder:
        """A new log file in `log_dir` named by the run's start time; never
        appends to an older run's file (adds -1, -2, ... on a clash)."""
        directory = Path(log_dir)
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / run_log_name(start_unix_s, prefix)
        suffix = 1
        while path.exists():
            path = directory / run_log_name(start_unix_s, prefix).replace(".tlog", f"-{suffix}.tlog")
            suffix += 1
        return cls(path, fsync=fsync)

    def record(self, time_s: float, packet: bytes) -> None:
        """Append one packet stamped `time_s` (UNIX seconds)."""
        if self._file.closed:
            return
        stamp = _TIMESTAMP.pack(max(0, int(round(time_s * 1e6))))
        try:
            self._file.write(stamp + bytes(packet))
        except OSError as err:
            self._fail(err)
            return
        self.records += 1
        self._dirty = True
        self.maybe_flush(time_s)

    def maybe_flush(self, time_s: float) -> None:
        """Flush if unflushed records are >= 1 s old; the daemon also calls
        this from its loop so a quiet link still gets flushed."""
        if self._last_flush_s is None:
            self._last_flush_s = time_s
        elif self._dirty and (time_s - self._last_flush_s >= FLUSH_INTERVAL_S
                              or time_s < self._last_flush_s):   # the clock stepped back
            self.flush(time_s)

    def flush(self, time_s: float | None = None) -> None:
        if self._file.closed:
            return
        try:
            self._file.flush()
            if self._fsync:
                os.fsync(self._file.fileno())
        except OSError as err:
            self._fail(err)
            return
        self._failing = False
        self._dirty = False
        if time_s is not None:
            self._last_flush_s = time_s

    def close(self) -> None:
        if not self._file.closed:
            self.flush()
            self._file.close()
            logger.info("tlog %s closed: %d packets", self.path, self.records)

    def __enter__(self) -> TlogRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _fail(self, err: OSError) -> None:
        self.errors += 1
        if not self._failing:       # one log line per failure streak, not per packet
            logger.error("tlog %s: write failed, packets are being lost: %s", self.path, err)
            self._failing = True
