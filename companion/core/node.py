"""The whole companion as a pure state machine.

    node = Node(config, species)
    node.handle(value, now, source=(system_id, component_id))   # every value in
    out = node.tick(now)              # Setpoint / Command / OperatorText / OwnHeartbeat

Values in are the codec's translations (companion.core.telemetry,
companion.core.messages.AnimalObservation); values out are turned into MAVLink by
companion.mavlink.bridge. No clock, no sockets: the daemon (wall clock),
replay (the log's clock) and lockstep tests (the sim's clock) drive it alike.
Phases of a flight: companion.core.phase; a start with the vehicle armed: companion.core.resume;
the autopilot's own failsafes, set for a silent companion: companion.core.guard.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable

from companion.core.cadence import Cadence
from companion.core.config import CompanionConfig
from companion.core.detector_clock import DetectorClocks
from companion.core.events import NodeEvent
from companion.core.flavor import Flavor, flavor_for
from companion.core.frames import GeoOrigin
from companion.core.guard import AutopilotGuard
from companion.core.messages import (
    AnimalObservation,
    Command,
    InboundValue,
    NodeOutput,
    OperatorText,
    OwnHeartbeat,
    Setpoint,
)
from companion.core.mission import Goal, MissionProgress, resolve_goals
from companion.core.navigator import Navigator, NavStep
from companion.core.phase import COMMANDING, Phase
from companion.core.rejections import note_rejected
from companion.core.resume import armed_at_start_text, resumed_goals
from companion.core.safety import Action, Reason, decision_for
from companion.core.species import SpeciesTable
from companion.core.state import NedState
from companion.core.telemetry import Attitude, CommandAck, GlobalOrigin, Heartbeat, HomePosition, StatusText
from companion.core.tracks import TrackRejected, TrackTable

log = logging.getLogger(__name__)

# MAV_SEVERITY, MAV_STATE and MAV_RESULT (common.xml / minimal.xml).
SEVERITY_WARNING, SEVERITY_NOTICE, SEVERITY_INFO = 4, 5, 6
MAV_STATE_STANDBY, MAV_STATE_ACTIVE, MAV_RESULT_ACCEPTED = 3, 4, 0

RETRY_S = 1.0               # re-send a command the autopilot has not acted on
STREAM_REQUEST_S = 2.0      # re-ask for telemetry until it flows
ARM_TIMEOUT_S = 60.0        # give up arming (real PX4/ArduPilot may need ~40 s after boot)
TAKEOFF_TIMEOUT_S = 120.0   # give up a take-off that does not reach its altitude
CLIMB_SEEN_M = 1.0          # NAV_TAKEOFF took once the vehicle is this far up


class Node:
    def __init__(self, config: CompanionConfig, species: SpeciesTable,
                 timing_clock: Callable[[], float] | None = None) -> None:
        """`timing_clock`: a shell's perf_counter, timing each plan (Plan.timings_ms); no decision reads it."""
        self.config = config
        self.tracks = TrackTable(config.tracks)
        self.navigator = Navigator(config, species, timing_clock)
        self.guard = AutopilotGuard(config, species)
        self.phase = Phase.WAIT_AUTOPILOT
        self.flavor: Flavor | None = None
        self.autopilot: tuple[int, int] | None = None
        self.heartbeat: Heartbeat | None = None
        self.position: NedState | None = None
        self.position_received_s = -math.inf
        self.yaw_rad: float | None = None
        self.origin: GeoOrigin | None = None
        self.home_ned: tuple[float, float, float] | None = None
        self.mission: MissionProgress | None = None
        self.counters: Counter[str] = Counter()
        self.events: list[NodeEvent] = []      # what we said and the autopilot said, for reports
        self._out: list[NodeOutput] = []
        self._next_heartbeat_s = -math.inf
        self._cadence = Cadence(config.stream.setpoint_rate_hz)
        self._next_stream_request_s = -math.inf
        self._timers: dict[str, float] = {}
        self._arming_since_s: float | None = None
        self._launch_ned: tuple[float, float, float] | None = None
        self._takeoff_since_s = -math.inf
        self._engaged = False
        self._resuming: str | None = None      # mission.resume, when we started with the vehicle armed
        self._detector_clocks = DetectorClocks()
        self.last_setpoint: Setpoint | None = None
        self._plan_for: Goal | None = None      # the goal to plan for after this tick's output

    # ---- in --------------------------------------------------------------
    def handle(self, value: InboundValue | None, now: float, source: tuple[int, int] = (0, 0)) -> None:
        """Fold one translated message into the state. Never raises on a bad value."""
        if value is None:
            return
        if isinstance(value, AnimalObservation):
            self._handle_track(value, now, source)
            return
        if isinstance(value, Heartbeat):
            self._handle_heartbeat(value, now)
            return
        if self.autopilot is None or source != self.autopilot:
            if not isinstance(value, StatusText):
                self.counters["ignored_not_from_autopilot"] += 1
            return
        if isinstance(value, NedState):
            self.position = value
            self.position_received_s = now
        elif isinstance(value, Attitude):
            self.yaw_rad = value.yaw_rad
        elif isinstance(value, GlobalOrigin):
            self.origin = value.origin
        elif isinstance(value, HomePosition):
            self.home_ned = (value.north_m, value.east_m, value.down_m)
            if self.origin is None:
                self.origin = value.ekf_origin()
        elif isinstance(value, CommandAck):
            if value.result != MAV_RESULT_ACCEPTED:
                log.info("autopilot answered command %d with result %d", value.command, value.result)
        elif isinstance(value, StatusText):
            log.info("autopilot says: %s", value.text)
            self.events.append(NodeEvent(now, value.text, None, self.position, now - self.position_received_s, True))
        else:
            self.guard.handle(value, now)           # PARAM_VALUE, MISSION_* (the rest it ignores)

    def handle_rejected(self, kind: str, reason: str, now: float) -> None:
        """The codec rejected a message (bad values): counted by type, logged once per type every 10 s."""
        note_rejected(self.counters, self._timers, kind, reason, now)

    def _handle_heartbeat(self, hb: Heartbeat, now: float) -> None:
        source = (hb.system_id, hb.component_id)
        if self.autopilot is None:
            flavor = flavor_for(hb)
            if flavor is None or hb.component_id != self.config.link.autopilot_component_id:
                return
            self.autopilot, self.flavor = source, flavor
            self.phase = Phase.WAIT_POSITION
            self._say(now, SEVERITY_INFO, f"Companion bound to {flavor.name} sys {hb.system_id}")
        if source != self.autopilot:
            return
        previous, self.heartbeat = self.heartbeat, hb
        flavor, _ = self._bound()
        if previous is not None and previous.custom_mode != hb.custom_mode:
            log.info("autopilot mode: %s -> %s", flavor.mode_name(previous), flavor.mode_name(hb))
        in_mode = flavor.in_command_mode(hb)
        if in_mode and self.phase in (Phase.WAIT_PILOT, Phase.ARMING):
            self._engaged = True
        ours = self.phase is Phase.FINISHING and flavor.in_final_mode(hb, "land")
        if self._engaged and not in_mode and not ours and self.phase in COMMANDING | {Phase.ARMING}:
            self._stop(now, Reason.PILOT_MODE_CHANGE, mode=flavor.mode_name(hb))
        elif previous is not None and previous.armed and not hb.armed and self.phase in COMMANDING:
            self._stop(now, Reason.VEHICLE_DISARMED)

    def _handle_track(self, obs: AnimalObservation, now: float, source: tuple[int, int]) -> None:
        if source[1] not in self.config.link.detector_component_ids:
            self.counters["track_from_unknown_component"] += 1
            return
        obs = obs.at_time(self._detector_clocks.to_ours(source[1], obs.time_s, now))
        result = self.tracks.update(obs, now)
        if isinstance(result, TrackRejected):
            self.counters[f"track_rejected_{result.reason}"] += 1

    # ---- out -------------------------------------------------------------
    def tick(self, now: float) -> list[NodeOutput]:
        """Everything to send at `now`, in order."""
        if now >= self._next_heartbeat_s:
            self._out.append(OwnHeartbeat(MAV_STATE_ACTIVE if self.phase in COMMANDING else MAV_STATE_STANDBY))
            self._next_heartbeat_s = now + 1.0 / self.config.link.heartbeat_hz
        self._out += self.guard.tick(now, self, self._say)
        if self.phase is Phase.WAIT_POSITION:
            self._wait_position(now)
        if self.phase is Phase.WAIT_PILOT:
            self._stream_hold(now)
            if self._engaged:
                self._start_mission(now)
        elif self.phase is Phase.ARMING:
            self._arming(now)
        elif self.phase is Phase.TAKEOFF:
            self._takeoff(now)
        elif self.phase in COMMANDING:
            self._fly_mission(now)
        out, self._out = self._out, []
        return out

    def _wait_position(self, now: float) -> None:
        if now >= self._next_stream_request_s:
            flavor, _ = self._bound()
            self._out.extend(flavor.stream_requests() + flavor.origin_requests())
            self._next_stream_request_s = now + STREAM_REQUEST_S
        if not self._telemetry_fresh(now):
            return
        self._say(now, SEVERITY_INFO, "Companion: position received")
        flavor, hb = self._bound()
        if hb.armed:                # a restart mid-flight: never arm, take off or switch modes (core.resume)
            self._resuming = resume = self.config.mission.resume
            self.phase = Phase.STOPPED if resume == "never" else Phase.WAIT_PILOT
            self._say(now, SEVERITY_WARNING, armed_at_start_text(flavor.mode_name(hb), resume,
                                                                 flavor.in_command_mode(hb), flavor.command_mode))
        elif self.config.mission.arm_and_takeoff:
            self.phase = Phase.ARMING
            self._arming_since_s = now
        else:
            self.phase = Phase.WAIT_PILOT
            self._say(now, SEVERITY_NOTICE, f"Companion ready: select {self._bound()[0].command_mode} to start")

    def _arming(self, now: float) -> None:
        flavor, hb = self._bound()
        assert self._arming_since_s is not None     # set on entering ARMING
        if now - self._arming_since_s > ARM_TIMEOUT_S:
            self._stop(now, Reason.ARM_TIMED_OUT)
            return
        if flavor.streams_before_engage:
            self._stream_hold(now)
            since = self._cadence.since_s
            if since is None or now - since < self.config.stream.offboard_warmup_s:
                return                          # no proof of life yet (telemetry stale)
        if not self.guard.settled(now): return  # the autopilot's failsafes set first (core.guard)
        if not hb.armed and self._animal_within_standoff(now):
            return                              # climbs happen away from animals
        if not flavor.in_command_mode(hb):
            self._command(now, "engage", flavor.engage())
        elif not hb.armed:
            self._command(now, "arm", flavor.arm())
        else:
            self._launch_ned = self._position_ned()
            self._takeoff_since_s = now
            self.phase = Phase.TAKEOFF
            self._say(now, SEVERITY_INFO, f"Companion: taking off to {self.config.mission.takeoff_alt_m:.0f} m")
            self._takeoff(now)

    def _takeoff(self, now: float) -> None:
        assert self._launch_ned is not None         # set on entering TAKEOFF
        north, east, down = self._launch_ned
        target_down = down - self.config.mission.takeoff_alt_m
        if now - self._takeoff_since_s > TAKEOFF_TIMEOUT_S:
            self._stop(now, Reason.TAKEOFF_TIMED_OUT)
            return
        flavor, _ = self._bound()
        if not flavor.takeoff_by_command:
            self._stream(now, Setpoint(now, north, east, target_down, yaw_rad=self.yaw_rad))
        elif self._position_ned()[2] > down - CLIMB_SEEN_M:
            # Until the climb shows, repeat NAV_TAKEOFF: one lost packet must
            # not leave the vehicle to auto-disarm on the ground (DISARM_DELAY).
            self._command(now, "takeoff", flavor.takeoff(self.config.mission.takeoff_alt_m))
        if not self._telemetry_fresh(now):
            return
        if self._position_ned()[2] <= target_down + self.config.guidance.altitude_tolerance_m:
            self._start_mission(now)

    def _start_mission(self, now: float) -> None:
        if self._launch_ned is None:
            self._launch_ned = self._position_ned()
        home = self.home_ned or self._launch_ned
        try:
            goals = resolve_goals(self.config.mission, self.origin, home)
        except ValueError as exc:
            self._say(now, SEVERITY_WARNING, "Companion: no EKF origin for lat/lon waypoints")
            log.warning("%s", exc)
            return
        if self._resuming is not None or not goals:     # resumed, or no survey: keep station, keep animals out
            goals = resumed_goals(goals, self._position_ned(), self._resuming or "hold")
        self.mission = MissionProgress(goals, self.config.acceptance_radius_m)
        self.phase = Phase.MISSION
        self._say(now, SEVERITY_INFO, f"Companion: mission started, {len(goals)} waypoints")

    def _fly_mission(self, now: float) -> None:
        """Survey (MISSION), then keep station at the last goal (HOLDING, the `hold` final action), or
        keep station until landing is safe (FINISHING): the companion keeps every animal out of reach
        until the very end, so an animal walking at a hovering drone is escaped."""
        if not self._cadence.due(now):
            return
        mission = self.mission
        assert mission is not None                  # set on entering MISSION, kept after
        goal = mission.current or mission.goals[-1]
        step = self._navigate(now, goal)
        if self.phase is not Phase.MISSION:
            if self.phase is Phase.FINISHING:
                self._land_when_clear(now)
            return
        if self._telemetry_fresh(now) and not step.goal_substituted:
            reached = mission.update(*self._position_ned())
            if reached is not None:
                self._say(now, SEVERITY_INFO,
                          f"Companion: {reached.label} of {len(mission.goals)} reached")
        if mission.done:
            action = self.config.mission.final_action
            self.phase = Phase.HOLDING if action == "hold" else Phase.FINISHING
            self._say(now, SEVERITY_INFO, f"Companion: mission complete, {action}")

    def _navigate(self, now: float, goal: Goal) -> NavStep:
        self.tracks.expire(now)
        fresh = self._telemetry_fresh(now)
        step = self.navigator.step(now, self.position if fresh else None, self.position_received_s,
                                   self.yaw_rad, self.last_setpoint)
        self._plan_for = goal
        if step.announce:
            self._say(now, int(step.decision.severity), step.decision.text, step.decision.reason)
        if step.setpoint is not None:
            self._stream(now, step.setpoint)
        return step

    def _land_when_clear(self, now: float) -> None:
        """Land (`land`, or `rtl` once home: we fly home ourselves) only with
        no animal within the climb/descent stand-off (research §6(b)4)."""
        flavor, hb = self._bound()
        if flavor.in_final_mode(hb, "land"):
            self.phase = Phase.DONE
            self.guard.restore(now)                 # the end of the mission: a clean hand-back
            return
        if self._telemetry_fresh(now) and not self._animal_within_standoff(now):
            self._command(now, "final", flavor.final("land"))

    def _animal_within_standoff(self, now: float) -> bool:
        """Is any tracked animal closer than the climb/descent stand-off?
        Says so (every 30 s) while it is."""
        north, east, _ = self._position_ned()
        nearest = min((math.hypot(a.north_m - north, a.east_m - east) for a in self.tracks.predict(now)),
                      default=math.inf)
        if nearest >= self.config.safety.climb_descent_standoff_m:
            return False
        if now >= self._timers.get("standoff_notice", -math.inf):
            self._say(now, SEVERITY_NOTICE, f"Waiting: animal {nearest:.0f} m away, no climb/descent")
            self._timers["standoff_notice"] = now + 30.0
        return True

    def replan_if_due(self, now: float) -> bool:
        """Plan after a tick that navigated, once its setpoint is on its way
        (the drivers call this right after sending `tick`'s output): the
        stream never waits for A*. A tick that did not navigate plans nothing,
        so replay, which only re-runs ticks that sent something, agrees."""
        goal, self._plan_for = self._plan_for, None
        if goal is None:
            return False
        fresh = self._telemetry_fresh(now)
        return self.navigator.replan_if_due(now, self.position if fresh else None, self.yaw_rad,
                                            self.tracks, goal)

    def shutdown(self, now: float) -> list[NodeOutput]:
        """The daemon is stopping: stop commanding, hand the vehicle to its hold (safety.HAND_OVERS), tell the
        operator, put back what the guard changed (the shell keeps ticking while `guard.busy`)."""
        self._stop(now, Reason.SHUTTING_DOWN)
        self.guard.restore(now)
        out, self._out = self._out, []
        return out

    # ---- helpers ---------------------------------------------------------
    def _stream(self, now: float, setpoint: Setpoint) -> None:
        """Send `setpoint` if one is due (setpoint_rate_hz), whatever else happened."""
        if self._cadence.take(now):        # core.cadence: late ticks keep the cadence
            self.last_setpoint = setpoint
            self._out.append(setpoint)

    def _stream_hold(self, now: float) -> None:
        """Proof-of-life setpoints at the current position (PX4 needs them
        flowing before OFFBOARD can be selected, by us or by the pilot)."""
        if not self._bound()[0].streams_before_engage or not self._telemetry_fresh(now):
            return
        north, east, down = self._position_ned()
        self._stream(now, Setpoint(now, north, east, down, yaw_rad=self.yaw_rad))

    def _command(self, now: float, key: str, command: Command) -> None:
        if now >= self._timers.get(key, -math.inf):
            self._out.append(command)
            self._timers[key] = now + RETRY_S

    def _stop(self, now: float, reason: Reason, **details: str) -> None:
        """Carry out what the safety table says for a stopping event: stop
        commanding for good and tell the operator in the table's words."""
        decision = decision_for(reason, **details)
        if decision.hand_over is not None and self.phase in COMMANDING:
            self._out.append(self._bound()[0].final(decision.hand_over))
        if decision.action is Action.STOP_COMMANDING:
            self.phase = Phase.STOPPED
        self._say(now, int(decision.severity), decision.text, reason)

    def _say(self, now: float, severity: int, text: str, reason: Reason | None = None) -> None:
        text = text[:50]
        self.events.append(NodeEvent(now, text, reason, self.position, now - self.position_received_s))
        (log.warning if severity <= SEVERITY_WARNING else log.info)("%s", text)
        self._out.append(OperatorText(severity, text))

    def _telemetry_fresh(self, now: float) -> bool:
        return (self.position is not None
                and now - self.position_received_s <= self.config.safety.telemetry_timeout_s)

    def _position_ned(self) -> tuple[float, float, float]:
        p = self.position
        assert p is not None, "no LOCAL_POSITION_NED yet"   # every phase after WAIT_POSITION has one
        return (p.north_m, p.east_m, p.down_m)

    def _bound(self) -> tuple[Flavor, Heartbeat]:
        """The bound autopilot's flavor and last HEARTBEAT (every phase after WAIT_AUTOPILOT has both)."""
        assert self.flavor is not None and self.heartbeat is not None, "no autopilot bound yet"
        return self.flavor, self.heartbeat
