"""The companion daemon: the imperative shell around the pure node.

One loop, one thread: companion.mavlink.driver's loop over the links
(autopilot + detectors, pymavlink connections or any other
companion.mavlink.transport): each pass hands what every link received to
the node, then ticks it and sends what it produced. The clock
is monotonic but anchored to the UNIX epoch at start and quantised to whole
microseconds, the .tlog's resolution: the node's `now`, the recorded
timestamps and a replay of the log therefore agree to the bit, which is what
lets `companion replay` regenerate every setpoint exactly.

SIGTERM / SIGINT stop it cleanly: the node stops commanding, the operator is
told (STATUSTEXT), and the log is flushed and closed.

Against the SITL run at `sim --speed K`, `speed=K` makes this clock run K
times faster too, so every rate and timeout of the node (setpoint stream,
telemetry timeout, offboard warm-up) keeps its meaning in sim time.

MAVLink 2 signing (config `link.signing_key_file`): one `Signing` built from
the key and the wall-clock time at start goes to every link's codec, one
codec per link: it verifies what arrives on that link, and the autopilot
link's codec (the bridge's) also signs what we send. Their timestamps are
pushed to wall time about once a second (`_advance_signing`, the one place),
so a restart never starts a stream the autopilot considers stale. Packets
dropped for a bad or missing signature are counted in each link's codec
stats (`bad_signature`, `unsigned_rejected`) and logged.

One bad packet or one failing tick never ends the daemon: an exception
while handling a message or ticking is caught, counted in `errors`
(a Counter keyed "stage: ExceptionType") and logged with its traceback at
most once per type every ERROR_LOG_INTERVAL_S; the loop carries on (a
failing tick sends nothing, so the autopilot's own offboard-loss failsafe
takes over if it keeps failing).

Measurements for the operator and the benchmark (all wall-clock, never fed
back into a decision): `step_latency_s` is the time from the start of a loop
pass (packets read) to the last packet of its tick sent; every plan carries
`timings_ms` because the planner is given a perf_counter clock.
"""

from __future__ import annotations

import collections
import logging
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from companion.configfiles.signing_key import read_signing_key
from companion.core.config import CompanionConfig
from companion.core.node import Node, Phase
from companion.core.species import SpeciesTable
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec, Signing
from companion.mavlink.driver import HAND_BACK_S, Driver, Port
from companion.mavlink.link import Link
from companion.mavlink.recorder import TlogRecorder
from companion.mavlink.transport import Transport

log = logging.getLogger(__name__)

TICK_S = 0.005          # wake at least this often (200 Hz) even with no traffic
LATENCY_WINDOW = 20000  # keep this many recent loop-pass latencies
SYNC_EVERY_S = 1.0      # wall clock: fsync the .tlog this often (power loss)
DONE_SETTLE_S = 60.0    # exit_when_done: after DONE, wait at most this long for the landing
SIGNING_CLOCK_EVERY_S = 1.0   # wall clock: bring the signing timestamp up to wall time this often
ERROR_LOG_INTERVAL_S = 10.0   # log each kind of contained error at most this often
SIGNATURE_STATS = ("bad_signature", "unsigned_rejected")


class AnchoredClock:
    """UNIX-epoch seconds that never jump: monotonic time since start (times
    `speed`, for a sped-up SITL) added to the wall time at start, in whole
    microseconds."""

    def __init__(self, speed: float = 1.0) -> None:
        if not speed > 0:
            raise ValueError(f"clock speed must be > 0, got {speed!r}")
        self.speed = float(speed)
        self._wall0_us = time.time_ns() // 1000
        self._mono0_ns = time.monotonic_ns()

    def __call__(self) -> float:
        elapsed_us = (time.monotonic_ns() - self._mono0_ns) // 1000
        if self.speed != 1.0:
            elapsed_us = int(elapsed_us * self.speed)
        return (self._wall0_us + elapsed_us) / 1e6


class Daemon:
    """`Daemon(config, species, autopilot=CONN, detectors=(CONN, ...),
    log_dir=DIR).run(duration_s)`.

    A link is a pymavlink connection string or a ready Transport (tests
    give a MemoryPipe and a fake `clock`: no sockets, no sleeps). `observer(node, now)`
    (optional) is called after every loop pass: the demo uses it for
    progress and its report. `exit_when_done` ends `run` once the survey is
    flown and the vehicle is holding, has landed (or DONE_SETTLE_S after
    LAND), or the pilot has taken over. `timing_clock` times every plan
    (Plan.timings_ms; None: untimed). `signing_key`: the key load_config read
    (LoadedConfig.signing_key); without it a configured key file is read here."""

    def __init__(self, config: CompanionConfig, species: SpeciesTable, *,
                 autopilot: str | Transport | None = None,
                 detectors: Sequence[str | Transport] | None = None,
                 log_dir: str | None = None, clock: AnchoredClock | None = None,
                 speed: float = 1.0, observer: Callable[[Node, float], None] | None = None,
                 exit_when_done: bool = False,
                 timing_clock: Callable[[], float] | None = time.perf_counter,
                 signing_key: bytes | None = None) -> None:
        self.config = config
        self.clock = clock or AnchoredClock(speed)
        self.speed = getattr(self.clock, "speed", speed)
        self.now = self.clock()
        self.node = Node(config, species, timing_clock)
        self.observer = observer
        self.exit_when_done = exit_when_done
        self.step_latency_s: collections.deque[float] = collections.deque(maxlen=LATENCY_WINDOW)
        self.steps = 0
        self.errors: collections.Counter[str] = collections.Counter()
        self._error_logged_at: dict[str, float] = {}
        self._error_suppressed: collections.Counter[str] = collections.Counter()
        self._signing_advanced_at = time.monotonic()
        self._signature_drops_logged = 0
        self._signature_logged_at = -math.inf
        self._pass_started_s = self._sent_at_s = 0.0
        self.signing = _signing(config, signing_key)     # before anything is opened: a bad key leaves nothing behind
        self.recorder, self._syncer = _open_recorder(config, log_dir, self.now)
        connections = [autopilot or config.link.autopilot,
                       *(detectors if detectors is not None else config.link.detectors)]
        self.links = self._open_links(connections)
        self.autopilot, self.detectors = self.links[0], self.links[1:]
        # One codec per link: it decodes (and verifies) what the link receives;
        # the autopilot's also encodes (and signs) what the node sends.
        self.codecs = [Codec(config.link.system_id, config.link.component_id, signing=self.signing)
                       for _ in self.links]
        self.bridge = CompanionBridge(self.node, codec=self.codecs[0])
        ports = [Port("autopilot" if k == 0 else "detector", link, codec.decode_packets)
                 for k, (link, codec) in enumerate(zip(self.links, self.codecs))]
        self.driver = Driver(self.bridge, ports, record=self._on_packet, contain=self._contain)
        self._stop_requested = False
        self._stop_signal: str | None = None
        self._done_at: float | None = None
        self._closed = False

    def _open_links(self, connections: list[str | Transport]) -> list[Transport]:
        """Open every link given by connection string; if one fails, close
        the ones opened so far and the log (no empty log left behind)."""
        link_cfg = self.config.link
        opened: list[Transport] = []
        try:
            for conn in connections:
                opened.append(Link(conn, link_cfg.system_id, link_cfg.component_id)
                              if isinstance(conn, str) else conn)
        except BaseException:
            for link in opened:
                link.close()
            if self._syncer is not None:
                self._syncer.stop()
            if self.recorder is not None:
                self.recorder.close()
                if self.recorder.records == 0:      # never opened a link: leave no empty log behind
                    self.recorder.path.unlink(missing_ok=True)
            raise
        return opened

    def request_stop(self, signum=None, _frame=None) -> None:
        """Signal handler (and API): finish the current pass, then shut down."""
        self._stop_requested = True
        if signum is not None:
            self._stop_signal = signal.Signals(signum).name

    @property
    def interrupted(self) -> bool:
        """Stopped by SIGINT (Ctrl-C), not by SIGTERM, the API or the end."""
        return self._stop_signal == "SIGINT"

    def run(self, duration_s: float | None = None) -> int:
        """Serve until SIGTERM/SIGINT, `duration_s` (of the daemon's clock), or,
        with `exit_when_done`, the end of the mission. Returns the exit code
        (`exit_code`: 1 when a started mission was not completed)."""
        previous = {sig: signal.signal(sig, self.request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
        start = self.now
        log.info("companion running: autopilot %s%s", self.autopilot.connection,
                 "".join(f", detector {d.connection}" for d in self.detectors))
        if self.signing is not None:
            log.info("MAVLink 2 signing on: link id %d, unsigned packets %s", self.signing.link_id,
                     "accepted" if self.signing.accept_unsigned else "rejected")

        def done() -> bool:
            if duration_s is not None and self.now - start >= duration_s:
                log.info("duration of %.1f s reached", duration_s)
                return True
            return self.exit_when_done and self._mission_over()

        try:
            self.driver.run(self._begin_pass, wait_s=TICK_S / max(1.0, self.speed), done=done,
                            running=lambda: not self._stop_requested, after_pass=self._after_pass)
        finally:
            if self._stop_signal:
                log.warning("%s received: stopping%s", self._stop_signal,
                            " (interrupted)" if self.interrupted else "")
            self.shutdown()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        return self.exit_code()

    def exit_code(self) -> int:
        """1 when a mission was started and not completed (the pilot took
        over, the link died, a stop came mid-survey), else 0 (done, or no
        mission ever started: a service stopped while idle)."""
        mission = self.node.mission
        if mission is not None and not mission.done:
            log.error("mission not completed: %d of %d waypoints reached", mission.index, len(mission.goals))
            return 1
        return 0

    def step(self) -> None:
        """One loop pass, as `run` makes them: receive everything, then tick
        once. An exception from one message or from the tick is contained
        (see `errors`)."""
        now = self._begin_pass()
        self.driver.step(now)
        self._after_pass(now)

    def _begin_pass(self) -> float:
        """The pass starts when the clock is read (its latency counts from here)."""
        self._pass_started_s = self._sent_at_s = time.perf_counter()
        self.now = self.clock()
        return self.now

    def _after_pass(self, now: float) -> None:
        self.step_latency_s.append(self._sent_at_s - self._pass_started_s)
        if self.signing is not None:
            self._advance_signing()
        self.steps += 1
        if self.recorder is not None:
            self.recorder.maybe_flush(now)
        if self.observer is not None:
            self.observer(self.node, now)

    def _on_packet(self, now: float, raw: bytes, outgoing: bool) -> None:
        """Every packet in and out (the driver's record sink): to the log,
        stamped with the pass's `now`, as the node saw it."""
        if self.recorder is not None:
            self.recorder.record(now, raw)
        if outgoing:
            self._sent_at_s = time.perf_counter()

    def _contain(self, stage: str, exc: Exception) -> None:
        """Count the error and log it, at most once per exception type every
        ERROR_LOG_INTERVAL_S of the daemon's clock (a flood of one bad
        message must not flood the journal)."""
        kind = type(exc).__name__
        self.errors[f"{stage}: {kind}"] += 1
        last = self._error_logged_at.get(kind)
        if last is not None and self.now - last < ERROR_LOG_INTERVAL_S:
            self._error_suppressed[kind] += 1
            return
        self._error_logged_at[kind] = self.now
        suppressed = self._error_suppressed.pop(kind, 0)
        log.error("%s failed, carrying on (%s%s): %s", stage, kind,
                  f"; {suppressed} more since the last report" if suppressed else "", exc, exc_info=exc)

    def _advance_signing(self) -> None:
        """~1 Hz: signing timestamps follow wall time (UNIX, not the sped-up
        daemon clock: a later run must not look stale to the autopilot),
        and new signature drops are reported (at most every ERROR_LOG_INTERVAL_S)."""
        mono = time.monotonic()
        if mono - self._signing_advanced_at < SIGNING_CLOCK_EVERY_S:
            return
        self._signing_advanced_at = mono
        wall = time.time()
        for codec in self.codecs:
            codec.advance_signing_clock(wall)
        drops = self.signature_drops()
        if drops > self._signature_drops_logged and mono - self._signature_logged_at >= ERROR_LOG_INTERVAL_S:
            self._signature_logged_at = mono
            per_link = [f"{link.connection}: " + ", ".join(f"{k} {codec.stats[k]}" for k in SIGNATURE_STATS)
                        for link, codec in zip(self.links, self.codecs)]
            log.warning("MAVLink signing: %d packets dropped so far (%s)", drops, "; ".join(per_link))
            self._signature_drops_logged = drops

    def signature_drops(self) -> int:
        """Packets dropped on every link for a bad signature or for being unsigned."""
        return sum(codec.stats[k] for codec in self.codecs for k in SIGNATURE_STATS)

    def _mission_over(self) -> bool:
        """The survey is flown and the vehicle is safe without us: holding
        (shutdown hands station-keeping to the autopilot's own hold), landed
        and disarmed, or the pilot has taken over (STOPPED)."""
        node = self.node
        if node.phase is Phase.STOPPED:
            return True
        if node.phase is Phase.HOLDING:       # the `hold` final action
            return True
        if node.phase is not Phase.DONE:
            return False
        if self._done_at is None:
            self._done_at = self.now
        hb = node.heartbeat
        landed = hb is not None and not hb.armed
        return landed or self.now - self._done_at >= DONE_SETTLE_S

    def shutdown(self) -> None:
        """Stop commanding, tell the operator, close the links, flush the log.
        Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self.driver.shutdown(self._begin_pass())      # a failure is contained: still close below
        if not self.driver.finish(self._begin_pass, wait_s=TICK_S / max(1.0, self.speed), timeout_s=HAND_BACK_S):
            log.warning("autopilot guard: hand-back not finished after %.0f s (see the counters)", HAND_BACK_S)
        self.driver.close()
        if self._syncer is not None:
            self._syncer.stop()
        if self.recorder is not None:
            self.recorder.close()
            _fsync(self.recorder)
            log.info("log closed: %s (%d packets)", self.recorder.path, self.recorder.records)
        log.info("companion stopped in phase %s", self.node.phase.value)


class _Syncer:
    """fsync the recorder's file every SYNC_EVERY_S, off the loop thread."""

    def __init__(self, recorder: TlogRecorder) -> None:
        self.recorder = recorder
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="tlog-fsync", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(SYNC_EVERY_S):
            _fsync(self.recorder)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)


def _open_recorder(config: CompanionConfig, log_dir: str | None,
                   now: float) -> tuple[TlogRecorder | None, _Syncer | None]:
    """The run's .tlog (or none, with recording off and no `log_dir`)."""
    if not (config.recording.enabled or log_dir):
        return None, None
    # The loop only flushes to the OS (a crash of this process loses nothing
    # flushed); fsync, which can stall for 100 ms on a busy SD card, runs in
    # a background thread once a second (power loss).
    recorder = TlogRecorder.for_run(Path(log_dir or config.recording.log_dir), now, fsync=False)
    log.info("recording to %s", recorder.path)
    return recorder, _Syncer(recorder)


def _signing(config: CompanionConfig, key: bytes | None) -> Signing | None:
    """The run's signing setup, or None without a key file. `key` is the one
    load_config read; a caller without it (a test, an API user) has the
    configured file read here, with the same ConfigError naming file and key."""
    link = config.link
    if link.signing_key_file is None:
        return None
    if key is None:
        key = read_signing_key(link.signing_key_file)
    return Signing(key, time.time(), link_id=link.signing_link_id, accept_unsigned=link.accept_unsigned)


def _fsync(recorder: TlogRecorder) -> None:
    """Push what the recorder has flushed to the OS onto the disk. Any fd of
    the file will do (Linux fsync syncs the inode), so open our own."""
    try:
        fd = os.open(recorder.path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:          # disk trouble: the recorder logs its own write errors
        pass
    finally:
        os.close(fd)
