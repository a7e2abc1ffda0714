"""The SITL's clock, shared with a companion on the same machine.

Like a simulator's clock topic under ROS's `use_sim_time`: the SITL
publishes the sim time of every step into a small memory-mapped file, and a
companion that reads its clock there lives in sim time. A side descheduled
on a busy machine then stops time for the other instead of letting its
deadlines (setpoint stream, telemetry timeout) expire. `companion demo`
flies this way; `companion run` never does (on a vehicle, time is the
wall clock's).

Layout, little-endian, 24 bytes: u64 sequence (odd while a write is under
way, a seqlock), i64 epoch (UNIX µs at sim time 0: what ANIMAL_TRACK's
time_usec counts from), i64 sim time (µs).
"""

from __future__ import annotations

import mmap
import os
import struct
import time
from collections.abc import Callable
from pathlib import Path

_LAYOUT = struct.Struct("<Qqq")
_SEQ = struct.Struct("<Q")
_VALUES = struct.Struct("<qq")
SIZE = _LAYOUT.size
STALLED_WALL_S = 1.5     # no new sim time for this long: the SITL is gone (it waits for us at most 1 s)


def create(path: str | os.PathLike[str], epoch_us: int) -> None:
    """A clock file at sim time 0 (the companion side makes it, the SITL
    then publishes into it)."""
    Path(path).write_bytes(_LAYOUT.pack(0, int(epoch_us), 0))


class _Mapped:
    def __init__(self, path: str | os.PathLike[str], writable: bool) -> None:
        self.path = Path(path)
        with open(self.path, "r+b" if writable else "rb") as f:
            if os.fstat(f.fileno()).st_size != SIZE:
                raise ValueError(f"{self.path}: not a SITL clock file ({SIZE} bytes expected)")
            access = mmap.ACCESS_WRITE if writable else mmap.ACCESS_READ
            self._map = mmap.mmap(f.fileno(), SIZE, access=access)

    def read(self) -> tuple[int, int]:
        """(epoch µs, sim µs), never a half-written pair."""
        return self.read_published()[1:]

    def read_published(self) -> tuple[int, int, int]:
        """(publications so far, epoch µs, sim µs), never half-written."""
        while True:
            seq, epoch_us, sim_us = _LAYOUT.unpack_from(self._map)
            if seq % 2 == 0 and _SEQ.unpack_from(self._map)[0] == seq:
                return seq // 2, epoch_us, sim_us

    def close(self) -> None:
        self._map.close()


class ClockPublisher(_Mapped):
    """The SITL's side: `publish(sim_s)` after every step."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        super().__init__(path, writable=True)
        self._seq, self.epoch_us, _ = _LAYOUT.unpack_from(self._map)
        self.epoch_s = self.epoch_us / 1e6

    def publish(self, sim_s: float) -> None:
        self._seq += 1
        _SEQ.pack_into(self._map, 0, self._seq)
        _VALUES.pack_into(self._map, 8, self.epoch_us, round(sim_s * 1e6))
        self._seq += 1
        _SEQ.pack_into(self._map, 0, self._seq)


class SimClock(_Mapped):
    """The companion's side: a daemon clock (UNIX seconds, whole µs, like
    companion.runtime.daemon.AnchoredClock) that is the SITL's epoch plus
    its sim time. `speed` is the pace asked of the SITL (the daemon's
    idle wait scales with it).

    A SITL that has published nothing new for STALLED_WALL_S of wall time
    (after its first publication: before it, it is still starting) is gone, not waiting (it waits for the companion at most that long,
    sim.pacing): the clock then runs on at `speed` from there, so the
    companion's own timeouts (telemetry lost, the hand-back at shutdown)
    still expire. It never runs backwards."""

    def __init__(self, path: str | os.PathLike[str], speed: float,
                 wall: Callable[[], float] = time.monotonic) -> None:
        super().__init__(path, writable=False)
        self.speed = float(speed)
        self._wall = wall
        self._seen = 0          # publications seen
        self._seen_at = 0.0
        self._now_us = 0

    def __call__(self) -> float:
        published, epoch_us, sim_us = self.read_published()
        wall = self._wall()
        if published != self._seen or not published:      # not started yet: nothing to run on from
            self._seen, self._seen_at = published, wall
        stalled_s = wall - self._seen_at - STALLED_WALL_S
        ahead_us = int(stalled_s * self.speed * 1e6) if stalled_s > 0 else 0
        self._now_us = max(self._now_us, sim_us + ahead_us)
        return (epoch_us + self._now_us) / 1e6

    def sim_s(self) -> float:
        return self.read()[1] / 1e6
