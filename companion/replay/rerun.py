"""The companion's pure core re-run over flight logs (issue 5 items 1 and 2).

`companion replay` (companion.cli.replay) calls the two functions here.

replay_own(log_path, config, progress) -> CoreReplay
    Our own .tlog (written by `companion run`, `companion demo`, or
    companion.app.lockstep's `fly(record_to=...)`) re-run through a fresh
    `CompanionBridge(Node(config, species))` by the same driver loop that
    flew it (companion.mavlink.driver), fed by companion.replay.feeder: every
    recorded INBOUND packet (any source component other than ours,
    `config.link.component_id`) reaches `bridge.receive_message(msg, t)` at
    its recorded time, and `bridge.tick(t)` is called once for every run of
    consecutive OUTBOUND records (our component) with the same timestamp.
    That is exactly the order the loop records in: each pass hands the
    packets received to the node first, then ticks it at the same `now` and
    records what the tick sent. A tick that sends nothing
    leaves no record; by the node's design it changes no state either, so
    skipping it changes nothing (one corner is not covered: a mission tick
    that is blind before any setpoint was ever sent expires tracks and sends
    nothing; see Node._navigate). The tlog does not say on which link a
    packet came; every inbound one is fed as the autopilot link's, which
    differs from the daemon only for non-ANIMAL_TRACK messages from a
    detector link, and the node ignores those from any source but its
    autopilot anyway. Time is the record's whole-microsecond
    stamp / 1e6, which is bit for bit the `now` the node saw (the daemon's
    AnchoredClock and the lockstep clock are both quantised to microseconds).
    The final tick of a daemon run is its shutdown (a STATUSTEXT "Companion
    shutting down..."); for that group `node.shutdown(t)` is called instead.

    The regenerated SET_POSITION_TARGET_LOCAL_NED, COMMAND_LONG, STATUSTEXT
    and HEARTBEAT messages are encoded and decoded again (so float32
    rounding is the wire's) and compared field for field with the recorded
    ones, tick by tick, in order within each message type. `identical` is
    True when every setpoint matches; `details["all_outbound_identical"]`
    covers the other types too.

    The config. The tlog stays a standard tlog: nothing about the config
    is recorded in it. The caller passes the config the flight was flown
    with: `companion replay LOG --config C.yaml` with the same file given
    to `companion run --config C.yaml`. A lockstep flight
    (companion.app.lockstep.fly) flies `companion.app.lockstep.companion_config(scenario,
    base)`: the base config with the scenario's mission; pass that same
    CompanionConfig. `companion demo` flies configs/default.yaml as the
    base, which carries the default scenario's mission, so `companion
    replay DEMO.tlog --config configs/default.yaml` regenerates a default
    demo exactly. `config=None` means `CompanionConfig()`, whose empty
    mission differs from any real flight's (and whose tracks section
    differs from configs/default.yaml's).

    Identical needs the same companion code too: a newer version replays
    an old log as what the new code would have commanded (a changed
    guidance rule shows up as differences from where it first applies).

    With a DIFFERENT config (another footprint, classic n = 0, another
    radius) the same inbound stream shows what that config would have
    commanded; `details["divergence"]` says where and how much the two
    differ. This is open loop: the telemetry is the recorded flight's, which
    followed the recorded setpoints, not the regenerated ones; and the node
    is ticked only at the recorded ticks' times.

    Species: `species=` if given, else `config.species_file` (None = the
    repository's configs/species.yaml; absolute once
    companion.configfiles.loader has read the config). Times in `differences`
    and `details` are seconds since the log's first record.

commands_along(trajectory, animals, species, config) -> CommandTrace
    Anybody's flown trajectory with an overlay of animals: what the
    companion would have commanded. The overlay's animals are stepped along
    the log's time (companion.animals.field.AnimalField, told where the drone is,
    as companion.replay.exposure does) and reported as perfect tracks; the goal is
    the flown position `lookahead_s` later along the flown track; the
    companion's `Navigator` plans and guides from the vehicle. Two vehicle
    models (`vehicle=`):

    * "companion" (default): the vehicle flies the companion's own commands
      (ideal tracking of its velocity feed-forward, integrated every
      `substep_s`), chasing the flown track's position `lookahead_s` ahead.
      This is the path the companion would have flown instead: where the
      flown track went through a keep-out, these positions go around it.
    * "flown": the vehicle is put at the flown position at every step and
      the setpoint's position is returned. Guidance places the position
      setpoint only `lead_time_s` (0.1 s) ahead of the vehicle and carries
      the motion in the velocity feed-forward, so these positions hug the
      flown track; useful to see the commanded velocity's intent only.

    Steps are decimated to `step_s` (0.5 s, i.e. 2 Hz of log time; every
    step replans), said so in the trace's `note`.

Pure apart from reading the log file: no clock, no sockets.
"""

from __future__ import annotations

import contextlib
import logging
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from companion.animals.specs import AnimalSpec
from companion.animals.field import AnimalField
from companion.core.config import CompanionConfig
from companion.core.errors import InvalidInput, LogError
from companion.core.guidance import VehicleState
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec
from companion.core.state import NedState
from companion.replay.feeder import LogFeeder
from companion.mavlink.driver import Driver, PassKind, Port
from companion.core.messages import AnimalObservation
from companion.core.mission import Goal
from companion.core.navigator import Navigator
from companion.core.node import Node
from companion.replay.results import CommandTrace, CoreReplay
from companion.core.species import SpeciesTable
from companion.mavlink.tlog import read_tlog
from companion.core.tracks import TrackTable
from companion.logs.trajectory import Trajectory

log = logging.getLogger(__name__)

SETPOINT = "SET_POSITION_TARGET_LOCAL_NED"
COMPARED = (SETPOINT, "COMMAND_LONG", "STATUSTEXT", "HEARTBEAT")
SHUTDOWN_TEXT = "Companion shutting down"      # companion.core.node.Node.shutdown's STATUSTEXT
MAX_DIFFERENCES = 10
DIVERGED_M = 0.01          # a setpoint pair this far apart horizontally counts as diverged
SPAN_GAP_S = 1.0           # diverged ticks closer than this belong to one span
MAX_SPANS = 20

_SHORT = {SETPOINT: "setpoint", "COMMAND_LONG": "command", "STATUSTEXT": "text", "HEARTBEAT": "heartbeat"}


# ---- our own tlog through the core ----------------------------------------------

@dataclass
class _Out:
    """One outbound message, recorded or regenerated."""
    tick: int                 # index of the tick (the outbound group) it belongs to
    time_s: float             # UNIX seconds, the node's `now`
    kind: str
    msg: Any
    raw: bytes


@dataclass
class _Comparison:
    counts: dict = field(default_factory=dict)     # kind -> {recorded, regenerated, mismatched}
    differences: list = field(default_factory=list)
    first_divergence_s: float | None = None
    byte_identical: int = 0
    pairs: list = field(default_factory=list)      # (time_s, recorded, regenerated) setpoint pairs
    missing: list = field(default_factory=list)    # (time_s, side missing it) unpaired setpoints
    same_setpoints: int = 0                        # pairs in byte-identical ticks (not in `pairs`)


def _species_for(config: CompanionConfig, species: SpeciesTable | None) -> SpeciesTable:
    if species is not None:
        return species
    from companion.configfiles.reader import load_species      # reading a file: the shell's job
    return load_species(config.species_file)


@contextlib.contextmanager
def _core_quiet():
    """The replayed node says again what the flight said (safety warnings,
    STATUSTEXTs): those are in the log already and in the comparison, not
    news for whoever runs the replay. Errors still show."""
    loggers = [logging.getLogger(name) for name in ("companion.core.node", "companion.core.navigator",
                                                     "companion.core.planner", "companion.core.tracks")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(max(lg.getEffectiveLevel(), logging.ERROR))
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def replay_own(log_path, config: CompanionConfig | None = None,
               progress: Callable[[float], None] | None = None, *,
               species: SpeciesTable | None = None) -> CoreReplay:
    """Re-run our own tlog through a fresh node; compare what it sends with
    what was recorded. See the module docstring."""
    config = config or CompanionConfig()
    reader = read_tlog(log_path)
    records = list(reader.records())
    stats = reader.stats
    run = _OwnReplay(config, _species_for(config, species), records)
    if progress is not None:
        progress(0.0)
    try:
        with _core_quiet():
            run.run(progress, len(records))
    except Exception as exc:        # the core itself failed: that is the finding, not a replay crash
        log.exception("the companion core raised during the replay")
        run.core_error = f"t={run.time_s - (stats.first_time_s or 0.0):.2f} s: the companion core raised " \
                         f"{type(exc).__name__}: {exc} (replay stopped there)"
    if progress is not None:
        progress(1.0)
    if run.ticks == 0 and run.core_error is None:
        raise LogError(str(log_path), f"no packet from component {config.link.component_id} "
                       f"(config link.component_id): not a recording of our companion")

    log_start_s = stats.first_time_s if stats.first_time_s is not None else 0.0
    cmp = _compare(run.recorded, run.regenerated, log_start_s)
    for kind, n in run.same.items():
        counts = cmp.counts.setdefault(kind, {"recorded": 0, "regenerated": 0, "mismatched": 0})
        counts["recorded"] += n
        counts["regenerated"] += n
        cmp.byte_identical += n
    cmp.same_setpoints = run.same.get(SETPOINT, 0)
    if run.core_error is not None:
        cmp.differences.insert(0, run.core_error)
    setpoints = cmp.counts[SETPOINT]
    identical = (run.core_error is None and setpoints["mismatched"] == 0
                 and setpoints["recorded"] == setpoints["regenerated"])
    all_identical = identical and all(c["mismatched"] == 0 and c["recorded"] == c["regenerated"]
                                      for c in cmp.counts.values())
    node = run.bridge.node
    details: dict[str, Any] = {
        "log": str(log_path),
        "log_start_unix_s": log_start_s,
        "log_duration_s": stats.duration_s,
        "records": len(records),
        "inbound_messages": run.feeder.inbound,
        "unknown_packets": run.feeder.unknown,
        "outbound_ticks": run.ticks,
        "counts": cmp.counts,
        "all_outbound_identical": all_identical,
        "byte_identical_packets": cmp.byte_identical,
        "first_divergence_s": cmp.first_divergence_s,
        "core_error": run.core_error,
        "truncated": stats.truncated,
        "corrupt_chunks": stats.corrupt_chunks + stats.bad_crc,
        "last_tick_cut": run.cut_extra,
        "companion_component_id": config.link.component_id,
        "final_phase": node.phase.value,
        "plans_made": node.navigator.plans_made,
        "divergence": _divergence(cmp, log_start_s),
        "open_loop": ("the telemetry is the recorded flight's; with another config the regenerated "
                      "setpoints are what it would have commanded from the same states"),
    }
    if stats.truncated:
        details["note"] = f"the log is truncated: replayed up to the cut at {stats.duration_s:.2f} s"
    return CoreReplay(recorded_setpoints=setpoints["recorded"], regenerated_setpoints=setpoints["regenerated"],
                      identical=identical, differences=tuple(cmp.differences[:MAX_DIFFERENCES]),
                      details=details)


class _OwnReplay:
    """The driver loop over the log (companion.replay.feeder): each recorded
    pass's inbound packets into a fresh node, then its tick (or its
    shutdown) at the same time; what that sent is compared with what the
    flight recorded."""

    def __init__(self, config: CompanionConfig, species: SpeciesTable, records) -> None:
        self.bridge = CompanionBridge(Node(config, species))
        self.feeder = LogFeeder(records, config.link.component_id)
        self.driver = Driver(self.bridge, [Port("autopilot", self.feeder, self.feeder.decoded)])
        self.decoder = Codec(255, 0)
        self.recorded: list[_Out] = []          # ticks that differ in any byte, to compare
        self.regenerated: list[_Out] = []
        self.same: dict[str, int] = {}          # kind -> packets of byte-identical ticks
        self.ticks = self.cut_extra = 0
        self.core_error: str | None = None

    @property
    def time_s(self) -> float:
        """The log time reached (of the current pass)."""
        current = self.feeder.current
        return current.time_s if current is not None else 0.0

    def run(self, progress: Callable[[float], None] | None, records: int) -> None:
        report_every = max(1, records // 100)
        reported = [0]

        def after_pass(now: float) -> None:
            self.compare(now)
            if progress is not None and self.feeder.records_reached >= reported[0] + report_every:
                reported[0] = self.feeder.records_reached
                progress(reported[0] / records)

        feeder = self.feeder
        self.driver.run(feeder.now, wait_s=0.0, done=lambda: False, running=feeder.has_pass,
                        pass_kind=self.kind, after_pass=after_pass, wait_first=True)

    def kind(self) -> PassKind:
        """A tick sent this pass's records, or Node.shutdown did; or nothing was sent."""
        group = self.feeder.current.outbound
        if not group:
            return PassKind.RECEIVE
        if any(r.message.get_type() == "STATUSTEXT" and _text(r.message).startswith(SHUTDOWN_TEXT) for r in group):
            return PassKind.SHUTDOWN
        return PassKind.TICK

    def compare(self, t: float) -> None:
        """What this pass's regenerated tick sent against what was recorded."""
        raws = self.feeder.take_sent()
        group = [_Out(self.ticks, t, r.message.get_type(), r.message, r.raw) for r in self.feeder.current.outbound]
        if not group:
            return
        if self.feeder.is_last and len(raws) > len(group):
            # The log ends inside this tick (a crash or a cut file): compare
            # only what made it to disk.
            self.cut_extra = len(raws) - len(group)
            raws = raws[:len(group)]
        self.ticks += 1
        if raws == [o.raw for o in group]:
            # Byte for byte the same packets (sequence numbers too): every
            # field matches; skip decoding them again (the common case).
            for o in group:
                self.same[o.kind] = self.same.get(o.kind, 0) + 1
            return
        self.regenerated.extend(_decoded(self.decoder, raw, self.ticks - 1, t) for raw in raws)
        self.recorded.extend(group)


def _text(msg) -> str:
    text = msg.text
    return text.decode("utf-8", "replace") if isinstance(text, bytes) else str(text)


def _decoded(decoder: Codec, raw: bytes, tick: int, t: float) -> _Out:
    packet = decoder.decode_frame(raw)
    if packet is None or packet.message is None:     # our own encoder's output always decodes
        raise InvalidInput("regenerated packet", raw.hex(), "does not decode")
    return _Out(tick, t, packet.message.get_type(), packet.message, raw)


def _fields(msg) -> dict:
    return {name: getattr(msg, name) for name in msg.get_fieldnames()}


def _same(a, b) -> bool:
    """Field equality where NaN equals NaN (COMMAND_LONG's "unchanged" params)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _differ(a, b) -> bool:
    fa, fb = _fields(a), _fields(b)
    return any(not _same(fa[k], fb[k]) for k in fa)


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.2f}"
    if isinstance(value, (bytes, str)):
        text = value.decode("utf-8", "replace") if isinstance(value, bytes) else value
        return repr(text.rstrip("\x00"))
    return str(value)


def _summary(kind: str, msg) -> str:
    if kind == SETPOINT:
        return f"x {msg.x:.2f} y {msg.y:.2f} z {msg.z:.2f}"
    if kind == "STATUSTEXT":
        return _fmt(msg.text)
    if kind == "COMMAND_LONG":
        return str(msg.command)
    return kind


def _compare(recorded: list[_Out], regenerated: list[_Out], log_start_s: float) -> _Comparison:
    """Tick by tick, per message type in order: field-for-field pairs."""
    cmp = _Comparison()
    for kind in COMPARED:
        cmp.counts[kind] = {"recorded": 0, "regenerated": 0, "mismatched": 0}
    by_tick: dict[int, tuple[list, list]] = {}
    for o in recorded:
        by_tick.setdefault(o.tick, ([], []))[0].append(o)
    for o in regenerated:
        by_tick.setdefault(o.tick, ([], []))[1].append(o)
    for tick in sorted(by_tick):
        rec, reg = by_tick[tick]
        kinds = sorted({o.kind for o in rec + reg}, key=lambda k: (k not in COMPARED, k))
        for kind in kinds:
            a = [o for o in rec if o.kind == kind]
            b = [o for o in reg if o.kind == kind]
            counts = cmp.counts.setdefault(kind, {"recorded": 0, "regenerated": 0, "mismatched": 0})
            counts["recorded"] += len(a)
            counts["regenerated"] += len(b)
            for i in range(max(len(a), len(b))):
                x = a[i] if i < len(a) else None
                y = b[i] if i < len(b) else None
                t = (x or y).time_s
                when = f"t={t - log_start_s:.2f} s"
                if x is not None and y is not None:
                    if x.raw == y.raw:
                        cmp.byte_identical += 1
                    fy = _fields(y.msg)
                    changed = [(name, va, fy[name]) for name, va in _fields(x.msg).items()
                               if not _same(va, fy[name])]
                    if kind == SETPOINT:
                        cmp.pairs.append((t, x.msg, y.msg))
                    if not changed:
                        continue
                    text = ", ".join(f"{n} {_fmt(va)} -> {_fmt(vb)}" for n, va, vb in changed[:4])
                    diff = f"{when}: {_SHORT.get(kind, kind)} {text}"
                else:
                    side = "recorded but not regenerated" if y is None else "regenerated but not recorded"
                    diff = f"{when}: {_SHORT.get(kind, kind)} {_summary(kind, (x or y).msg)} {side}"
                    if kind == SETPOINT:
                        cmp.missing.append((t, "regenerated" if y is None else "recorded"))
                counts["mismatched"] += 1
                if cmp.first_divergence_s is None:
                    cmp.first_divergence_s = round(t - log_start_s, 6)   # whole microseconds
                if len(cmp.differences) < MAX_DIFFERENCES:
                    cmp.differences.append(diff)
    return cmp


def _divergence(cmp: _Comparison, log_start_s: float) -> dict:
    """Where and how much the regenerated setpoints differ from the recorded."""
    paired = len(cmp.pairs) + cmp.same_setpoints
    out: dict[str, Any] = {"paired_setpoints": paired, "unpaired_setpoints": len(cmp.missing),
                           "differing_setpoints": 0, "max_horizontal_m": 0.0, "mean_horizontal_m": 0.0,
                           "max_vertical_m": 0.0, "max_velocity_difference_m_s": 0.0,
                           "max_heading_difference_deg": 0.0, "spans": [], "span_count": 0,
                           "diverged_time_s": 0.0}
    unpaired = [round(m[0] - log_start_s, 6) for m in cmp.missing]
    if not cmp.pairs:
        out.update(_spans(sorted(unpaired), {}))
        return out
    t = np.round(np.array([p[0] for p in cmp.pairs]) - log_start_s, 6)     # log time, whole microseconds
    rec = np.array([(p[1].x, p[1].y, p[1].z) for p in cmp.pairs], dtype=float)
    reg = np.array([(p[2].x, p[2].y, p[2].z) for p in cmp.pairs], dtype=float)
    horizontal = np.hypot(*(reg[:, :2] - rec[:, :2]).T)
    vertical = np.abs(reg[:, 2] - rec[:, 2])
    differs = np.array([_differ(p[1], p[2]) for p in cmp.pairs])
    v_rec = np.array([(p[1].vx, p[1].vy) for p in cmp.pairs], dtype=float)
    v_reg = np.array([(p[2].vx, p[2].vy) for p in cmp.pairs], dtype=float)
    dv = np.hypot(*(v_reg - v_rec).T)
    heading = np.degrees(np.abs(np.angle(np.exp(1j * (np.arctan2(v_reg[:, 1], v_reg[:, 0])
                                                      - np.arctan2(v_rec[:, 1], v_rec[:, 0]))))))
    moving = (np.hypot(*v_rec.T) > 0.3) & (np.hypot(*v_reg.T) > 0.3)   # headings of slower ones are noise
    k = int(np.argmax(horizontal))
    out.update({
        "differing_setpoints": int(differs.sum()),
        "max_horizontal_m": float(horizontal[k]),
        "max_horizontal_at_s": float(t[k]),
        "recorded_at_max_ned": [float(v) for v in rec[k]],
        "regenerated_at_max_ned": [float(v) for v in reg[k]],
        "mean_horizontal_m": float(horizontal.sum() / paired),
        "mean_horizontal_diverged_m": float(horizontal[horizontal > DIVERGED_M].mean())
        if np.any(horizontal > DIVERGED_M) else 0.0,
        "max_vertical_m": float(vertical.max()),
        # Guidance leads the position setpoint only lead_time_s ahead and
        # carries the motion in the velocity feed-forward: that is where a
        # different plan shows first.
        "max_velocity_difference_m_s": float(dv.max()),
        "max_velocity_difference_at_s": float(t[int(np.argmax(dv))]),
        "mean_velocity_difference_m_s": float(dv.sum() / paired),
        "max_heading_difference_deg": float(heading[moving].max()) if moving.any() else 0.0,
        "max_heading_difference_at_s": float(t[moving][int(np.argmax(heading[moving]))]) if moving.any() else None,
    })
    out.update(_spans(sorted([float(x) for x in t[differs]] + unpaired),
                      dict(zip((float(x) for x in t), horizontal))))
    return out


def _spans(times: list[float], distance_at: dict) -> dict:
    """Runs of differing (or unpaired) setpoints, merged across gaps shorter
    than SPAN_GAP_S, with the largest horizontal distance in each."""
    spans: list[dict] = []
    for x in times:
        d = float(distance_at.get(x, 0.0))
        if spans and x - spans[-1]["end_s"] <= SPAN_GAP_S:
            spans[-1]["end_s"] = x
            spans[-1]["setpoints"] += 1
            spans[-1]["max_horizontal_m"] = max(spans[-1]["max_horizontal_m"], d)
        else:
            spans.append({"start_s": x, "end_s": x, "setpoints": 1, "max_horizontal_m": d})
    return {"spans": spans[:MAX_SPANS], "span_count": len(spans),
            "diverged_time_s": float(sum(s["end_s"] - s["start_s"] for s in spans))}


# ---- what the companion would have commanded along someone else's track --------

def commands_along(trajectory: Trajectory, animals: Sequence[AnimalSpec], species: SpeciesTable | None,
                   config: CompanionConfig | None = None, *, seed: int = 0, lookahead_s: float = 10.0,
                   step_s: float = 0.5, substep_s: float = 0.1, vehicle: str = "companion",
                   progress: Callable[[float], None] | None = None) -> CommandTrace:
    """What the companion would have commanded along `trajectory` with
    `animals` around (see the module docstring). `seed` must be the
    overlay's seed for random-walking or jittering animals to move as in
    companion.replay.exposure. In "companion" mode the animals react (flee) to the
    companion's vehicle, in "flown" mode to the flown one."""
    config = config or CompanionConfig()
    species = _species_for(config, species)
    for name, value in (("lookahead_s", lookahead_s), ("step_s", step_s), ("substep_s", substep_s)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InvalidInput(name, value, "must be a finite number > 0")
    if vehicle not in ("companion", "flown"):
        raise InvalidInput("vehicle", vehicle, "must be 'companion' or 'flown'")
    from companion.replay.exposure import step_times
    times = step_times(trajectory, step_s)
    t_end = float(trajectory.time_s[-1])
    flown = trajectory.at(times)
    flown_v = _velocities(trajectory, times)
    field_ = AnimalField(list(animals), seed=seed)
    tracks = TrackTable(config.tracks)
    navigator = Navigator(config, species)
    detector = config.link.detector_component_ids[0] if config.link.detector_component_ids else 0
    out = np.empty((times.size, 3))
    here = flown[0].copy()            # the companion's own vehicle ("companion" mode)
    v_here = np.zeros(3)
    last = None
    report_every = max(1, times.size // 100)
    for k, t in enumerate(times):
        t = float(t)
        if progress is not None and k % report_every == 0:
            progress(k / times.size)
        if vehicle == "flown":
            here, v_here = flown[k].copy(), flown_v[k].copy()
        field_.advance(t, here)
        _observe(tracks, field_, t, detector)
        tracks.expire(t)
        g = trajectory.at(min(t + lookahead_s, t_end))
        goal = Goal(float(g[0]), float(g[1]), float(g[2]), f"flown track +{lookahead_s:g} s")
        position = NedState(t, *(float(v) for v in here), *(float(v) for v in v_here))
        navigator.replan_if_due(t, position, None, tracks, goal)
        step = navigator.step(t, position, t, None, last)
        sp = step.setpoint
        if sp is not None:
            last = sp
        if vehicle == "flown" or sp is None:
            out[k] = (sp.north_m, sp.east_m, sp.down_m) if sp is not None else here
            continue
        out[k] = here
        here, v_here = _fly(navigator, step, here, v_here, t, min(step_s, t_end - t) if k + 1 < times.size else 0.0,
                            substep_s)
    if progress is not None:
        progress(1.0)
    mode = ("the companion flying its own commands (ideal tracking of the velocity feed-forward, "
            f"every {substep_s:g} s)" if vehicle == "companion" else
            "the vehicle at the flown position (setpoint positions hug the flown track)")
    note = (f"{times.size} steps decimated to {1.0 / step_s:g} Hz of log time (one plan per step); "
            f"goal = flown position {lookahead_s:g} s later; perfect tracks of {len(field_)} overlay animals; "
            f"vehicle: {mode}")
    return CommandTrace(np.asarray(times, dtype=float), out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy(), note)


def _velocities(trajectory: Trajectory, times: np.ndarray) -> np.ndarray:
    if trajectory.vn_m_s is not None and trajectory.ve_m_s is not None and trajectory.vd_m_s is not None:
        return np.stack([np.interp(times, trajectory.time_s, v) for v in
                         (trajectory.vn_m_s, trajectory.ve_m_s, trajectory.vd_m_s)], axis=-1)
    pos = trajectory.at(times)
    if times.size < 2:
        return np.zeros_like(pos)
    return np.gradient(pos, times, axis=0)


def _observe(tracks: TrackTable, animal_field: AnimalField, t: float, component: int) -> None:
    """One perfect ANIMAL_TRACK per animal into the table."""
    pos, vel = animal_field.positions(), animal_field.velocities()
    for i, name in enumerate(animal_field.species):
        result = tracks.update(AnimalObservation(
            time_s=t, track_id=i, species=name, north_m=float(pos[i, 0]), east_m=float(pos[i, 1]),
            down_m=float(pos[i, 2]), v_north_m_s=float(vel[i, 0]), v_east_m_s=float(vel[i, 1]),
            v_down_m_s=float(vel[i, 2]), source_component=component), t)
        if not hasattr(result, "key"):
            log.debug("overlay animal %s rejected as a track: %s", animal_field.ids[i], result)


def _fly(navigator: Navigator, step, here: np.ndarray, v_here: np.ndarray, t: float, duration_s: float,
         substep_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Move the companion's vehicle for `duration_s` along what it commanded:
    guidance along the step's plan every `substep_s` (no replanning between
    steps), ideal tracking of the velocity feed-forward."""
    plan = navigator.plan
    follows = step.decision.action.sends_path and plan is not None
    lead_s = navigator.guidance.config.lead_time_s
    elapsed = 0.0
    while elapsed < duration_s - 1e-9:
        dt = min(substep_s, duration_s - elapsed)
        now = t + elapsed
        state = VehicleState(now, float(here[0]), float(here[1]), float(here[2]),
                             float(v_here[0]), float(v_here[1]), float(v_here[2]))
        sp = navigator.guidance.follow(plan, state, now).setpoint if follows else navigator.guidance.hold(state, now)
        v = np.array([sp.v_north_m_s or 0.0, sp.v_east_m_s or 0.0, sp.v_down_m_s or 0.0])
        target = np.array([sp.north_m, sp.east_m, sp.down_m])
        # Ideal tracking: the position setpoint is the vehicle's projection on
        # the path led by lead_time_s at the commanded speed; the feed-forward
        # carries it on from there (companion.core.guidance). So: onto the path,
        # then dt of the commanded velocity.
        here = target + v * (dt - lead_s)
        v_here = v
        elapsed += dt
    return here, v_here


__all__ = ["replay_own", "commands_along", "SHUTDOWN_TEXT"]
