"""The SITL world and the companion in one process, stepped together.

Bytes go through an in-memory pipe but are real MAVLink both ways: the
world's autopilot and detector encode, the companion's codec decodes, and
back. The companion's clock is the sim's, shifted to a fixed UNIX epoch and
cut to whole microseconds like a .tlog, so a recorded lockstep flight replays
bit for bit (companion.replay).

    result = fly(load_scenario(path), flavor="px4")
    result.report["disturbances"], result.mission_complete

`python -m companion.app.lockstep` is what `companion demo --lockstep` runs: the
companion package never imports sim, so the one-process demo lives here.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Callable

from companion.core.config import CompanionConfig
from companion.configfiles.reader import load_species
from companion.mavlink.bridge import CompanionBridge
from companion.core.node import Node, Phase
from companion.mavlink.recorder import TlogRecorder
from sim.world import World

log = logging.getLogger(__name__)

EPOCH_S = 1_800_000_000.0     # the companion's clock = EPOCH_S + sim time
COMPANION_TICK_S = 0.02       # the companion loop runs at 50 Hz of sim time


@dataclass
class LockstepResult:
    world: World
    node: Node
    sim_time_s: float
    wall_time_s: float
    report: dict = field(default_factory=dict)

    @property
    def mission_complete(self) -> bool:
        return bool(self.report.get("mission_complete"))


def companion_config(scenario, base: CompanionConfig | None = None, *, classic: bool = False) -> CompanionConfig:
    """The companion config for a scenario: `base` (defaults) with the
    scenario's mission, and n = 0 planning when `classic`."""
    config = base or CompanionConfig()
    if scenario.mission is not None:
        config = dataclasses.replace(config, mission=scenario.mission)
    if classic:
        config = dataclasses.replace(config, planner=dataclasses.replace(config.planner, classic=True))
    return config


def companion_time(sim_time_s: float) -> float:
    return round((EPOCH_S + sim_time_s) * 1e6) / 1e6


def fly(scenario, flavor: str | None = None, config: CompanionConfig | None = None, *,
        classic: bool = False, time_limit_s: float | None = None, record_to=None,
        world_hook: Callable[[World, Node], None] | None = None,
        drop_telemetry: Callable[[float], bool] | None = None,
        param_overrides: dict[str, float] | None = None,
        progress: Callable[[World, Node], None] | None = None) -> LockstepResult:
    """Fly `scenario` with the companion until its mission is over (DONE and
    landed or holding, or STOPPED) or the time limit. `world_hook(world,
    node)` runs every companion tick (tests use it to cut telemetry, switch
    modes, ...). `record_to` is a .tlog path for every packet in and out."""
    species = load_species(config.species_file if config else None)
    world = World.from_scenario(scenario, flavor, species_table=species, epoch_s=EPOCH_S,
                                param_overrides=param_overrides)
    world.add_endpoint("companion")
    node = Node(companion_config(scenario, config, classic=classic), species)
    recorder = TlogRecorder(record_to) if record_to is not None else None
    sink = (lambda t, raw, _out: recorder.record(t, raw)) if recorder else None
    bridge = CompanionBridge(node, on_packet=sink)
    limit = time_limit_s or getattr(scenario, "time_limit_s", None) or 900.0
    steps_per_tick = max(1, round(COMPANION_TICK_S / world.dt))
    started = time.perf_counter()
    settle_until = math.inf
    try:
        while world.now < limit:
            for _ in range(steps_per_tick):
                world.step()
            now = companion_time(world.now)
            inbound = world.drain("companion")
            if drop_telemetry is None or not drop_telemetry(world.now):
                bridge.receive(inbound, now)
            if world_hook is not None:
                world_hook(world, node)
            for raw in bridge.tick(now):
                world.feed(raw, "companion")
            if progress is not None:
                progress(world, node)
            if node.phase in (Phase.DONE, Phase.STOPPED) and settle_until == math.inf:
                settle_until = world.now + 60.0      # let a landing finish, then stop
            if world.now >= settle_until or (settle_until < math.inf and _settled(world)):
                break
            # `hold` keeps station (and keeps escaping animals) until the time limit.
    finally:
        if recorder is not None:
            recorder.close()
    result = LockstepResult(world, node, world.now, time.perf_counter() - started)
    result.report = flight_report(world, node)
    return result


def _settled(world: World) -> bool:
    """Landed and disarmed, or holding in the air."""
    logic = world.autopilot.logic
    return (not logic.armed) or world.state.on_ground


def flight_report(world: World, node: Node) -> dict:
    """The SITL's ground-truth report plus what the companion knows."""
    report = world.report_dict()
    report["mission_complete"] = node.mission is not None and node.mission.done
    report["companion"] = {
        "phase": node.phase.value,
        "waypoints_reached": node.mission.index if node.mission else 0,
        "waypoints_total": len(node.mission.goals) if node.mission else 0,
        "plans": node.navigator.plans_made,
        "counters": dict(node.counters),
        "track_rejections": node.tracks.rejections,
        "events": [{"time_s": round(t - EPOCH_S, 3), "text": text} for t, text in node.events],
    }
    return report
