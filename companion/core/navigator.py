"""One guidance step of the mission: tracks -> plan -> safety -> setpoint.

The node calls `Navigator.step` once per setpoint period while it flies the
mission, and `Navigator.replan_if_due` right after that setpoint has gone out.
It replans at `planner.replan_hz`, and at once when the tracks change
materially (companion.core.tracks); between plans guidance keeps following the
last one, so the setpoint stream never waits for the planner.
companion.core.safety decides what the step may do; this module only carries that
out: follow the plan (nominal, escaping, waiting at a safe point), or hold.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

from companion.core.config import CompanionConfig
from companion.core.emergency import EmergencyLatch, FleeLimits, time_to_keepout_s
from companion.core.errors import InvalidInput, PlannerCrashed, PlanningError
from companion.core.guidance import Guidance, VehicleState
from companion.core.messages import Setpoint
from companion.core.mission import Goal
from companion.core.own_cells import paper_radius_cells
from companion.core.planner import Plan, Planner
from companion.core.safety import Action, PlanError, Reason, SafetyDecision, SafetyInputs, decide, should_announce
from companion.core.species import SpeciesTable
from companion.core.state import NedState
from companion.core.tracks import TrackTable

log = logging.getLogger(__name__)

ANNOUNCE_REPEAT_S = 10.0


@dataclass(frozen=True)
class NavStep:
    setpoint: Setpoint | None        # None: nothing safe to send (no position ever known)
    decision: SafetyDecision
    announce: bool                   # the decision changed: tell the operator
    goal_substituted: bool           # the plan stops short of the goal (goal in a zone)


class Navigator:
    def __init__(self, config: CompanionConfig, species: SpeciesTable,
                 timing_clock: Callable[[], float] | None = None) -> None:
        self.config = config
        self.planner = Planner.from_config(config, species, clock=timing_clock)
        self.guidance = Guidance.from_config(config)
        self.plan: Plan | None = None
        self.plan_error: PlanError | None = None     # the last attempt's failure, by class
        self.plans_made = 0
        self.decision_changes = 0       # how often the safety reason changed (commitment, reports)
        self._last_attempt_s = -math.inf
        self._last_goal: Goal | None = None
        self._escape_commit_until = -math.inf
        self._decision: SafetyDecision | None = None
        self._announced: dict[Reason, float] = {}     # when each reason was last told
        self.emergency = EmergencyLatch(config.safety.keepout_emergency_s)
        self._flee_limits = FleeLimits(config.guidance.approach_speed_fraction,
                                       config.planner.sigma_scale, config.planner.margin_m)

    def replan_if_due(self, now: float, position: NedState | None, yaw_rad: float | None,
                      tracks: TrackTable, goal: Goal) -> bool:
        """Plan again if it is time (replan_hz), the goal changed or the
        tracks changed materially. The node calls this after a setpoint has
        gone out, so a plan never delays the stream; the next step uses it."""
        if position is None or not self._replan_due(now, tracks, goal):
            return False
        return self._replan(now, VehicleState.from_local_position(position, yaw_rad), tracks, goal)

    def step(self, now: float, position: NedState | None, position_time_s: float | None,
             yaw_rad: float | None, last_setpoint: Setpoint | None) -> NavStep:
        """The setpoint for now from the current plan, as safety allows."""
        vehicle = None if position is None else VehicleState.from_local_position(position, yaw_rad)
        plan = self.plan
        at_stake = self._keepout_at_stake(now, vehicle)
        decision = decide(SafetyInputs(
            now_s=now, telemetry_time_s=position_time_s if vehicle is not None else None,
            outside_geofence=vehicle is not None and self._outside_fence(vehicle),
            plan_time_s=plan.time_s if plan is not None else None, plan_error=self.plan_error,
            animal_approaching=plan is not None and plan.animal_approaching,
            goal_substituted=plan is not None and plan.goal_substituted,
            keepout_at_stake=at_stake), self.config.safety)
        if self._decision is not None and decision.reason is not self._decision.reason:
            self.decision_changes += 1
        announce = should_announce(self._decision, decision) and self._quiet_long_enough(now, decision)
        self._decision = decision
        if announce:
            log.info("safety: %s (%s)", decision.text, decision.reason.value)
        setpoint = self._setpoint(now, decision, vehicle, last_setpoint)
        substituted = plan is None or not plan.reaches_goal
        return NavStep(setpoint, decision, announce, substituted)

    # ---- parts -----------------------------------------------------------
    def _keepout_at_stake(self, now: float, vehicle: VehicleState | None) -> bool:
        """The emergency latch (companion.core.emergency) over the plan's
        zones; the paper's A* (classic, paper_n) knows no keep-outs and has none."""
        if vehicle is None or self.plan is None or paper_radius_cells(self.config.planner) is not None:
            return self.emergency.update(now, math.inf)
        return self.emergency.update(now, time_to_keepout_s(
            self.plan.zones, vehicle.north_m, vehicle.east_m, now, self._flee_limits))

    def _quiet_long_enough(self, now: float, decision: SafetyDecision) -> bool:
        """A decision that flickers (an animal right at the edge of its swept
        zone) is told once per ANNOUNCE_REPEAT_S, not at every replan."""
        last = self._announced.get(decision.reason, -math.inf)
        if now - last < ANNOUNCE_REPEAT_S:
            return False
        self._announced[decision.reason] = now
        return True

    def _replan_due(self, now: float, tracks: TrackTable, goal: Goal) -> bool:
        if goal is not self._last_goal or self.plan is None and self.plan_error is None:
            return True
        if now - self._last_attempt_s >= 1.0 / self.config.planner.replan_hz:
            return True
        return tracks.material_change(now) is not None

    def _replan(self, now: float, vehicle: VehicleState, tracks: TrackTable, goal: Goal) -> bool:
        self._last_attempt_s, self._last_goal = now, goal
        try:
            self.plan = self.planner.plan((vehicle.north_m, vehicle.east_m, vehicle.down_m),
                                          (goal.north_m, goal.east_m, goal.down_m),
                                          tracks.predict(now), now=now,
                                          hysteresis=now < self._escape_commit_until,
                                          keep=self.plan if self.plan_error is None else None)
        except (PlanningError, InvalidInput) as exc:
            if self.plan_error is not type(exc):
                log.warning("planning failed: %s", exc)
            self.plan_error = type(exc)
            return False
        except Exception:       # a planner bug must make the vehicle hold, not kill the daemon
            if self.plan_error is not PlannerCrashed:
                log.exception("planner crashed; holding")
            self.plan_error = PlannerCrashed
            return False
        self.plan_error = None
        self.plans_made += 1
        if self.plan.start_escaped:
            # Commit to the escape: keep the drone escape_margin_m outside the
            # zones for a while, or a zone's edge wobbling with track noise
            # flips it between escaping and waiting at every replan.
            self._escape_commit_until = now + self.config.planner.escape_commit_s
        tracks.mark_planned(now)
        return True

    def _setpoint(self, now: float, decision: SafetyDecision, vehicle: VehicleState | None,
                  last: Setpoint | None) -> Setpoint | None:
        if decision.action is Action.STOP_COMMANDING:
            return None
        if vehicle is None:
            # Blind: hold where we last asked to be, never extrapolate.
            if last is None:
                return None
            return self.guidance.clamp(Setpoint(now, last.north_m, last.east_m, last.down_m,
                                                0.0, 0.0, 0.0, last.yaw_rad))
        if decision.action.sends_path and self.plan is not None:
            # The paper's A* (classic n = 0, or paper_n) knows obstacles, not
            # alert distances: no approach protocol either. Escapes keep the
            # caution rings' speed caps; only a keep-out at stake (FLEE) lifts them.
            zones = () if paper_radius_cells(self.config.planner) is not None else None
            ring_caps = decision.action is not Action.FLEE
            return self.guidance.follow(self.plan, vehicle, now, zones, ring_caps=ring_caps).setpoint
        return self.guidance.hold(vehicle, now)      # HOLD; RETURN_INSIDE (clamp moves it inside)

    def _outside_fence(self, vehicle: VehicleState) -> bool:
        fence = self.config.guidance.geofence
        if not fence.enabled:
            return False
        altitude = -vehicle.down_m
        return not (fence.north_min_m <= vehicle.north_m <= fence.north_max_m
                    and fence.east_min_m <= vehicle.east_m <= fence.east_max_m
                    and altitude <= fence.altitude_max_m)
