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

Pure apart from reading the log file: no clock, no sockets.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable
from typing import Any

from companion.core.config import CompanionConfig
from companion.core.errors import LogError
from companion.core.node import Node
from companion.core.species import SpeciesTable
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec
from companion.mavlink.driver import Driver, PassKind, Port
from companion.mavlink.tlog import read_tlog
from companion.replay.commands_along import commands_along, species_for
from companion.replay.comparison import (
    MAX_DIFFERENCES,
    SETPOINT,
    SHUTDOWN_TEXT,
    Outbound,
    compare,
    decoded,
    divergence,
    statustext_of,
)
from companion.replay.feeder import LogFeeder
from companion.replay.results import CoreReplay

log = logging.getLogger(__name__)

# ---- our own tlog through the core ----------------------------------------------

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
    run = _OwnReplay(config, species_for(config, species), records)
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
    cmp = compare(run.recorded, run.regenerated, log_start_s)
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
        "divergence": divergence(cmp, log_start_s),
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
        self.recorded: list[Outbound] = []          # ticks that differ in any byte, to compare
        self.regenerated: list[Outbound] = []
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
        if any(r.message.get_type() == "STATUSTEXT" and statustext_of(r.message).startswith(SHUTDOWN_TEXT) for r in group):
            return PassKind.SHUTDOWN
        return PassKind.TICK

    def compare(self, t: float) -> None:
        """What this pass's regenerated tick sent against what was recorded."""
        raws = self.feeder.take_sent()
        group = [Outbound(self.ticks, t, r.message.get_type(), r.message, r.raw) for r in self.feeder.current.outbound]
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
        self.regenerated.extend(decoded(self.decoder, raw, self.ticks - 1, t) for raw in raws)
        self.recorded.extend(group)


__all__ = ["replay_own", "commands_along", "SHUTDOWN_TEXT"]
