"""What the vehicle does once the companion is gone, in lockstep.

    outcome = stop_and_fly_on(load_scenario(path), "ardupilot", config, stop_at_s=120.0, how="term")
    outcome.disturbances, outcome.descents_in_ring, outcome.mode

The companion flies `scenario` until `stop_at_s` of sim time, then stops
as `how` says: `term` is a clean stop (SIGTERM, SIGINT, the end of a `hold`
mission, a fatal error: the daemon's shutdown, which hands the vehicle over
per companion.core.safety.HAND_OVERS); `kill` is SIGKILL, the companion
simply falls silent. A `term` waits (Driver.finish, at most HAND_BACK_S) for
the companion's guard to put back the parameters, fence and rally points it
changed, as the daemon does. The world then flies on alone for `fly_on_s` (the
animals keep walking, the autopilot's own modes and failsafes act) and the
outcome says what came of it, by ground truth: disturbances and descents
inside a caution ring after the stop, and where and how the vehicle ended.
`restart_companion` then starts a new companion on the vehicle as it is.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from companion.app.lockstep import COMPANION_TICK_S, companion_time, fly, world_pipe
from companion.core.config import CompanionConfig
from companion.core.node import Node
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.driver import HAND_BACK_S, Driver, Port
from sim.judge import SINK_RATE_LIMIT_M_S
from sim.world import World

HOW = ("term", "kill")


@dataclass(frozen=True)
class HandoverOutcome:
    how: str
    stop_at_s: float
    phase_at_stop: str
    disturbances: int              # counted by the judge after the stop
    descents_in_ring: float        # seconds sinking faster than the judge's limit inside a caution ring
    mode: str                      # the autopilot's mode at the end
    armed: bool
    airborne: bool
    in_caution_ring: bool          # at the end, horizontally inside any animal's caution ring
    altitude_change_m: float       # at the end, against the stop (negative: lower)
    world: World = field(repr=False, compare=False)    # as the flight left it (restart_companion)

    @property
    def safe(self) -> bool:
        """Nothing disturbed, no descent inside a ring, and the vehicle ends
        holding in the air, or down outside every ring."""
        ended_well = self.airborne or not self.in_caution_ring
        return self.disturbances == 0 and self.descents_in_ring == 0 and ended_well


def stop_and_fly_on(scenario, flavor: str, config: CompanionConfig | None = None, *, stop_at_s: float,
                    how: str, fly_on_s: float = 300.0, after_stop: Callable[[World], None] | None = None,
                    **fly_options) -> HandoverOutcome:
    """`after_stop(world)` runs every physics step once the companion is gone (a test's
    pilot or GCS); `fly_options` go to companion.app.lockstep.fly (param_overrides, world_hook, ...)."""
    if how not in HOW:
        raise ValueError(f"how must be one of {HOW}, got {how!r}")
    result = fly(scenario, flavor, config, time_limit_s=stop_at_s, **fly_options)
    world, driver = result.world, result.driver
    phase = result.node.phase.value
    if how == "term" and driver is not None:
        driver.shutdown(companion_time(world.now))     # what the daemon sends on its way out
        tick_s = max(1, round(COMPANION_TICK_S / world.dt)) * world.dt
        driver.finish(lambda: companion_time(world.now), wait_s=tick_s, timeout_s=HAND_BACK_S)   # as the daemon
    before = len(world.judge.disturbances())
    down_at_stop = world.state.down_m
    caution_m = world.judge.caution_radii_m
    sinking_s = 0.0
    end = world.now + fly_on_s
    while world.now < end - 1e-9:
        world.step()
        world.drain()                                  # nobody listens any more
        if after_stop is not None:
            after_stop(world)
        state = world.state
        if state.v_down_m_s > SINK_RATE_LIMIT_M_S and _in_ring(world, caution_m):
            sinking_s += world.dt
    logic = world.autopilot.logic
    return HandoverOutcome(how, stop_at_s, phase, len(world.judge.disturbances()) - before,
                           round(sinking_s, 3), logic.mode.value, logic.armed, not world.state.on_ground,
                           _in_ring(world, caution_m), round(down_at_stop - world.state.down_m, 2), world)


def _in_ring(world: World, caution_m: np.ndarray) -> bool:
    if not len(caution_m):
        return False
    animals = world.animals.positions()
    state = world.state
    return bool(np.any(np.hypot(animals[:, 0] - state.north_m, animals[:, 1] - state.east_m) < caution_m))


def describe(outcome: HandoverOutcome) -> str:
    where = "inside a caution ring" if outcome.in_caution_ring else "outside every ring"
    held = "airborne" if outcome.airborne else "down"
    return (f"{outcome.how} at {outcome.stop_at_s:.0f} s ({outcome.phase_at_stop}): {outcome.disturbances} "
            f"disturbed, {outcome.descents_in_ring:.1f} s descending in a ring, ends {outcome.mode}, "
            f"{'armed' if outcome.armed else 'disarmed'}, {held}, {where}")


@dataclass(frozen=True)
class Restart:
    phase: str                     # the new companion's phase at the end
    said: tuple[str, ...]          # its operator texts
    modes: tuple[str, ...]         # the autopilot modes seen while it ran, in order
    disturbances: int              # counted by the judge after the restart
    airborne: bool


def restart_companion(world: World, config: CompanionConfig, species, *, run_s: float) -> Restart:
    """A new companion process on a vehicle already flying (`world`, left as
    a stop left it): a new node and loop, flown for `run_s` of sim time."""
    node = Node(config, species)
    bridge = CompanionBridge(node)
    driver = Driver(bridge, [Port("autopilot", world_pipe(world), bridge.codec.decode_packets)])
    before, end = len(world.judge.disturbances()), world.now + run_s
    modes: list[str] = []

    def note_mode(_now: float) -> None:
        mode = world.autopilot.logic.mode.value
        if not modes or modes[-1] != mode:
            modes.append(mode)

    world.drain()                                   # what nobody read while no companion ran
    tick_s = max(1, round(COMPANION_TICK_S / world.dt)) * world.dt
    driver.run(lambda: companion_time(world.now), wait_s=tick_s, done=lambda: world.now >= end,
               wait_first=True, after_pass=note_mode)
    return Restart(node.phase.value, tuple(e.text for e in node.events if not e.autopilot), tuple(modes),
                   len(world.judge.disturbances()) - before, not world.state.on_ground)
