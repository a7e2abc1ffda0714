"""The emulated onboard animal detector (camera / thermal + tracker).

Pure and seeded: `Detector(params, seed).update(t_s, drone_ned, field)`
returns the AnimalObservations *released* at `t_s`. The server encodes them
as ANIMAL_TRACK from the detector's own component id.

What it emulates, after research/wildlife-approach.md §5:

* scans at `rate_hz`; an animal is seen when its slant (3-D) distance from the
  drone is within `range_m` and the report is not dropped (`dropout_probability`
  per report: canopy, warm ground);
* each report describes the animal *as it was at the scan* (`time_s` = scan
  time) with Gaussian horizontal position noise (`position_sigma_m` per axis,
  §5: ~5-10 m without RTK) and velocity noise (`velocity_sigma_m_s` per
  axis), and is released `latency_s` later (frame grab, inference, tracking);
* a track not seen for `lost_timeout_s` is reported once with `lost=True`;
  when the animal is seen again it gets a new track id, as a real tracker would;
* optional false tracks (`false_track_rate_hz`, Poisson): a phantom on the
  ground within range, with a low classifier confidence, alive for
  `false_track_duration_s`, then lost;
* `species_confidence` is the classifier confidence put on real detections.
"""

from __future__ import annotations

import logging
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from companion.core.errors import InvalidInput
from companion.core.messages import AnimalObservation

log = logging.getLogger(__name__)

# MAVLink MAV_COMP_ID_CAMERA: the detector sits behind the camera.
DEFAULT_COMPONENT_ID = 100


@dataclass(frozen=True)
class DetectorParams:
    enabled: bool = True
    range_m: float = 400.0
    rate_hz: float = 5.0
    position_sigma_m: float = 3.0
    velocity_sigma_m_s: float = 0.3
    latency_s: float = 0.3
    dropout_probability: float = 0.1
    lost_timeout_s: float = 2.0
    false_track_rate_hz: float = 0.0
    false_track_duration_s: float = 3.0
    false_track_confidence: float = 0.3
    species_confidence: float = 0.9
    component_id: int = DEFAULT_COMPONENT_ID

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "enabled":
                if not isinstance(value, bool):
                    raise InvalidInput(f.name, value, "must be true or false")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidInput(f.name, value, "must be a finite number")
            if value < 0:
                raise InvalidInput(f.name, value, "must be >= 0")
        if self.rate_hz <= 0:
            raise InvalidInput("rate_hz", self.rate_hz, "must be > 0")
        for name in ("dropout_probability", "false_track_confidence", "species_confidence"):
            if getattr(self, name) > 1:
                raise InvalidInput(name, getattr(self, name), "must be in [0, 1]")
        if self.false_track_rate_hz > 0 and self.false_track_duration_s <= 0:
            raise InvalidInput("false_track_duration_s", self.false_track_duration_s, "must be > 0")
        if not isinstance(self.component_id, int) or not 1 <= self.component_id <= 255:
            raise InvalidInput("component_id", self.component_id, "must be a MAVLink component id 1..255")


@dataclass
class _Track:
    track_id: int
    last_seen_s: float
    last: AnimalObservation


@dataclass
class _Phantom:
    track_id: int
    species: str
    north_m: float
    east_m: float
    down_m: float
    until_s: float


class Detector:
    """Seeded detector emulation; call `update` every step (or less often)."""

    def __init__(self, params: DetectorParams | None = None, seed: int = 0) -> None:
        self.params = params or DetectorParams()
        self._rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, 0xDE7EC7])
        self._period_s = 1.0 / self.params.rate_hz
        self._scan_index = 0                          # next scan at index * period
        self._queue: deque[tuple[float, AnimalObservation]] = deque()
        self._tracks: dict[int, _Track] = {}          # animal index -> live track
        self._phantoms: list[_Phantom] = []
        self._next_id = 1
        self.reports = 0
        self.dropped = 0
        self.false_tracks = 0

    def update(self, t_s: float, drone_ned: Sequence[float], field) -> list[AnimalObservation]:
        """Scan if a scan is due, and return every report whose latency has
        elapsed by `t_s` (oldest first). `field` is a companion.animals.field.AnimalField
        already advanced to `t_s`."""
        if not self.params.enabled:
            return []
        if t_s >= self._scan_index * self._period_s - 1e-9:
            self._scan(t_s, drone_ned, field)
            # Keep the scan grid (no drift); after a long gap, skip the missed scans.
            self._scan_index = max(self._scan_index + 1, math.floor(t_s / self._period_s + 1e-9) + 1)
        out = []
        queue = self._queue
        while queue and queue[0][0] <= t_s + 1e-12:
            out.append(queue.popleft()[1])
        return out

    def pending(self) -> int:
        """Reports scanned but not yet released (in the latency pipeline)."""
        return len(self._queue)

    # scanning ---------------------------------------------------------------
    def _scan(self, t_s: float, drone_ned: Sequence[float], field) -> None:
        p = self.params
        release_s = t_s + p.latency_s
        dn, de, dd = float(drone_ned[0]), float(drone_ned[1]), float(drone_ned[2])
        pos = field.positions()
        vel = field.velocities()
        n = len(pos)
        if n:
            slant = np.sqrt((pos[:, 0] - dn) ** 2 + (pos[:, 1] - de) ** 2 + (pos[:, 2] - dd) ** 2)
            in_range = slant <= p.range_m
            # Draw every random number for every animal, so one animal's luck does
            # not depend on whether another is in range.
            kept = self._rng.uniform(size=n) >= p.dropout_probability
            noise = self._rng.normal(size=(n, 4)) * [p.position_sigma_m, p.position_sigma_m,
                                                     p.velocity_sigma_m_s, p.velocity_sigma_m_s]
            # Python floats from here on (numpy scalar indexing costs more than the
            # arithmetic; float64 + float64 is the same IEEE sum either way).
            kept, noise = kept.tolist(), noise.tolist()
            pos_rows, vel_rows = pos.tolist(), vel.tolist()
            for i in np.flatnonzero(in_range).tolist():
                if not kept[i]:
                    self.dropped += 1
                    continue
                track = self._tracks.get(i)
                if track is None:
                    track = self._tracks[i] = _Track(self._new_id(), t_s, None)  # type: ignore[arg-type]
                (pn, pe, pd), (vn, ve, _), (nn, ne, nvn, nve) = pos_rows[i], vel_rows[i], noise[i]
                obs = AnimalObservation(
                    time_s=t_s, track_id=track.track_id, species=field.species[i],
                    north_m=pn + nn, east_m=pe + ne, down_m=pd,
                    v_north_m_s=vn + nvn, v_east_m_s=ve + nve,
                    v_down_m_s=0.0, position_sigma_m=p.position_sigma_m,
                    velocity_sigma_m_s=p.velocity_sigma_m_s, confidence=p.species_confidence)
                track.last_seen_s, track.last = t_s, obs
                self._emit(release_s, obs)
        for i in [i for i, tr in self._tracks.items() if t_s - tr.last_seen_s > p.lost_timeout_s]:
            track = self._tracks.pop(i)
            self._emit(release_s, _lost(track.last, t_s))
        self._scan_phantoms(t_s, release_s, dn, de, field)

    def _scan_phantoms(self, t_s: float, release_s: float, dn: float, de: float, field) -> None:
        p = self.params
        if p.false_track_rate_hz <= 0:
            return
        for _ in range(int(self._rng.poisson(p.false_track_rate_hz * self._period_s))):
            radius = p.range_m * math.sqrt(self._rng.uniform())
            angle = self._rng.uniform(-math.pi, math.pi)
            species = (field.species[int(self._rng.integers(len(field.species)))]
                       if len(field.species) else "unknown")
            self._phantoms.append(_Phantom(self._new_id(), species, dn + radius * math.cos(angle),
                                           de + radius * math.sin(angle), 0.0, t_s + p.false_track_duration_s))
            self.false_tracks += 1
        alive = []
        for ph in self._phantoms:
            noise = self._rng.normal(size=2) * p.position_sigma_m
            obs = AnimalObservation(
                time_s=t_s, track_id=ph.track_id, species=ph.species,
                north_m=ph.north_m + float(noise[0]), east_m=ph.east_m + float(noise[1]), down_m=ph.down_m,
                position_sigma_m=p.position_sigma_m, velocity_sigma_m_s=p.velocity_sigma_m_s,
                confidence=p.false_track_confidence, lost=t_s >= ph.until_s)
            self._emit(release_s, obs)
            if not obs.lost:
                alive.append(ph)
        self._phantoms = alive

    def _emit(self, release_s: float, obs: AnimalObservation) -> None:
        self.reports += 1
        self._queue.append((release_s, obs))

    def _new_id(self) -> int:
        track_id = self._next_id
        self._next_id = self._next_id % 65535 + 1     # fits a uint16 field, never 0
        return track_id


def _lost(last: AnimalObservation, t_s: float) -> AnimalObservation:
    """The final report of a track: where it was last seen, flagged lost."""
    return AnimalObservation(
        time_s=t_s, track_id=last.track_id, species=last.species, north_m=last.north_m,
        east_m=last.east_m, down_m=last.down_m, v_north_m_s=last.v_north_m_s,
        v_east_m_s=last.v_east_m_s, position_sigma_m=last.position_sigma_m,
        velocity_sigma_m_s=last.velocity_sigma_m_s, confidence=last.confidence, lost=True)
