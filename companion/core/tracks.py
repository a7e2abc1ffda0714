"""The table of animal tracks: validate, keep, expire, predict.

    table = TrackTable(config.tracks)
    result = table.update(observation, now)     # Accepted | TrackRejected(reason)
    table.expire(now)                           # tracks older than track_timeout_s: remembered, then forgotten
    animals = table.predict(now)                # PredictedAnimal per live (or remembered) track
    if table.material_change(now): ...replan...; table.mark_planned(now)

Tracks are keyed by (source component, track id): the ANIMAL_TRACK id is
unique per sending component only (wildlife.xml).

Time: `AnimalObservation.time_s` must be on the caller's clock (the one `now`
is on). The node maps the message's time (or its arrival time when the
message says 0 = unknown) onto that clock before calling `update`.

Every observation is validated before it is used; a rejected one is counted
by reason (`rejections`), logged, and changes nothing:

* ``non_finite``        a NaN/inf in any number
* ``unknown_frame``     not LOCAL_NED (the codec converts GLOBAL_INT first)
* ``bad_confidence``    confidence outside [0, 1]
* ``bad_uncertainty``   negative sigma, or a position sigma above max_position_sigma_m
* ``bad_override``      an alert-radius override below 0 or above MAX_ALERT_RADIUS_M
* ``bad_track_id``      not an integer >= 0
* ``out_of_range``      farther than max_range_m from the origin
* ``implausible_speed`` reported speed above the species' (or the global) cap
* ``implausible_jump``  moved farther since its last report than that cap allows
* ``future``            time more than max_future_s ahead of now
* ``stale``             older than track_timeout_s already
* ``out_of_order``      older than the report the table already holds

Velocity: the reports' velocities averaged exponentially over about
`velocity_smoothing_s` (positions, carried forward by it, over a quarter of
that), its sigma shrinking as reports add up — a detector's
per-report velocity noise (0.6 m/s is common) would otherwise make a 1.5 m/s
walker look still one report and 2.8 m/s the next, and flip its swept
keep-out between seconds and minutes long. A report more than
`velocity_reset_sigmas` off the average (in velocity or position) is a real
change (a charge, a turn): the average restarts from it, so a charge is seen
at its first report. The deviation is 2-D, so noise alone passes k sigmas in
exp(-k²/2) of reports: at 3.5 every ~90 s at 5 Hz, each restart taking one
noisy report's velocity for the animal's (a resting giraffe "walked" at
0.36 m/s toward the drone); the default 5 is passed by noise once in 270,000.

A track that is lost (the detector says so) or times out is remembered for
`lost_memory_s`, standing where it was last predicted (companion.core.track_memory):
`predict` includes it under its own key, `len` and `keys` count live tracks only.

Prediction is constant-velocity; the 1-sigma position uncertainty grows with
the time since the observation at max(velocity sigma, sigma_growth_m_s) —
research/wildlife-approach.md §6(b)8 ("add v_max × track age"), with v_max
read as how fast the animal may stray from its velocity estimate.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

from companion.core.config import TracksConfig
from companion.core.messages import AnimalObservation, PositionFrame
from companion.core.roaming import Roam, RoamHistory
from companion.core.species import normalize_name
from companion.core.state import NedState
from companion.core.track_memory import LostTracks

log = logging.getLogger(__name__)

REJECT_REASONS = ("non_finite", "unknown_frame", "bad_confidence", "bad_uncertainty", "bad_override",
                  "bad_track_id", "out_of_range", "implausible_speed", "implausible_jump", "future",
                  "stale", "out_of_order")

# The widest keep-out anyone asks for is a 500 m legal whale floor; an
# override far beyond it is a broken detector, and would block the whole map.
MAX_ALERT_RADIUS_M = 2000.0

# Positions are averaged over this fraction of velocity_smoothing_s: less,
# because the velocity carries the average forward between reports.
POSITION_SMOOTHING_FRACTION = 0.25

# A jump test allowance: detections of one animal scatter by a few sigma.
_JUMP_SIGMAS = 3.0
_JUMP_SLACK_M = 2.0


@dataclass(frozen=True)
class Accepted:
    key: tuple[int, int]        # (source component, track id)
    new: bool = False           # first report of this track
    dropped: bool = False       # the report said lost: the track is gone


@dataclass(frozen=True)
class TrackRejected:
    reason: str                 # one of REJECT_REASONS
    detail: str = ""


@dataclass(frozen=True, kw_only=True)
class PredictedAnimal(NedState):
    """A track's NedState extrapolated to `time_s` (constant velocity).

    `sigma_m` is the 1-sigma horizontal position uncertainty at `time_s`;
    further ahead it keeps growing at `sigma_growth_m_s` (prediction.py uses
    that for the swept keep-out)."""
    key: tuple[int, int]
    species: str
    confidence: float
    sigma_m: float
    sigma_growth_m_s: float
    age_s: float                          # time since the observation
    alert_radius_override_m: float | None = None
    velocity_sigma_m_s: float = 0.0       # as reported: tells a walking animal from velocity noise
    roam: Roam | None = None              # meandering: the area its history says it roams (core.roaming)

    @property
    def track_id(self) -> int:
        return self.key[1]

    @property
    def speed_m_s(self) -> float:
        return math.hypot(self.v_north_m_s, self.v_east_m_s)

    def at(self, time_s: float) -> PredictedAnimal:
        """The same animal extrapolated to another time (>= or < time_s)."""
        dt = time_s - self.time_s
        return PredictedAnimal(
            time_s, self.north_m + self.v_north_m_s * dt, self.east_m + self.v_east_m_s * dt, self.down_m,
            self.v_north_m_s, self.v_east_m_s, key=self.key, species=self.species, confidence=self.confidence,
            sigma_m=self.sigma_m + self.sigma_growth_m_s * abs(dt), sigma_growth_m_s=self.sigma_growth_m_s,
            age_s=self.age_s + dt, alert_radius_override_m=self.alert_radius_override_m,
            velocity_sigma_m_s=self.velocity_sigma_m_s, roam=self.roam)


@dataclass(frozen=True)
class _Track:
    obs: AnimalObservation
    first_seen_s: float
    position: tuple[float, float]       # smoothed (north, east) m at obs.time_s
    velocity: tuple[float, float]       # smoothed (north, east) m/s
    velocity_var: float                 # its per-axis variance (m/s)²
    roam: RoamHistory = RoamHistory()   # kept across velocity restarts: a meander is many restarts
    meander: Roam | None = None         # roam.meander() as of the last sample (every few seconds)


def _smoothed(old: _Track | None, obs: AnimalObservation,
              config: TracksConfig) -> tuple[tuple[float, float], tuple[float, float], float]:
    """The track's position, velocity and velocity variance after `obs`
    (module docstring): exponential averages, restarted on a real change."""
    fresh = (obs.north_m, obs.east_m), (obs.v_north_m_s, obs.v_east_m_s), obs.velocity_sigma_m_s ** 2
    if old is None or config.velocity_smoothing_s <= 0:
        return fresh
    dt = max(obs.time_s - old.obs.time_s, 0.0)
    (vn, ve), var = old.velocity, old.velocity_var
    dvn, dve = obs.v_north_m_s - vn, obs.v_east_m_s - ve
    spread = math.sqrt(var + fresh[2])
    pn, pe = old.position[0] + vn * dt, old.position[1] + ve * dt
    dpn, dpe = obs.north_m - pn, obs.east_m - pe
    position_spread = math.hypot(obs.position_sigma_m, old.obs.position_sigma_m) + spread * dt
    if (spread == 0 or math.hypot(dvn, dve) > config.velocity_reset_sigmas * spread
            or math.hypot(dpn, dpe) > config.velocity_reset_sigmas * position_spread):
        return fresh
    alpha = 1.0 - math.exp(-dt / config.velocity_smoothing_s)
    beta = 1.0 - math.exp(-dt / (POSITION_SMOOTHING_FRACTION * config.velocity_smoothing_s))
    return ((pn + beta * dpn, pe + beta * dpe), (vn + alpha * dvn, ve + alpha * dve),
            (1 - alpha) ** 2 * var + alpha ** 2 * fresh[2])


def _finite(*values: float | None) -> bool:
    return all(v is None or (isinstance(v, (int, float)) and math.isfinite(v)) for v in values)


class TrackTable:
    """Live animal tracks. Mutable, but pure: no clock, no I/O."""

    def __init__(self, config: TracksConfig | None = None) -> None:
        self.config = config or TracksConfig()
        self._tracks: dict[tuple[int, int], _Track] = {}
        self._rejections: dict[str, int] = {}
        self._planned: dict[tuple[int, int], PredictedAnimal] | None = None
        # predict() is asked for the same time several times a tick (replan trigger,
        # plan, mark_planned): its last answer, dropped whenever a track changes, and
        # each track's own prediction at its report time, kept while that track is unchanged
        self._last_prediction: tuple[float, tuple[PredictedAnimal, ...]] | None = None
        self._bases: dict[tuple[int, int], tuple[_Track, PredictedAnimal]] = {}
        self._lost = LostTracks(self.config.lost_memory_s)     # lost and timed-out tracks, for a while
        self._caps = {normalize_name(k): v for k, v in self.config.species_max_speed_m_s.items()}

    # --- input -----------------------------------------------------------------

    def update(self, obs: AnimalObservation, now: float) -> Accepted | TrackRejected:
        """Validate one observation and fold it into the table."""
        reason = self._check(obs, now)
        if reason is not None:
            return self._reject(*reason, obs=obs)
        key = (int(obs.source_component), int(obs.track_id))
        old = self._tracks.get(key)
        if old is not None and now - old.obs.time_s > self.config.track_timeout_s:
            old = None      # timed out: the same whether or not expire() ran yet
        if obs.lost:
            if old is not None:
                self._lost.remember(self._predicted(key, old).at(now))
            self._forget(key)
            return Accepted(key, new=False, dropped=True)
        if old is not None:
            if obs.time_s < old.obs.time_s:
                return self._reject("out_of_order", f"t={obs.time_s:.3f} < {old.obs.time_s:.3f}", obs=obs)
            jump = self._jump_reason(old.obs, obs)
            if jump is not None:
                return self._reject("implausible_jump", jump, obs=obs)
        position, velocity, variance = _smoothed(old, obs, self.config)
        speed, window = math.hypot(*velocity), self.config.roam_window_s
        history = old.roam if old else RoamHistory()
        roam = history.add(obs.time_s, *position, speed, window)
        meander = roam.meander(speed, window) if roam is not history else old.meander if old else None
        self._last_prediction = None
        self._lost.seen(key, obs.north_m, obs.east_m, new=old is None)
        self._tracks[key] = _Track(obs, old.first_seen_s if old else now, position, velocity, variance,
                                   roam, meander)
        return Accepted(key, new=old is None)

    def expire(self, now: float) -> list[tuple[int, int]]:
        """Forget tracks whose last report is older than track_timeout_s; returns their keys."""
        gone = [k for k, t in self._tracks.items() if now - t.obs.time_s > self.config.track_timeout_s]
        for key in gone:
            self._lost.remember(self._predicted(key, self._tracks[key]).at(now))
            self._forget(key)
        if gone:
            log.info("tracks expired (no report for %.1f s): %s", self.config.track_timeout_s, gone)
        return gone

    # --- output ----------------------------------------------------------------

    def predict(self, at_s: float) -> tuple[PredictedAnimal, ...]:
        """Every live track (not yet timed out at `at_s`) extrapolated to `at_s`,
        and every remembered lost one (companion.core.track_memory), sorted by key."""
        last = self._last_prediction
        if last is not None and last[0] == at_s:
            return last[1]
        found = self._lost.at(at_s)
        for key, track in self._tracks.items():
            if at_s - track.obs.time_s > self.config.track_timeout_s:
                continue
            base = self._bases.get(key)
            if base is None or base[0] is not track:
                base = self._bases[key] = (track, self._predicted(key, track))
            found[key] = base[1].at(at_s)
        out = tuple(found[key] for key in sorted(found))
        self._last_prediction = (at_s, out)
        return self._last_prediction[1]

    def __len__(self) -> int:
        return len(self._tracks)

    def keys(self) -> list[tuple[int, int]]:
        return sorted(self._tracks)

    @property
    def rejections(self) -> dict[str, int]:
        """Rejected observations so far, by reason (a copy)."""
        return dict(self._rejections)

    # --- replanning triggers ---------------------------------------------------

    def mark_planned(self, at_s: float) -> None:
        """Remember the tracks a plan was made with (for material_change)."""
        self._planned = {a.key: a for a in self.predict(at_s)}

    def material_change(self, at_s: float) -> str | None:
        """Why the tracks differ materially from the last `mark_planned`, or None.

        Material: a new track, a track gone (lost or expired), a predicted
        position at `at_s` more than replan_move_m from what the planned
        snapshot predicts for the same time, or a velocity change above
        replan_velocity_m_s. Before any plan, any track is material."""
        now_tracks = {a.key: a for a in self.predict(at_s)}
        if self._planned is None:
            return f"{len(now_tracks)} tracks, no plan yet" if now_tracks else None
        for key in now_tracks.keys() - self._planned.keys():
            return f"new track {key[1]}"
        for key in self._planned.keys() - now_tracks.keys():
            return f"track {key[1]} gone"
        for key, cur in now_tracks.items():
            old = self._planned[key]            # predicted to at_s as PredictedAnimal.at does
            dt = at_s - old.time_s
            moved = math.hypot(cur.north_m - (old.north_m + old.v_north_m_s * dt),
                               cur.east_m - (old.east_m + old.v_east_m_s * dt))
            if moved > self.config.replan_move_m:
                return f"track {key[1]} moved {moved:.1f} m"
            dv = math.hypot(cur.v_north_m_s - old.v_north_m_s, cur.v_east_m_s - old.v_east_m_s)
            if dv > self.config.replan_velocity_m_s:
                return f"track {key[1]} velocity changed {dv:.1f} m/s"
        return None

    # --- internals -------------------------------------------------------------

    def _forget(self, key: tuple[int, int]) -> None:
        self._tracks.pop(key, None)
        self._bases.pop(key, None)
        self._last_prediction = None

    def speed_cap_m_s(self, species: str) -> float:
        """The plausible-speed cap for a species (config per species, else global)."""
        return self._caps.get(normalize_name(species), self.config.max_speed_m_s)

    def _predicted(self, key: tuple[int, int], track: _Track) -> PredictedAnimal:
        obs = track.obs
        override = obs.alert_radius_override_m
        # Uncertainty grows at the reported velocity sigma: the average is a
        # better estimate of where the animal heads, not a promise it keeps.
        return PredictedAnimal(
            obs.time_s, *track.position, obs.down_m, *track.velocity,
            key=key, species=obs.species, confidence=float(obs.confidence), sigma_m=obs.position_sigma_m,
            sigma_growth_m_s=max(obs.velocity_sigma_m_s, self.config.sigma_growth_m_s), age_s=0.0,
            alert_radius_override_m=override if override else None,   # 0 = no override (wildlife.xml)
            velocity_sigma_m_s=math.sqrt(track.velocity_var), roam=track.meander)

    def _check(self, obs: AnimalObservation, now: float) -> tuple[str, str] | None:
        cfg = self.config
        tid = obs.track_id
        if isinstance(tid, bool) or not isinstance(tid, int) or tid < 0:
            return "bad_track_id", f"track_id={tid!r}"
        if not _finite(obs.time_s, obs.north_m, obs.east_m, obs.down_m, obs.v_north_m_s, obs.v_east_m_s,
                       obs.v_down_m_s, obs.position_sigma_m, obs.velocity_sigma_m_s, obs.confidence,
                       obs.alert_radius_override_m):
            return "non_finite", f"track {tid}"
        if obs.frame != PositionFrame.LOCAL_NED:
            return "unknown_frame", f"frame={obs.frame!r}"
        if not 0.0 <= obs.confidence <= 1.0:
            return "bad_confidence", f"confidence={obs.confidence}"
        if obs.position_sigma_m < 0 or obs.velocity_sigma_m_s < 0 or obs.position_sigma_m > cfg.max_position_sigma_m:
            return "bad_uncertainty", f"sigma={obs.position_sigma_m} m, {obs.velocity_sigma_m_s} m/s"
        override = obs.alert_radius_override_m
        if override is not None and not 0 <= override <= MAX_ALERT_RADIUS_M:
            return "bad_override", f"alert_radius={override} (0..{MAX_ALERT_RADIUS_M:.0f} m)"
        if math.hypot(obs.north_m, obs.east_m, obs.down_m) > cfg.max_range_m:
            return "out_of_range", f"({obs.north_m:.0f}, {obs.east_m:.0f}, {obs.down_m:.0f}) m"
        speed = math.hypot(obs.v_north_m_s, obs.v_east_m_s, obs.v_down_m_s)
        cap = self.speed_cap_m_s(obs.species)
        if speed > cap:
            return "implausible_speed", f"{speed:.1f} m/s > {cap:.1f} m/s for {obs.species!r}"
        if obs.time_s > now + cfg.max_future_s:
            return "future", f"t={obs.time_s:.3f} is {obs.time_s - now:.3f} s ahead"
        if now - obs.time_s > cfg.track_timeout_s:
            return "stale", f"{now - obs.time_s:.1f} s old"
        return None

    def _jump_reason(self, old: AnimalObservation, new: AnimalObservation) -> str | None:
        dt = new.time_s - old.time_s
        moved = math.hypot(new.north_m - old.north_m, new.east_m - old.east_m)
        allowed = (self.speed_cap_m_s(new.species) * dt
                   + _JUMP_SIGMAS * (old.position_sigma_m + new.position_sigma_m) + _JUMP_SLACK_M)
        if moved > allowed:
            return f"moved {moved:.1f} m in {dt:.2f} s (allowed {allowed:.1f} m)"
        return None

    def _reject(self, reason: str, detail: str, *, obs: AnimalObservation) -> TrackRejected:
        count = self._rejections.get(reason, 0) + 1
        self._rejections[reason] = count
        # First of a kind and then every power of ten: a flood must not drown the log.
        level = logging.WARNING if math.log10(count).is_integer() else logging.DEBUG
        log.log(level, "rejected track %r from component %r: %s (%s; %d so far)",
                obs.track_id, obs.source_component, reason, detail, count)
        return TrackRejected(reason, detail)

