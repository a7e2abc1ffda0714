"""The autopilot guard: the autopilot's own failsafes set while the companion flies.

    guard = AutopilotGuard(config, species)
    guard.handle(value, now)                 # PARAM_VALUE, MISSION_* from the bound autopilot (others ignored)
    out = guard.tick(now, node, say)         # ParamRead/ParamSet/Mission*Out to send; say(now, severity, text)
    guard.settled(now)                       # the node arms only once this is true
    guard.restore(now); guard.busy           # a clean hand-back: every change undone

What it writes is companion.core.autopilot_guard's table (parameters) and
companion.core.fence_plan's (fence, rally points). The sequence:

1. Once the autopilot is bound and the position known: read every parameter
   of the table (the originals), download the FENCE and RALLY items already on
   the vehicle (theirs are kept: ours are added after them, and theirs are
   what a hand-back puts back), then write ours and upload fence and rally
   points (once the EKF origin is known). `settled` holds the node's arming
   until that is done, or `setup_timeout_s` has passed.
2. In flight, every `update_period_s`: the return altitude follows the species
   seen (only up); the fence is uploaded again when a zone came, went or moved
   by more than `move_threshold_m`, at most every `min_upload_interval_s`
   (static zones ride along unchanged); rally points when their set changes.
3. `restore`: every parameter back to its original, the fence and rally
   points back to what was there (cleared if nothing was).

With `planner.classic` or `planner.paper_n` (the paper's A*, which flies
through keep-outs on purpose, for the comparison) no fence is written.

Nothing here stops the mission: a refused or unknown parameter, a refused
or failed transfer is said to the operator (STATUSTEXT), logged, counted
(`counters`), and the rest goes on.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections import Counter
from collections.abc import Callable
from typing import Protocol

from companion.core.autopilot_guard import OA_DIJKSTRA, GuardParam, fence_type, params_for, return_altitude_m
from companion.core.config import CompanionConfig
from companion.core.fence_plan import FenceZones, fence_items, fence_zones, rally_items, rally_points, zones_moved
from companion.core.flavor import Flavor
from companion.core.frames import GeoOrigin
from companion.core.mission import resolve_goals
from companion.core.mission_client import MissionClient, TransferResult
from companion.core.own_cells import paper_radius_cells
from companion.core.param_client import ParamClient, ParamReport
from companion.core.protocol import (
    MISSION_TYPE_FENCE,
    MISSION_TYPE_RALLY,
    PROTOCOL_IN,
    MissionItem,
    ParamValue,
    ProtocolOut,
)
from companion.core.species import SpeciesTable
from companion.core.state import NedState
from companion.core.tracks import TrackTable

log = logging.getLogger(__name__)

INFO, NOTICE, WARNING = 6, 5, 4          # MAV_SEVERITY
FEATURES = ("loss_action", "return_altitude", "fence", "rally")
MAX_RALLY_ITEMS = 8                      # PX4 stores 8 safe points (dataman DM_KEY_SAFE_POINTS_MAX)
Say = Callable[[float, int, str], None]  # (now, MAV_SEVERITY, text): the node's operator text


class GuardHost(Protocol):
    """What the guard reads of the node."""
    @property
    def flavor(self) -> Flavor | None: ...
    @property
    def position(self) -> NedState | None: ...
    @property
    def origin(self) -> GeoOrigin | None: ...
    @property
    def home_ned(self) -> tuple[float, float, float] | None: ...
    @property
    def tracks(self) -> TrackTable: ...


class AutopilotGuard:
    def __init__(self, config: CompanionConfig, species: SpeciesTable) -> None:
        self.config, self.species = config, species
        # the paper's A* (classic n = 0, paper_n) flies through keep-outs on purpose: no fence to stop it
        self.cfg = dataclasses.replace(config.autopilot_guard, fence=config.autopilot_guard.fence
                                       and paper_radius_cells(config.planner) is None)
        self.state = "waiting" if self.cfg.enabled else "off"    # -> setup -> flying -> restoring -> done
        self.counters: Counter[str] = Counter()
        self.params = ParamClient(bytewise=True)
        self.missions = MissionClient((config.link.system_id, config.link.component_id))
        self._table: tuple[GuardParam, ...] = ()
        self._texts: list[tuple[int, str]] = []
        self._setup_since_s = math.inf
        self._next_update_s = -math.inf
        self._updated = False                # fence and rally looked at once (the setup needs that)
        self._originals: dict[int, tuple[MissionItem, ...] | None] = {}    # None: the download failed
        self._ours_up: dict[int, bool] = {MISSION_TYPE_FENCE: False, MISSION_TYPE_RALLY: False}
        self._pending: dict[int, object] = {}
        self._uploaded_zones: FenceZones | None = None
        self._uploaded_rally: tuple[tuple[float, float], ...] | None = None
        self._last_fence_s = -math.inf
        self._seen_species: set[str] = set()
        self._return_alt_m: float | None = None
        self._told: set[str] = set()

    # ---- the node's calls --------------------------------------------------
    def handle(self, value: object, now: float) -> None:
        if self.state in ("off", "waiting") or not isinstance(value, PROTOCOL_IN):
            return
        if isinstance(value, ParamValue):
            self.params.handle(value, now)
        else:
            self.missions.handle(value, now)

    def tick(self, now: float, host: GuardHost, say: Say) -> list[ProtocolOut]:
        if self.state == "off":
            return []
        if self.state == "waiting":
            if host.flavor is None or host.position is None:
                return []
            self._start(now, host.flavor)
        self._digest(now)                       # what came in since the last tick
        if self.state in ("setup", "flying"):
            self._follow(now, host)
        out: list[ProtocolOut] = [*self.params.tick(now), *self.missions.tick(now)]
        self._digest(now)                       # what the clients' timeouts decided
        for severity, text in self._texts:
            say(now, severity, text)
        self._texts.clear()
        return out

    def settled(self, now: float) -> bool:
        """The setup is done (or gave up): the node may arm."""
        if self.state == "setup" and now - self._setup_since_s >= self.cfg.setup_timeout_s:
            self._say(WARNING, f"Guard: setup incomplete after {self.cfg.setup_timeout_s:.0f} s")
            self.state = "flying"
        return self.state != "setup" and self.state != "waiting"

    def restore(self, now: float) -> None:
        """A clean hand-back: put back every parameter, the fence and the rally points."""
        if self.state not in ("setup", "flying"):
            return
        self.state = "restoring"
        self.params.restore()
        self.missions.cancel_queued()
        for kind in (MISSION_TYPE_FENCE, MISSION_TYPE_RALLY):
            original = self._originals.get(kind)
            if original is None or not (self._ours_up[kind] or self.missions.pending(kind, "upload")):
                continue
            if original:
                self.missions.upload(kind, original)
            else:
                self.missions.clear(kind)

    @property
    def busy(self) -> bool:
        """A hand-back is still under way (the shells keep the loop running for it)."""
        return self.state == "restoring"

    # ---- the sequence -------------------------------------------------------
    def _start(self, now: float, flavor: Flavor) -> None:
        self.state, self._setup_since_s = "setup", now
        self.params = ParamClient(bytewise=flavor.name == "px4")    # PX4 packs INT32 bytewise, ArduPilot casts
        self._table = params_for(flavor.name, [f for f in FEATURES if getattr(self.cfg, f)])
        for p in self._table:
            if p.kind == "fixed":
                self.params.want(p.name, float(p.value or 0.0))
            elif p.kind == "fence_type":
                self.params.read("FENCE_ENABLE")
                self.params.read(p.name)
            else:
                self.params.read(p.name)
        for kind, on in ((MISSION_TYPE_FENCE, self.cfg.fence), (MISSION_TYPE_RALLY, self.cfg.rally)):
            if on:
                self.missions.download(kind)
        self._say(INFO, "Guard: setting the autopilot's failsafes")

    def _follow(self, now: float, host: GuardHost) -> None:
        """Derived parameters, then (every update_period_s) fence and rally points."""
        for animal in host.tracks.predict(now):
            self._seen_species.add(self.species.get(animal.species, animal.confidence).name)
        for p in self._table:
            if p.kind == "return_alt":
                self._want_return_alt(p)
            elif p.kind == "fence_type" and f"want {p.name}" not in self._told:
                enabled, original = self.params.original("FENCE_ENABLE"), self.params.original(p.name)
                if original is not None and (enabled is not None or not self.params.pending("FENCE_ENABLE")):
                    self._told.add(f"want {p.name}")
                    self.params.want(p.name, fence_type(original, enabled == 1))
            elif p.kind == "check":
                self._check_oa(p)
        if now >= self._next_update_s and host.origin is not None and host.position is not None:
            self._next_update_s = now + self.cfg.update_period_s
            self._update_fence(now, host, host.origin, host.position)
            self._update_rally(now, host, host.origin, host.position)
            wanted = [k for k, on in ((MISSION_TYPE_FENCE, self.cfg.fence), (MISSION_TYPE_RALLY, self.cfg.rally)) if on]
            self._updated = all(k in self._originals for k in wanted)     # looked at with the originals known
        if self.state == "setup" and self._updated and not self.params.busy and not self.missions.busy:
            self.state = "flying"
            self._say(INFO, f"Guard: {len(self.params.changed())} params, "
                            f"{self._uploaded_zones.count if self._uploaded_zones else 0} zones, "
                            f"{len(self._uploaded_rally or ())} rally points")

    def _want_return_alt(self, p: GuardParam) -> None:
        original = self.params.original(p.name)
        if original is None:
            return
        seen = [self.species.rows[name] for name in sorted(self._seen_species)]
        altitude, capped = return_altitude_m(seen, original / p.scale, self.cfg.max_return_alt_m,
                                             self.cfg.return_alt_margin_m)
        for name in capped:
            self._say_once(f"cap {name}", NOTICE, f"Guard: {name} lid over return cap")
        if self._return_alt_m is None or altitude > self._return_alt_m + 0.5:
            if altitude > original / p.scale + 0.5:
                self._say(NOTICE, f"Guard: return altitude {altitude:.0f} m")
            self._return_alt_m = altitude
            self.params.want(p.name, round(altitude * p.scale, 1))

    def _check_oa(self, p: GuardParam) -> None:
        value = self.params.value(p.name)
        if value is not None and int(value) not in OA_DIJKSTRA:
            self._say_once("oa", NOTICE, f"Guard: {p.name} {value:g}, RTL not routed round zones")

    def _update_fence(self, now: float, host: GuardHost, origin: GeoOrigin, position: NedState) -> None:
        original = self._originals.get(MISSION_TYPE_FENCE)
        if not self.cfg.fence or original is None or self.missions.pending(MISSION_TYPE_FENCE):
            return
        home = host.home_ned or (position.north_m, position.east_m, position.down_m)
        zones = fence_zones(host.tracks.predict(now), self.species, self.config.planner.static_zones,
                            (position.north_m, position.east_m), self._return_alt_m or 0.0, home[2], self.cfg,
                            self.config.planner.group_link_m)
        if zones.left_out_near_vehicle:
            self._say_once("near", NOTICE, "Guard: a zone at the vehicle left out of the fence")
        if not zones_moved(self._uploaded_zones, zones, self.cfg.move_threshold_m):
            return
        if now - self._last_fence_s < self.cfg.min_upload_interval_s:
            return
        if zones.count == 0 and not self._ours_up[MISSION_TYPE_FENCE]:
            self._uploaded_zones = zones      # nothing of ours to put up, nothing to take down
            return
        self._last_fence_s = now
        self._pending[MISSION_TYPE_FENCE] = zones
        self.missions.upload(MISSION_TYPE_FENCE, list(original) + fence_items(zones, origin))

    def _update_rally(self, now: float, host: GuardHost, origin: GeoOrigin, position: NedState) -> None:
        original = self._originals.get(MISSION_TYPE_RALLY)
        if not self.cfg.rally or original is None or self.missions.pending(MISSION_TYPE_RALLY):
            return
        home = host.home_ned or (position.north_m, position.east_m, position.down_m)
        try:
            goals = resolve_goals(self.config.mission, origin, home)
        except ValueError:
            goals = ()
        limit = min(self.cfg.max_rally_points, MAX_RALLY_ITEMS - len(original))
        points = rally_points([(g.north_m, g.east_m) for g in goals], host.tracks.predict(now), self.species,
                              self.config.planner.static_zones, (home[0], home[1]),
                              self.config.safety.climb_descent_standoff_m, self.cfg, limit)
        if points == self._uploaded_rally:
            return
        if not points and not self._ours_up[MISSION_TYPE_RALLY]:
            self._uploaded_rally = points        # nothing of ours to put up, nothing to take down
            return
        self._pending[MISSION_TYPE_RALLY] = points
        altitude = self._return_alt_m or 0.0
        self.missions.upload(MISSION_TYPE_RALLY, list(original) + rally_items(points, origin, altitude))

    # ---- what came of it ------------------------------------------------------
    def _digest(self, now: float) -> None:
        for report in self.params.reports:
            self._param_report(report)
        self.params.reports.clear()
        for result in self.missions.results:
            self._transfer_result(result)
        self.missions.results.clear()
        if self.state == "restoring" and not self.params.busy and not self.missions.busy:
            self.state = "done"
            failed = self.counters["guard_restore_failed"]
            self._say(INFO if not failed else WARNING,
                      "Guard: autopilot settings restored" if not failed else f"Guard: {failed} not restored")

    def _param_report(self, r: ParamReport) -> None:
        self.counters[f"guard_param_{r.outcome}"] += 1
        log.info("guard: %s %s (holds %s, wanted %s)", r.name, r.outcome, r.value, r.wanted)
        if r.outcome == "set" and r.name == "FENCE_ENABLE":
            self._say(INFO, "Guard: fence enabled")
        elif r.outcome == "refused":
            self._say(WARNING, f"Guard: {r.name} refused, holds {r.value:g}")
        elif r.outcome == "unknown":
            self._say(WARNING, f"Guard: no {r.name} on the autopilot")
        elif r.outcome == "restore_failed":
            self.counters["guard_restore_failed"] += 1
            self._say(WARNING, f"Guard: {r.name} not restored, holds {r.value:g}")

    def _transfer_result(self, r: TransferResult) -> None:
        kind, name = r.mission_type, r.type_name
        if r.op == "download":
            self._originals[kind] = r.items if r.ok else None
            if not r.ok:
                self.counters[f"guard_{name}_failed"] += 1
                self._say(WARNING, f"Guard: {name} download failed, not mirrored")
            return
        pending = self._pending.pop(kind, None)
        if self.state == "restoring" or self.state == "done":
            if not r.ok:
                self.counters["guard_restore_failed"] += 1
                self._say(WARNING, f"Guard: {name} not restored ({r.why})")
            return
        if not r.ok:
            self.counters[f"guard_{name}_failed"] += 1
            log.warning("guard: %s upload failed: %s", name, r.why)
            self._say(WARNING, f"Guard: {name} upload failed: {r.why}")
            return
        self.counters[f"guard_{name}_uploads"] += 1
        if kind == MISSION_TYPE_FENCE and isinstance(pending, FenceZones):
            self._uploaded_zones = pending
            self._ours_up[kind] = pending.count > 0 or self._ours_up[kind]
            after = [p for p in self._table if p.kind == "after_fence"]
            if pending.count > 0 and after and "fence on" not in self._told:
                self._told.add("fence on")
                for p in after:
                    self.params.want(p.name, float(p.value or 0.0))
        elif kind == MISSION_TYPE_RALLY and isinstance(pending, tuple):
            self._uploaded_rally = pending
            self._ours_up[kind] = bool(pending) or self._ours_up[kind]

    def _say(self, severity: int, text: str) -> None:
        self._texts.append((severity, text))

    def _say_once(self, key: str, severity: int, text: str) -> None:
        if key not in self._told:
            self._told.add(key)
            self._say(severity, text)
