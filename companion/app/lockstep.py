"""The SITL world and the companion in one process, stepped together.

Bytes go through an in-memory pipe (companion.mavlink.transport.MemoryPipe)
but are real MAVLink both ways: the world's autopilot and detector encode,
the companion's codec decodes, and back. The companion runs the daemon's own
loop (companion.mavlink.driver); waiting on the pipe steps the World by one
companion tick of sim time. The companion's clock is the sim's, shifted to a
fixed UNIX epoch and cut to whole microseconds like a .tlog, so a recorded
lockstep flight replays bit for bit (companion.replay).

`fly(..., direct=True)` skips the byte round-trip inbound where the bytes
are not under test (sweeps): the World hands over each message's packed
payload and the node gets the message a decoder would build from it
(DirectPipe), so setpoints and report are the same (tests/app/test_lockstep.py,
tools/bench_lockstep.py --direct); nothing is recorded.

    result = fly(load_scenario(path), flavor="px4")
    result.report["disturbances"], result.mission_complete

`companion demo --lockstep` flies this way (companion.app.lockstep_demo).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig
from companion.core.node import Node, Phase
from companion.core.species import SpeciesTable
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec, Packet
from companion.mavlink.driver import Driver, Port
from companion.mavlink.inbound import translated_message_ids
from companion.mavlink.recorder import TlogRecorder
from companion.mavlink.transport import MemoryPipe
from companion.mavlink.unpack import message_from_payload
from companion.reports.incidents import event_record, incidents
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
    interrupted: bool = False      # Ctrl-C ended the flight early (fly(interruptible=True))
    driver: Driver | None = None   # the companion's loop, as it stopped: driver.shutdown(now) hands over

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
        drop_commands: Callable[[float], bool] | None = None,
        param_overrides: dict[str, float] | None = None,
        progress: Callable[[World, Node], None] | None = None,
        timing_clock: Callable[[], float] | None = None,
        species: SpeciesTable | None = None, hold_after_complete_s: float | None = None,
        interruptible: bool = False, direct: bool = False) -> LockstepResult:
    """Fly `scenario` with the companion until its mission is over (DONE and
    landed or holding, or STOPPED) or the time limit. `world_hook(world,
    node)` runs every companion tick, between receiving and ticking (tests
    use it to cut telemetry, switch modes, ...); `progress(world, node)`
    after it. `record_to` is a .tlog path for every packet in and out.
    `drop_telemetry(sim_time_s)` true: what the World sent is lost on the
    way; `drop_commands(sim_time_s)` true: what the companion sent is. `timing_clock` times every plan (Plan.timings_ms). `species`: the
    table the caller already loaded with `config` (else read from its species_file).
    `hold_after_complete_s`: a `hold` final action keeps station this long
    after the survey, not until the time limit (sweeps: the flight's record
    is about the survey, and hours of station keeping would dilute its rates).
    `interruptible`: Ctrl-C (KeyboardInterrupt, from a hook or the user) ends
    the flight where it is, with the .tlog closed and the partial report
    (`"interrupted": true`) returned; otherwise it propagates (sweeps: an
    interrupted flight is not a flight to record). `direct`: the World's
    messages reach the node without the MAVLink byte round-trip (DirectPipe;
    the same setpoints and report, several times less decoding; no
    `record_to`, since no bytes come in to record)."""
    if direct and record_to is not None:
        raise ValueError("fly(direct=True) has no bytes to record: record_to needs the byte pipe")
    if species is None:
        species = load_species(config.species_file if config else None)
    world = World.from_scenario(scenario, flavor, species_table=species, epoch_s=EPOCH_S,
                                param_overrides=param_overrides)
    world.add_endpoint("companion", direct=translated_message_ids() if direct else None)
    node = Node(companion_config(scenario, config, classic=classic), species, timing_clock)
    recorder = TlogRecorder(record_to) if record_to is not None else None
    bridge = CompanionBridge(node)
    pipe: MemoryPipe
    if direct:
        direct_pipe = DirectPipe(world, bridge.codec, drop_telemetry, drop_commands=drop_commands)
        pipe, decode = direct_pipe, direct_pipe.decode
    else:
        pipe = world_pipe(world, drop_telemetry, drop_commands=drop_commands)
        decode = bridge.codec.decode_packets
    driver = Driver(bridge, [Port("autopilot", pipe, decode)],
                    record=(lambda t, raw, _out: recorder.record(t, raw)) if recorder else None,
                    before_tick=(lambda _now: world_hook(world, node)) if world_hook else None)
    limit = time_limit_s or getattr(scenario, "time_limit_s", None) or 900.0
    settle_until = math.inf

    def done() -> bool:
        nonlocal settle_until
        if node.phase in (Phase.DONE, Phase.STOPPED) and settle_until == math.inf:
            settle_until = world.now + 60.0      # let a landing finish, then stop
        if node.phase is Phase.HOLDING and hold_after_complete_s is not None and settle_until == math.inf:
            settle_until = world.now + hold_after_complete_s
        # `hold` keeps station (and keeps escaping animals) until the time limit.
        return (world.now >= settle_until or (settle_until < math.inf and _settled(world))
                or world.now >= limit)

    tick_s = max(1, round(COMPANION_TICK_S / world.dt)) * world.dt     # whole physics steps
    started = time.perf_counter()
    interrupted = False
    try:
        if world.now < limit:
            driver.run(lambda: companion_time(world.now), wait_s=tick_s, done=done, wait_first=True,
                       after_pass=(lambda _now: progress(world, node)) if progress else None)
    except KeyboardInterrupt:
        if not interruptible:
            raise
        interrupted = True
        log.warning("interrupted (Ctrl-C) at sim %.1f s: the flight ends here", world.now)
    finally:
        if recorder is not None:
            recorder.close()
    result = LockstepResult(world, node, world.now, time.perf_counter() - started, interrupted=interrupted,
                            driver=driver)
    result.report = flight_report(world, node, interrupted=interrupted)
    return result


def world_pipe(world: World, drop_telemetry: Callable[[float], bool] | None = None,
               endpoint: str = "companion", *, drop_commands: Callable[[float], bool] | None = None) -> MemoryPipe:
    """The companion's end of a byte pipe to `world`'s `endpoint`: what it
    sends the World handles at once (unless `drop_commands(sim time)`);
    waiting on it steps the World by the wait (whole physics steps), then
    takes what the World sent meanwhile (unless `drop_telemetry(sim time)`)."""
    def advance(timeout_s: float) -> None:
        for _ in range(max(1, round(timeout_s / world.dt))):
            world.step()
        inbound = world.drain(endpoint)
        if drop_telemetry is None or not drop_telemetry(world.now):
            pipe.put(inbound)

    def send(raw: bytes) -> None:
        if drop_commands is None or not drop_commands(world.now):
            world.feed(raw, endpoint)

    pipe = MemoryPipe(f"sim world ({endpoint})", on_send=send, on_wait=advance)
    return pipe


class DirectPipe(MemoryPipe):
    """A world_pipe whose inbound side carries no bytes: the World hands over
    each message's payload as packed for the wire (sim.world's direct
    endpoints), and `decode` builds the message a receiver would decode from
    it (companion.mavlink.unpack: the same fields, the same float32
    rounding), skipping framing, CRCs and header parsing. Only the messages
    the companion translates come (companion.mavlink.inbound). What the
    companion sends still goes to the World as bytes."""

    def __init__(self, world: World, codec: Codec, drop_telemetry: Callable[[float], bool] | None = None,
                 endpoint: str = "companion", *, drop_commands: Callable[[float], bool] | None = None) -> None:
        def advance(timeout_s: float) -> None:
            for _ in range(max(1, round(timeout_s / world.dt))):
                world.step()
            inbound = world.drain_direct(endpoint)
            if inbound and (drop_telemetry is None or not drop_telemetry(world.now)):
                self._batches.append(inbound)

        def send(raw: bytes) -> None:
            if drop_commands is None or not drop_commands(world.now):
                world.feed(raw, endpoint)

        super().__init__(f"sim world ({endpoint}, direct)", on_send=send, on_wait=advance)
        self._batches: list[list] = []
        self._system_id = world.system_id
        self._codec = codec

    def receive(self) -> list:          # batches of the World's direct items, not bytes
        batches, self._batches = self._batches, []
        return batches

    def decode(self, batch: list) -> list[Packet]:
        out: list[Packet] = []
        system_id = self._system_id
        for item in batch:
            if type(item) is tuple:
                comp, msg_id, payload = item
                out.append(Packet(b"", message_from_payload(msg_id, payload, system_id, comp)))
            else:
                out.extend(self._codec.decode_packets(item))
        return out


def _settled(world: World) -> bool:
    """Disarmed: landed (the report's landing needs the disarm after the
    touchdown), or never armed."""
    return not world.autopilot.logic.armed


def flight_report(world: World, node: Node, *, interrupted: bool = False) -> dict:
    """The SITL's ground-truth report plus what the companion knows, and
    every failsafe, hold and stop with when, where and why (`incidents`,
    companion.reports.incidents); `interrupted`: Ctrl-C ended the flight early."""
    report = world.report_dict()
    report["mission_complete"] = node.mission is not None and node.mission.done
    report["interrupted"] = interrupted
    report["companion"] = {
        "phase": node.phase.value,
        "waypoints_reached": node.mission.index if node.mission else 0,
        "waypoints_total": len(node.mission.goals) if node.mission else 0,
        "plans": node.navigator.plans_made,
        "decision_changes": node.navigator.decision_changes,
        "counters": dict(node.counters),
        "guard": {"state": node.guard.state, "counters": dict(node.guard.counters)},   # core.guard
        "track_rejections": node.tracks.rejections,
        "events": [event_record(e, EPOCH_S, EPOCH_S) for e in node.events],
        "keepout_emergencies": [[round(a - EPOCH_S, 3), round(b - EPOCH_S, 3)]
                                for a, b in node.navigator.emergency.episodes],
    }
    report["incidents"] = incidents(report["events"]["failsafes"], report["companion"]["events"])
    return report
