"""The companion's configuration: frozen dataclasses, validated once.

`config_from_mapping(data, file)` validates an already parsed mapping (None
or empty is a valid config: every field has a default) into a
`CompanionConfig`. Every problem is a `ConfigError(file, dotted.key, why)`: an
unknown key (a typo), a wrong type, a value out of range. Reading the YAML
file, the species table and the signing key, and resolving their relative
paths, is companion.configfiles.loader's `load_config(path)`.

Sections (units are in the names):

* ``link``      MAVLink connections (checked by companion.core.connection),
                component ids and MAVLink 2 signing.
* ``planner``   grid, footprint, search mode, prediction horizon, margins,
                cost band, replan rate, classic (n = 0) and paper (n) modes, static zones.
* ``guidance``  cruise speed, look-ahead, speed / climb limits, yaw mode, the geofence box.
* ``safety``    telemetry timeout, climb/descent stand-off from animals.
* ``stream``    setpoint rate (default 20 Hz, never below 5 Hz).
* ``tracks``    track timeout, plausible speeds, material-change thresholds.
* ``mission``   take-off altitude, survey waypoints, final action.
* ``recording`` where the .tlog goes.
* ``autopilot_guard`` the autopilot's own failsafes set for a silent companion (core.guard_config).

companion.core.mission_check checks the mission against the geofence (every
config file read) and that there is one to fly (before a flight).

The dataclasses are plain values; the pure core (planner, guidance, safety,
node) takes them as arguments and never reads files, and neither does this
module.

MAVLink 2 signing (https://mavlink.io/en/guide/message_signing.html): see
LinkConfig; the key file is read by companion.configfiles (`load_config` once
at start, to fail there with file and key named; `read_signing_key(path)`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from companion.core.connection import parse_connection
from companion.core.dataclass_mapping import build_dataclass
from companion.core.errors import InvalidInput, LinkError
from companion.core.guard_config import AutopilotGuardConfig
from companion.core.value_checks import component_id as _component_id
from companion.core.value_checks import non_negative as _non_negative
from companion.core.value_checks import positive as _positive

# MAVLink component ids (common.xml MAV_COMPONENT; checked against pymavlink 2.4.50's common dialect).
MAV_COMP_ID_AUTOPILOT1 = 1
MAV_COMP_ID_CAMERA = 100
MAV_COMP_ID_ONBOARD_COMPUTER = 191
MAV_COMP_ID_ONBOARD_COMPUTER2 = 192
MAV_COMP_ID_OBSTACLE_AVOIDANCE = 196

MIN_SETPOINT_RATE_HZ = 5.0   # PX4 leaves OFFBOARD below 2 Hz; keep a wide margin


@dataclass(frozen=True)
class LinkConfig:
    """MAVLink connections (pymavlink connection strings) and ids.

    The companion sends its HEARTBEAT as `component_id` (191 =
    MAV_COMP_ID_ONBOARD_COMPUTER) of `system_id` (the vehicle's system: a
    companion shares its autopilot's system id). ANIMAL_TRACK is accepted
    only from `detector_component_ids`, on the autopilot link and on every
    `detectors` link.

    `signing_key_file` (None: no signing) is the MAVLink 2 signing secret,
    32 raw bytes or 64 hex characters; outgoing packets are signed with
    `signing_link_id`; unsigned incoming packets are dropped and counted
    unless `accept_unsigned` (RADIO_STATUS, which radios inject unsigned,
    always passes)."""
    autopilot: str = "udpin:0.0.0.0:14540"
    detectors: tuple[str, ...] = ()
    system_id: int = 1
    component_id: int = MAV_COMP_ID_ONBOARD_COMPUTER
    autopilot_component_id: int = MAV_COMP_ID_AUTOPILOT1
    detector_component_ids: tuple[int, ...] = (MAV_COMP_ID_CAMERA, MAV_COMP_ID_ONBOARD_COMPUTER2,
                                               MAV_COMP_ID_OBSTACLE_AVOIDANCE)
    heartbeat_hz: float = 1.0
    signing_key_file: str | None = None
    signing_link_id: int = 0
    accept_unsigned: bool = False

    def __post_init__(self) -> None:
        for name, text in (("autopilot", self.autopilot), *(("detectors", d) for d in self.detectors)):
            try:
                parse_connection(text)
            except LinkError as exc:
                raise InvalidInput(name, text, exc.why) from None
        if not 1 <= self.system_id <= 255:
            raise InvalidInput("system_id", self.system_id, "must be in 1..255")
        _component_id("component_id", self.component_id)
        _component_id("autopilot_component_id", self.autopilot_component_id)
        for cid in self.detector_component_ids:
            _component_id("detector_component_ids", cid)
        _positive("heartbeat_hz", self.heartbeat_hz)
        if self.signing_key_file is not None and not self.signing_key_file.strip():
            raise InvalidInput("signing_key_file", self.signing_key_file, "must be a file path (or null: no signing)")
        if not 0 <= self.signing_link_id <= 255:
            raise InvalidInput("signing_link_id", self.signing_link_id, "must be a MAVLink link id in 0..255")


@dataclass(frozen=True)
class StaticZone:
    """A static no-go area in local NED: a circle (radius_m > 0) about
    (north_m, east_m), or a box when the four *_min/_max fields are set."""
    name: str = ""
    north_m: float = 0.0
    east_m: float = 0.0
    radius_m: float = 0.0
    north_min_m: float | None = None
    north_max_m: float | None = None
    east_min_m: float | None = None
    east_max_m: float | None = None

    def __post_init__(self) -> None:
        box = north_min, north_max, east_min, east_max = (self.north_min_m, self.north_max_m,
                                                          self.east_min_m, self.east_max_m)
        if any(v is not None for v in box):
            if north_min is None or north_max is None or east_min is None or east_max is None:
                raise InvalidInput("north_min_m", box, "a box needs all of north_min_m, north_max_m, "
                                   "east_min_m, east_max_m")
            if not (north_min < north_max and east_min < east_max):
                raise InvalidInput("north_min_m", box, "box minimum must be below its maximum")
        else:
            _positive("radius_m", self.radius_m)

    @property
    def is_box(self) -> bool:
        return self.north_min_m is not None


@dataclass(frozen=True)
class PlannerConfig:
    """The planning grid and the keep-out model (see companion.core.planner).

    The grid: a window round vehicle and goal, padded by `window_margin_m`,
    clipped to the geofence and at most `max_window_cells` on a side (a farther goal: through the window's edge).
    Each animal blocks a disc of its species' keep-out at the flight height
    + `sigma_scale` × its position sigma + the stopping
    distance at cruise speed (v² / (2 × `max_decel_m_s2`)) + `margin_m`,
    swept along its predicted track over `horizon_s` (a walking animal: as
    long as the drone needs to cross its caution ring, up to `max_horizon_s`). `classic: true` is the
    paper's classic A* (n = 0): every animal blocks only its own cell; `paper_n: n` the paper's
    improved A*: only the cross of n cells about it (companion.core.own_cells)."""
    cell_m: float = 2.0          # 2 % of the smallest alert radius (50 m), GPS-class accuracy; 4x cheaper than 1 m
    window_margin_m: float = 250.0
    max_window_cells: int = 1000
    footprint: Literal["disk", "diamond", "cross"] = "disk"
    mode: Literal["octile", "paper"] = "octile"
    horizon_s: float = 20.0
    max_horizon_s: float = 300.0
    escape_commit_s: float = 30.0     # after an escape, for this long ...
    escape_margin_m: float = 20.0     # ... the grid keeps this much more than the zones (hysteresis)
    margin_m: float = 5.0
    sigma_scale: float = 2.0
    max_decel_m_s2: float = 2.0
    group_link_m: float = 30.0
    ring_speed_cost: bool = True      # caution rings cost their slow flight: the search minimises time
    pass_behind: bool = False         # a walker's discs block only a route there before it left (core.passing; off: judged)
    keep_route: bool = False          # a replan keeps the route flown while free and ~as quick (core.route_keeping; off)
    cost_band: bool = False
    cost_band_m: float = 30.0
    cost_band_weight: float = 2.0
    replan_hz: float = 10.0
    classic: bool = False
    paper_n: int | None = None        # null: ours (keep-outs); n >= 0: the paper's n-cell cross (0 = classic)
    static_zones: tuple[StaticZone, ...] = ()

    def __post_init__(self) -> None:
        _positive("cell_m", self.cell_m)
        _non_negative("window_margin_m", self.window_margin_m)
        if self.max_window_cells < 8:
            raise InvalidInput("max_window_cells", self.max_window_cells, "must be >= 8")
        for name in ("horizon_s", "max_horizon_s", "escape_commit_s", "escape_margin_m", "margin_m",
                     "sigma_scale", "group_link_m", "cost_band_m", "cost_band_weight"):
            _non_negative(name, getattr(self, name))
        _positive("max_decel_m_s2", self.max_decel_m_s2)
        _positive("replan_hz", self.replan_hz)
        if self.paper_n is not None and (isinstance(self.paper_n, bool) or self.paper_n < 0 or self.classic):
            raise InvalidInput("paper_n", self.paper_n, "must be null or a whole number of cells >= 0, and not "
                               "set with classic: true (classic is paper_n: 0)")


@dataclass(frozen=True)
class GeofenceConfig:
    """A box in local NED that no setpoint leaves; altitudes are metres above
    the EKF origin (up positive). Outside the box is blocked for the planner."""
    enabled: bool = True
    north_min_m: float = -1000.0
    north_max_m: float = 1000.0
    east_min_m: float = -1000.0
    east_max_m: float = 1000.0
    altitude_min_m: float = 0.0
    altitude_max_m: float = 120.0

    def __post_init__(self) -> None:
        for name in ("north_min_m", "north_max_m", "east_min_m", "east_max_m",
                     "altitude_min_m", "altitude_max_m"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidInput(name, getattr(self, name), "must be finite")
        for lo, hi in (("north_min_m", "north_max_m"), ("east_min_m", "east_max_m"),
                       ("altitude_min_m", "altitude_max_m")):
            if getattr(self, lo) >= getattr(self, hi):
                raise InvalidInput(lo, getattr(self, lo), f"must be below {hi} ({getattr(self, hi)})")


@dataclass(frozen=True)
class GuidanceConfig:
    """Plan + vehicle state -> setpoint (see companion.core.guidance)."""
    cruise_speed_m_s: float = 5.0
    max_speed_m_s: float = 12.0       # PX4 MPC_XY_VEL_MAX's default (configs/default.yaml cites it)
    lookahead_m: float = 10.0
    lead_time_s: float = 0.1
    acceptance_radius_m: float = 2.0
    approach_speed_fraction: float = 0.7
    ring_memory_s: float = 3.0
    max_accel_m_s2: float = 1.5
    max_climb_m_s: float = 2.0
    max_descent_m_s: float = 1.0
    altitude_tolerance_m: float = 0.5
    yaw_mode: Literal["along_track", "toward_animal"] = "along_track"
    max_yaw_rate_deg_s: float = 45.0
    geofence: GeofenceConfig = field(default_factory=GeofenceConfig)

    def __post_init__(self) -> None:
        for name in ("cruise_speed_m_s", "max_speed_m_s", "lookahead_m", "acceptance_radius_m",
                     "max_accel_m_s2", "max_climb_m_s", "max_descent_m_s", "max_yaw_rate_deg_s"):
            _positive(name, getattr(self, name))
        for name in ("lead_time_s", "ring_memory_s", "altitude_tolerance_m"):
            _non_negative(name, getattr(self, name))
        if not 0 < self.approach_speed_fraction <= 1:
            raise InvalidInput("approach_speed_fraction", self.approach_speed_fraction, "must be in (0, 1]")
        if self.cruise_speed_m_s > self.max_speed_m_s:
            raise InvalidInput("cruise_speed_m_s", self.cruise_speed_m_s,
                               f"must not exceed max_speed_m_s ({self.max_speed_m_s})")


@dataclass(frozen=True)
class SafetyConfig:
    """Thresholds of companion.core.safety's decision table."""
    telemetry_timeout_s: float = 0.5
    climb_descent_standoff_m: float = 100.0
    plan_timeout_s: float = 1.0
    keepout_emergency_s: float = 15.0   # companion.core.emergency: an animal this close in time to
                                        # its keep-out (drone backing away at ring speed) -> cruise

    def __post_init__(self) -> None:
        for name in ("telemetry_timeout_s", "plan_timeout_s", "keepout_emergency_s"):
            _positive(name, getattr(self, name))
        _non_negative("climb_descent_standoff_m", self.climb_descent_standoff_m)


@dataclass(frozen=True)
class StreamConfig:
    """The setpoint stream: sent every tick whether or not a replan happened."""
    setpoint_rate_hz: float = 20.0
    offboard_warmup_s: float = 1.0    # PX4: stream this long before requesting OFFBOARD

    def __post_init__(self) -> None:
        if not (math.isfinite(self.setpoint_rate_hz) and self.setpoint_rate_hz >= MIN_SETPOINT_RATE_HZ):
            raise InvalidInput("setpoint_rate_hz", self.setpoint_rate_hz,
                               f"must be >= {MIN_SETPOINT_RATE_HZ} Hz")
        _non_negative("offboard_warmup_s", self.offboard_warmup_s)


@dataclass(frozen=True)
class TracksConfig:
    """Validation and lifetime of animal tracks (see companion.core.tracks)."""
    track_timeout_s: float = 20.0
    max_speed_m_s: float = 30.0
    species_max_speed_m_s: Mapping[str, float] = field(default_factory=dict)
    max_position_sigma_m: float = 200.0
    max_range_m: float = 50_000.0
    max_future_s: float = 1.0
    sigma_growth_m_s: float = 0.5
    replan_move_m: float = 5.0
    replan_velocity_m_s: float = 1.0
    velocity_smoothing_s: float = 4.0   # reported velocities averaged over about this long (0: off) ...
    velocity_reset_sigmas: float = 5.0  # ... unless a report is this far off (2-D noise: exp(-k²/2) of them)
    roam_window_s: float = 0.0          # history that tells a meandering animal from a walker (0: off; core.roaming)
    lost_memory_s: float = 300.0        # a lost track is remembered standing this long (core.track_memory)

    def __post_init__(self) -> None:
        for name in ("track_timeout_s", "velocity_reset_sigmas", "max_speed_m_s", "max_position_sigma_m", "max_range_m"):
            _positive(name, getattr(self, name))
        for name in ("velocity_smoothing_s", "roam_window_s", "lost_memory_s", "max_future_s", "sigma_growth_m_s",
                     "replan_move_m", "replan_velocity_m_s"):
            _non_negative(name, getattr(self, name))
        for name, speed in self.species_max_speed_m_s.items():
            _positive(f"species_max_speed_m_s.{name}", speed)
        # A plain dict copy: picklable and deep-copyable (a mappingproxy is neither).
        object.__setattr__(self, "species_max_speed_m_s", dict(self.species_max_speed_m_s))


@dataclass(frozen=True)
class Waypoint:
    """A survey waypoint: local NED metres (north_m, east_m) or geodetic
    (lat_deg, lon_deg, converted about GPS_GLOBAL_ORIGIN / HOME by the node).
    `altitude_m` is above the EKF origin; None = the mission's takeoff_alt_m."""
    north_m: float | None = None
    east_m: float | None = None
    lat_deg: float | None = None
    lon_deg: float | None = None
    altitude_m: float | None = None

    def __post_init__(self) -> None:
        local = self.north_m is not None or self.east_m is not None
        geo = self.lat_deg is not None or self.lon_deg is not None
        if local == geo:
            raise InvalidInput("north_m", (self.north_m, self.east_m, self.lat_deg, self.lon_deg),
                               "give either north_m and east_m or lat_deg and lon_deg")
        pair = (self.north_m, self.east_m) if local else (self.lat_deg, self.lon_deg)
        if any(v is None or not math.isfinite(v) for v in pair):
            raise InvalidInput("north_m" if local else "lat_deg", pair, "both coordinates, finite")
        lat, lon = self.lat_deg, self.lon_deg       # both set exactly when `geo`, checked above
        if lat is not None and lon is not None and not (-90 <= lat <= 90 and -180 <= lon <= 180):
            raise InvalidInput("lat_deg", pair, "latitude in [-90, 90], longitude in [-180, 180]")
        if self.altitude_m is not None:
            _positive("altitude_m", self.altitude_m)

    @property
    def is_local(self) -> bool:
        return self.north_m is not None


@dataclass(frozen=True)
class MissionConfig:
    """The survey. cruise_speed_m_s / acceptance_radius_m, when set, override
    the guidance section's values for this mission."""
    takeoff_alt_m: float = 40.0
    waypoints: tuple[Waypoint, ...] = ()
    cruise_speed_m_s: float | None = None
    acceptance_radius_m: float | None = None
    final_action: Literal["hold", "land", "rtl"] = "hold"
    arm_and_takeoff: bool = False
    resume: Literal["hold", "continue", "never"] = "never"    # started with the vehicle armed: core.resume

    def __post_init__(self) -> None:
        _positive("takeoff_alt_m", self.takeoff_alt_m)
        for name in ("cruise_speed_m_s", "acceptance_radius_m"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))


@dataclass(frozen=True)
class RecordingConfig:
    enabled: bool = True
    log_dir: str = "logs"
    flush_interval_s: float = 0.5

    def __post_init__(self) -> None:
        _positive("flush_interval_s", self.flush_interval_s)
        if self.flush_interval_s > 1.0:
            raise InvalidInput("flush_interval_s", self.flush_interval_s,
                               "must be <= 1 s (a crash may lose at most a second)")


@dataclass(frozen=True)
class CompanionConfig:
    # Relative to the config file (absolute once companion.configfiles.loader
    # has read it); None: the repository's configs/species.yaml.
    species_file: str | None = None
    link: LinkConfig = field(default_factory=LinkConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    stream: StreamConfig = field(default_factory=StreamConfig)
    tracks: TracksConfig = field(default_factory=TracksConfig)
    mission: MissionConfig = field(default_factory=MissionConfig)
    recording: RecordingConfig = field(default_factory=RecordingConfig)
    autopilot_guard: AutopilotGuardConfig = field(default_factory=AutopilotGuardConfig)

    def __post_init__(self) -> None:
        speed = self.mission.cruise_speed_m_s
        if speed is not None and speed > self.guidance.max_speed_m_s:
            raise InvalidInput("mission.cruise_speed_m_s", speed,
                               f"must not exceed guidance.max_speed_m_s ({self.guidance.max_speed_m_s})")

    @property
    def cruise_speed_m_s(self) -> float:
        """The mission's cruise speed if set, else guidance's."""
        return self.mission.cruise_speed_m_s or self.guidance.cruise_speed_m_s

    @property
    def acceptance_radius_m(self) -> float:
        return self.mission.acceptance_radius_m or self.guidance.acceptance_radius_m


# --- validation of a parsed mapping ------------------------------------------

def config_from_mapping(data: Any, file: str = "<config>") -> CompanionConfig:
    """Validate a parsed config mapping (None = empty = all defaults)."""
    if data is None:
        data = {}
    return build_dataclass(CompanionConfig, data, file)
