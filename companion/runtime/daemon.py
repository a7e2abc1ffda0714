"""The companion daemon: the imperative shell around the pure node.

One loop, one thread: read every link (autopilot + detectors), hand each
packet to the node, then tick the node and send what it produced. The clock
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
the key and the wall-clock time at start goes to every link's codec (which
verifies what arrives) and to the bridge's encoder (which signs what we
send); its timestamp is pushed to wall time about once a second, so a
restart never starts a stream the autopilot considers stale. Packets dropped
for a bad or missing signature are counted in each link's `codec.stats`
(`bad_signature`, `unsigned_rejected`) and logged.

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
from pathlib import Path
from typing import Callable

from companion.configfiles.signing_key import read_signing_key
from companion.core.config import CompanionConfig
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec, Signing
from companion.mavlink.link import Link
from companion.core.node import Node, Phase
from companion.mavlink.recorder import TlogRecorder
from companion.core.species import SpeciesTable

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

    `observer(node, now)` (optional) is called after every loop pass: the demo
    uses it for progress and its report. `exit_when_done` ends `run` once the
    survey is flown and the vehicle is holding, has landed (or DONE_SETTLE_S
    after LAND), or the pilot has taken over."""

    def __init__(self, config: CompanionConfig, species: SpeciesTable, *,
                 autopilot: str | None = None, detectors: tuple[str, ...] | None = None,
                 log_dir: str | None = None, clock: AnchoredClock | None = None,
                 speed: float = 1.0, observer: Callable[[Node, float], None] | None = None,
                 exit_when_done: bool = False) -> None:
        self.config = config
        self.clock = clock or AnchoredClock(speed)
        self.speed = getattr(self.clock, "speed", speed)
        self.now = self.clock()
        self.node = Node(config, species)
        # Wall-clock timings on every plan (Plan.timings_ms); the plan itself never reads it.
        self.node.navigator.planner.clock = time.perf_counter
        self.observer = observer
        self.exit_when_done = exit_when_done
        self.step_latency_s: collections.deque[float] = collections.deque(maxlen=LATENCY_WINDOW)
        self.steps = 0
        link_cfg = config.link
        self.signing = _signing(config)     # before anything is opened: a bad key leaves nothing behind
        self.recorder = None
        self._syncer = None
        if config.recording.enabled or log_dir:
            directory = Path(log_dir or config.recording.log_dir)
            # The loop only flushes to the OS (a crash of this process loses
            # nothing flushed); fsync, which can stall for 100 ms on a busy SD
            # card, runs in a background thread once a second (power loss).
            self.recorder = TlogRecorder.for_run(directory, self.now, fsync=False)
            self._syncer = _Syncer(self.recorder)
            log.info("recording to %s", self.recorder.path)
        self.errors: collections.Counter[str] = collections.Counter()
        self._error_logged_at: dict[str, float] = {}
        self._error_suppressed: collections.Counter[str] = collections.Counter()
        self._signing_advanced_at = time.monotonic()
        self._signature_drops_logged = 0
        self._signature_logged_at = -math.inf

        def codec() -> Codec:
            return Codec(link_cfg.system_id, link_cfg.component_id, signing=self.signing)

        self.bridge = CompanionBridge(self.node, codec=codec())

        def link_clock() -> float:
            return self.now       # records carry the tick's time, as the node saw it

        opened: list[Link] = []
        try:
            self.autopilot = Link(autopilot or link_cfg.autopilot, codec(), recorder=self.recorder,
                                  clock=link_clock)
            opened.append(self.autopilot)
            self.detectors = []
            for conn in (detectors if detectors is not None else link_cfg.detectors):
                self.detectors.append(Link(conn, codec(), recorder=self.recorder, clock=link_clock))
                opened.append(self.detectors[-1])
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
        self._stop_requested = False
        self._stop_signal: str | None = None
        self._done_at: float | None = None
        self._closed = False

    def request_stop(self, signum=None, _frame=None) -> None:
        """Signal handler (and API): finish the current pass, then shut down."""
        self._stop_requested = True
        if signum is not None:
            self._stop_signal = signal.Signals(signum).name

    def run(self, duration_s: float | None = None) -> int:
        """Serve until SIGTERM/SIGINT, `duration_s` (of the daemon's clock), or,
        with `exit_when_done`, the end of the mission. Returns the exit code."""
        previous = {sig: signal.signal(sig, self.request_stop) for sig in (signal.SIGTERM, signal.SIGINT)}
        start = self.now
        wait_s = TICK_S / max(1.0, self.speed)
        log.info("companion running: autopilot %s%s", self.autopilot.connection,
                 "".join(f", detector {d.connection}" for d in self.detectors))
        if self.signing is not None:
            log.info("MAVLink 2 signing on: link id %d, unsigned packets %s", self.signing.link_id,
                     "accepted" if self.signing.accept_unsigned else "rejected")
        try:
            while not self._stop_requested:
                self.step()
                if duration_s is not None and self.now - start >= duration_s:
                    log.info("duration of %.1f s reached", duration_s)
                    break
                if self.exit_when_done and self._mission_over():
                    break
                self.autopilot.wait(wait_s)
        finally:
            if self._stop_signal:
                log.warning("%s received: stopping", self._stop_signal)
            self.shutdown()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        return 0

    def step(self) -> None:
        """One loop pass: receive everything, then tick once. An exception
        from one message or from the tick is contained (see `errors`)."""
        started = time.perf_counter()
        self.now = self.clock()
        for packet in self.autopilot.receive_packets():
            if packet.message is not None:
                self._receive(packet.message, "autopilot")
        for link in self.detectors:
            for packet in link.receive_packets():
                if packet.message is not None:
                    self._receive(packet.message, "detector")
        sent_at = [started]

        def send(raw: bytes) -> None:
            self.autopilot.send(raw)
            sent_at[0] = time.perf_counter()

        try:
            self.bridge.tick(self.now, send=send)     # replans after the last send
        except Exception as exc:
            self._contain("tick", exc)
        self.step_latency_s.append(sent_at[0] - started)
        if self.signing is not None:
            self._advance_signing()
        self.steps += 1
        if self.recorder is not None:
            self.recorder.maybe_flush(self.now)
        if self.observer is not None:
            self.observer(self.node, self.now)

    def _receive(self, msg, link: str) -> None:
        try:
            self.bridge.receive_message(msg, self.now, link)
        except Exception as exc:
            self._contain(f"{msg.get_type()} from {link}", exc)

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
        for codec in [self.bridge.codec, self.autopilot.codec, *(link.codec for link in self.detectors)]:
            codec.advance_signing_clock(wall)
        drops = self.signature_drops()
        if drops > self._signature_drops_logged and mono - self._signature_logged_at >= ERROR_LOG_INTERVAL_S:
            self._signature_logged_at = mono
            per_link = [f"{link.connection}: " + ", ".join(f"{k} {link.codec.stats[k]}" for k in SIGNATURE_STATS)
                        for link in [self.autopilot, *self.detectors]]
            log.warning("MAVLink signing: %d packets dropped so far (%s)", drops, "; ".join(per_link))
            self._signature_drops_logged = drops

    def signature_drops(self) -> int:
        """Packets dropped on every link for a bad signature or for being unsigned."""
        return sum(link.codec.stats[k] for link in [self.autopilot, *self.detectors] for k in SIGNATURE_STATS)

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
        self.now = self.clock()
        try:
            for item in self.node.shutdown(self.now):
                msg = self.bridge.to_message(item)
                if msg is not None:
                    self.autopilot.send(self.bridge.codec.encode(msg))
        except Exception as exc:           # still close the links and the log below
            self._contain("shutdown", exc)
        for link in [self.autopilot, *self.detectors]:
            link.close()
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


def _signing(config: CompanionConfig) -> Signing | None:
    """The run's signing setup, or None without a key file. The key is read
    now (load_config already checked it; a file changed since fails here
    with the same ConfigError naming file and key)."""
    link = config.link
    if link.signing_key_file is None:
        return None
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
