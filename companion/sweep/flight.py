"""One sweep flight: `fly_one(family_path, seed, config_name) -> record`.

Draws the scenario (companion.sweep.generate.draw), flies it in lockstep
(companion.app.lockstep.fly, direct: no MAVLink bytes in, the same flight)
with the named planner config, and flattens the
SITL judge's report into one JSON-able record (one line of results.jsonl).
`fly_flight(..., with_map=True)` flies the same flight (seeded: the same
record) watched by a FlightMonitor, for the demo-style report a map is drawn
from (companion.sweep.worst).

Configs (CONFIGS): "ours" is configs/default.yaml as shipped; "classic" is
the same with the paper's n = 0 planning (`planner.classic`); "paper1" and
"paper2" the paper's improved A* with n = 1 and 2 (`planner.paper_n`: each
animal blocks the cross of n cells about its own, companion.core.own_cells).
All four search the same way (`planner.mode`), so they differ in n alone.
A family's `grid_cell_m` sets the planner's cell for all of them (the
paper's grid cases: n cells is a distance only on a coarse grid).
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from companion.app.lockstep import EPOCH_S, companion_time, fly
from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from companion.core.config import CompanionConfig
from companion.reports.demo_report import build_report
from companion.reports.flight_monitor import FlightMonitor
from companion.sweep.family import Family, load_family
from companion.sweep.generate import draw
from sim.scenario import scenario_from_mapping

# What a flight's record may differ in from run to run: wall-clock timings.
TIMING_FIELDS = ("wall_s", "plan_median_ms", "plan_p99_ms")
# name -> what it changes in the shipped config's planner section
CONFIGS: dict[str, dict[str, Any]] = {"ours": {}, "classic": {"classic": True},
                                      "paper1": {"paper_n": 1}, "paper2": {"paper_n": 2}}


def flight_config(shipped: CompanionConfig, family: Family, config_name: str) -> CompanionConfig:
    """The shipped config with the named planner changes (CONFIGS; KeyError
    if unknown) and the family's own grid cell (the paper's coarse cells)."""
    changes = dict(CONFIGS[config_name])
    if family.grid_cell_m is not None:
        changes["cell_m"] = family.grid_cell_m
    return replace(shipped, planner=replace(shipped.planner, **changes))


@dataclass(frozen=True)
class Flight:
    record: dict[str, Any]                  # the line of results.jsonl
    map_report: dict[str, Any] | None       # with_map: the demo-style report (companion.reports.demo_map draws it)


def fly_one(family_path: str, seed: int, config_name: str, time_limit_s: float | None = None) -> dict[str, Any]:
    """Fly (family, seed) with config `config_name`; `time_limit_s` caps
    the family's own limit (tests). Raises KeyError on an unknown config."""
    return fly_flight(family_path, seed, config_name, time_limit_s).record


def fly_flight(family_path: str, seed: int, config_name: str, time_limit_s: float | None = None, *,
               with_map: bool = False) -> Flight:
    """fly_one's flight; `with_map`: also watched for its map (slower)."""
    started = time.perf_counter()
    loaded = load_config(default_config_path())
    family = load_family(family_path, loaded.species)
    config = flight_config(loaded.config, family, config_name)
    mapping = draw(family, seed, loaded.species)
    scenario = scenario_from_mapping(mapping, file=family.file, species_table=loaded.species)
    plan_ms: list[float] = []
    last_plan: list[object] = [None]
    monitor = FlightMonitor(loaded.species, sim_epoch_s=EPOCH_S) if with_map else None

    def collect(world: Any, node: Any) -> None:
        if monitor is not None:
            monitor.observe(node, companion_time(world.now))
        plan = node.navigator.plan
        if plan is not None and plan is not last_plan[0]:
            last_plan[0] = plan
            if "total" in plan.timings_ms:
                plan_ms.append(plan.timings_ms["total"])

    # The draw's own limit (it grows with the survey); `time_limit_s` only caps it.
    limit = mapping["time_limit_s"] if time_limit_s is None else min(time_limit_s, mapping["time_limit_s"])
    with _quiet_companion_log():
        result = fly(scenario, mapping["flavor"], config, species=loaded.species,
                     time_limit_s=limit, progress=collect, timing_clock=time.perf_counter,
                     hold_after_complete_s=HOLD_AFTER_COMPLETE_S, direct=True)
    braking_s = mapping["mission"]["cruise_speed_m_s"] / loaded.config.guidance.max_accel_m_s2
    record = flight_record(family.name, seed, config_name, result.report, plan_ms,
                           wall_s=time.perf_counter() - started, braking_s=braking_s)
    map_report = None
    if monitor is not None:
        map_report = build_report(result.report, monitor.companion_part(), mode="lockstep", sweep_config=config_name)
    return Flight(record, map_report)


@contextlib.contextmanager
def _quiet_companion_log() -> Iterator[None]:
    """Only the companion's errors while a flight runs: a Dask worker has no
    log handler, so Python's last-resort one would print every safety
    announcement under the progress bar; the record carries what matters."""
    logger = logging.getLogger("companion")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


MISSION_COMPLETE_TEXT = "Companion: mission complete"     # companion.core.node's STATUSTEXT
# A generated survey ends in `hold`: keep station this long after it (animals
# still walk at a hovering drone), then end the flight.
HOLD_AFTER_COMPLETE_S = 60.0


def mission_time_s(report: dict[str, Any]) -> float | None:
    """Sim time at which the companion said the survey was flown (None if
    never): a flight with final action `hold` keeps station until the time
    limit, so the report's flight time alone says nothing about speed."""
    for event in report["companion"]["events"]:
        if str(event["text"]).startswith(MISSION_COMPLETE_TEXT):
            return float(event["time_s"])
    return None


def in_emergency(event: dict[str, Any], episodes: list[list[float]], braking_s: float) -> bool:
    """Did a protocol event start during a keep-out emergency
    (companion.core.emergency) or while braking from it (`braking_s`)?"""
    return any(a <= event["t_s"] <= b + braking_s for a, b in episodes)


def flight_record(family: str, seed: int, config_name: str, report: dict[str, Any], plan_ms: list[float],
                  wall_s: float, braking_s: float = 0.0) -> dict[str, Any]:
    """The flat record of one flight from its lockstep report. Protocol
    events during a counted keep-out emergency are kept apart
    (`protocol_emergency`) and also counted in `protocol_events`."""
    events = report["events"]
    episodes = report["companion"].get("keepout_emergencies", [])
    by_kind = Counter(str(e["kind"]) for e in events["protocol"])
    emergency = sum(1 for e in events["protocol"] if in_emergency(e, episodes, braking_s))
    margins = [a["margin_m"] for a in report["animals"] if a.get("margin_m") is not None]
    return {
        "family": family, "seed": seed, "config": config_name,
        "flavor": report["flavor"], "scenario": report["scenario"],
        "completed": bool(report["mission_complete"]),
        "phase": report["companion"]["phase"],
        "sim_time_s": report["sim_time_s"],
        "flight_time_s": report["flight_time_s"],
        "mission_time_s": mission_time_s(report),
        "path_length_m": report["path"]["distance_flown_m"],
        "disturbances": report["disturbances"],
        "protocol_events": report["protocol_events"],
        "protocol_too_fast": by_kind.get("too_fast", 0),
        "protocol_descending": by_kind.get("descending", 0),
        "protocol_other": sum(n for k, n in by_kind.items() if k not in ("too_fast", "descending")),
        "protocol_emergency": emergency,
        "keepout_emergencies": len(episodes),
        "failsafes": report["failsafes"],
        "min_margin_m": min(margins) if margins else None,
        "plans": report["companion"]["plans"],
        "decision_changes": report["companion"]["decision_changes"],
        "plan_median_ms": round(float(np.median(plan_ms)), 3) if plan_ms else None,
        "plan_p99_ms": round(float(np.percentile(plan_ms, 99)), 3) if plan_ms else None,
        "wall_s": round(wall_s, 3),
    }
