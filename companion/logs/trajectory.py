"""A flown trajectory in local NED, extracted from a flight log.

Plain data: the readers in `companion.logs` build it, `companion.replay.exposure`
and `companion replay` consume it. Times are seconds since the first record of
the log (so a ULog whose samples start before its header time still starts at
0 with the earliest sample); positions are MAVLink LOCAL_NED metres (x north,
y east, z down) about the autopilot's local origin, or about `origin` when the
reader had to project global positions itself.

Pure: numpy and the standard library only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from companion.core.errors import InvalidInput
from companion.core.frames import GeoOrigin

# MAV_TYPE values (MAVLink common.xml, enum MAV_TYPE; checked against
# mavlink.io / docs.rs mavlink::common::MavType). Only the names a replay
# needs to judge "is this a multicopter?"; anything else prints as its number.
MAV_TYPE_NAMES: Mapping[int, str] = {
    0: "GENERIC", 1: "FIXED_WING", 2: "QUADROTOR", 3: "COAXIAL", 4: "HELICOPTER",
    5: "ANTENNA_TRACKER", 6: "GCS", 7: "AIRSHIP", 10: "GROUND_ROVER", 11: "SURFACE_BOAT",
    12: "SUBMARINE", 13: "HEXAROTOR", 14: "OCTOROTOR", 15: "TRICOPTER", 18: "ONBOARD_CONTROLLER",
    19: "VTOL_TAILSITTER_DUOROTOR", 20: "VTOL_TAILSITTER_QUADROTOR", 21: "VTOL_TILTROTOR",
    22: "VTOL_FIXEDROTOR", 23: "VTOL_TAILSITTER", 24: "VTOL_TILTWING", 25: "VTOL_RESERVED5",
    26: "GIMBAL", 27: "ADSB", 29: "DODECAROTOR", 30: "CAMERA", 35: "DECAROTOR",
    43: "GENERIC_MULTIROTOR",
}
# Pure multirotors: the airframes the planner's keep-out model (hover, stop,
# turn on the spot) is written for. Helicopters and VTOLs are not in it.
MULTICOPTER_MAV_TYPES = frozenset({2, 3, 13, 14, 15, 29, 35, 43})


def mav_type_name(mav_type: int) -> str:
    return MAV_TYPE_NAMES.get(int(mav_type), f"MAV_TYPE {int(mav_type)}")


@dataclass(frozen=True)
class LogStats:
    """What the reader saw in the file, independent of which messages it used."""
    format: str                      # "tlog", "dataflash-bin", "dataflash-text", "ulog"
    packets: int                     # records framed (tlog) / messages or samples read
    corrupt_chunks: int = 0          # runs of bytes that did not frame or failed CRC, skipped
    corrupt_bytes: int = 0
    unknown_packets: int = 0         # well-framed packets of a message id no dialect knows
    truncated: bool = False          # the file ends inside a record
    message_counts: Mapping[str, int] = field(default_factory=dict)
    log_start_s: float = 0.0         # first record, on the log's own clock (Unix or boot time)
    log_duration_s: float = 0.0      # first to last record of any kind
    components: tuple[str, ...] = () # who spoke (tlog): "1/1 QUADROTOR (autopilot 3)", "255/0 GCS"
    has_companion: bool = False      # an ONBOARD_CONTROLLER sent HEARTBEATs (our own recordings)


@dataclass(frozen=True)
class Extent:
    """Bounding box of a trajectory, metres in local NED."""
    north_min_m: float
    north_max_m: float
    east_min_m: float
    east_max_m: float
    down_min_m: float
    down_max_m: float

    @property
    def north_span_m(self) -> float:
        return self.north_max_m - self.north_min_m

    @property
    def east_span_m(self) -> float:
        return self.east_max_m - self.east_min_m

    @property
    def height_span_m(self) -> float:
        return self.down_max_m - self.down_min_m


def _as_track(name: str, values, length: int | None) -> np.ndarray:
    array = np.array(values, dtype=float).reshape(-1) if values is not None else None
    if array is None:
        raise InvalidInput(name, values, "must be an array")
    if length is not None and array.shape[0] != length:
        raise InvalidInput(name, f"<{array.shape[0]} values>", f"must have {length} values like time_s")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(name, f"<{int(np.sum(~np.isfinite(array)))} non-finite>", "must be finite")
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class Trajectory:
    time_s: np.ndarray
    north_m: np.ndarray
    east_m: np.ndarray
    down_m: np.ndarray
    source: str                               # e.g. "LOCAL_POSITION_NED", "GPS about first fix"
    stats: LogStats
    file: str = ""
    vn_m_s: np.ndarray | None = None
    ve_m_s: np.ndarray | None = None
    vd_m_s: np.ndarray | None = None
    origin: GeoOrigin | None = None           # set when positions were projected from lat/lon
    vehicle: str = "unknown"                  # "QUADROTOR", "FIXED_WING", "ArduCopter V3.1", ...
    mav_type: int | None = None
    is_multicopter: bool | None = None        # None: the log does not say
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        time_s = _as_track("time_s", self.time_s, None)
        if time_s.size == 0:
            raise InvalidInput("time_s", "<empty>", "a trajectory needs at least one sample")
        if np.any(np.diff(time_s) < 0):
            raise InvalidInput("time_s", "<unsorted>", "must be non-decreasing")
        object.__setattr__(self, "time_s", time_s)
        for name in ("north_m", "east_m", "down_m"):
            object.__setattr__(self, name, _as_track(name, getattr(self, name), time_s.size))
        for name in ("vn_m_s", "ve_m_s", "vd_m_s"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _as_track(name, getattr(self, name), time_s.size))
        object.__setattr__(self, "warnings", tuple(self.warnings))

    @classmethod
    def from_samples(cls, time_s, north_m, east_m, down_m, *, vn_m_s=None, ve_m_s=None, vd_m_s=None,
                     warnings=(), **fields) -> Trajectory:
        """Build from samples as a log delivers them: put them in time order
        (stable, so equal stamps keep their order) and say so if they were not."""
        t = np.asarray(time_s, dtype=float).reshape(-1)
        order = np.argsort(t, kind="stable")
        warnings = list(warnings)
        moved = int(np.count_nonzero(order != np.arange(t.size)))
        columns = {"north_m": north_m, "east_m": east_m, "down_m": down_m,
                   "vn_m_s": vn_m_s, "ve_m_s": ve_m_s, "vd_m_s": vd_m_s}
        if moved:
            warnings.append(f"{moved} position samples were out of time order in the log: sorted")
            columns = {k: None if v is None else np.asarray(v, dtype=float).reshape(-1)[order]
                       for k, v in columns.items()}
            t = t[order]
        return cls(time_s=t, warnings=tuple(warnings), **columns, **fields)

    def __len__(self) -> int:
        return int(self.time_s.size)

    @property
    def duration_s(self) -> float:
        """First to last position sample (not the whole log: see stats.log_duration_s)."""
        return float(self.time_s[-1] - self.time_s[0])

    def extent(self) -> Extent:
        return Extent(float(self.north_m.min()), float(self.north_m.max()),
                      float(self.east_m.min()), float(self.east_m.max()),
                      float(self.down_m.min()), float(self.down_m.max()))

    def positions_ned(self) -> np.ndarray:
        """(N, 3) array of north, east, down metres."""
        return np.column_stack((self.north_m, self.east_m, self.down_m))

    def path_length_m(self) -> float:
        """Length of the 3-D polyline through the samples."""
        if len(self) < 2:
            return 0.0
        return float(np.sum(np.linalg.norm(np.diff(self.positions_ned(), axis=0), axis=1)))

    def max_gap_s(self) -> float:
        return float(np.max(np.diff(self.time_s))) if len(self) > 1 else 0.0

    def at(self, t_s) -> np.ndarray:
        """Linear interpolation of the position at time(s) `t_s` -> (..., 3).
        Outside the sampled span the end positions hold."""
        t = np.asarray(t_s, dtype=float)
        if not np.all(np.isfinite(t)):
            raise InvalidInput("t_s", t_s, "must be finite")
        return np.stack([np.interp(t, self.time_s, axis) for axis in
                         (self.north_m, self.east_m, self.down_m)], axis=-1)

    def sample_rate_hz(self) -> float:
        return (len(self) - 1) / self.duration_s if self.duration_s > 0 else math.nan


def from_geodetic(time_s, lat_deg, lon_deg, alt_m, *, origin: GeoOrigin | None = None,
                  down_m=None, **fields) -> Trajectory:
    """A trajectory from global positions, projected about `origin` (the first
    fix when None) with PX4's azimuthal-equidistant projection (companion.core.frames),
    so the NED matches what the autopilot's local frame would have said about
    the same origin. `alt_m` is metres AMSL; down = origin altitude - alt,
    unless `down_m` is given (e.g. from a height above home, which does not
    depend on a first fix's altitude being good)."""
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    alt = np.asarray(alt_m, dtype=float)
    if lat.size == 0:
        raise InvalidInput("lat_deg", "<empty>", "needs at least one fix")
    if origin is None:
        origin = GeoOrigin(float(lat[0]), float(lon[0]), float(alt[0]))
    north, east, down = origin.to_ned(lat, lon, alt)
    if down_m is not None:
        down = np.asarray(down_m, dtype=float)
    return Trajectory.from_samples(time_s, np.atleast_1d(north), np.atleast_1d(east),
                                   np.atleast_1d(down), origin=origin, **fields)
