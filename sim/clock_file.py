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
from pathlib import Path

_LAYOUT = struct.Struct("<Qqq")
_SEQ = struct.Struct("<Q")
_VALUES = struct.Struct("<qq")
SIZE = _LAYOUT.size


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
        while True:
            seq, epoch_us, sim_us = _LAYOUT.unpack_from(self._map)
            if seq % 2 == 0 and _SEQ.unpack_from(self._map)[0] == seq:
                return epoch_us, sim_us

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
    idle wait scales with it)."""

    def __init__(self, path: str | os.PathLike[str], speed: float) -> None:
        super().__init__(path, writable=False)
        self.speed = float(speed)

    def __call__(self) -> float:
        epoch_us, sim_us = self.read()
        return (epoch_us + sim_us) / 1e6

    def sim_s(self) -> float:
        return self.read()[1] / 1e6
