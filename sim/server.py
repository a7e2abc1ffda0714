"""The SITL over UDP: a World stepped against a (scaled) wall clock.

Endpoints use pymavlink's connection-string forms:

* `udpout:HOST:PORT` (alias `udpbcast` is not supported): the sim sends to
  HOST:PORT from an ephemeral port and reads the replies there -- what PX4
  SITL does for its API and GCS links (it sends to 14540 and 14550, where
  MAVSDK's `udpin://0.0.0.0:14540` and QGroundControl listen).
* `udpin:HOST:PORT` or `udp:HOST:PORT`: the sim listens; it answers the last
  peer that sent it something (nothing is sent before a peer is heard).

A `,onboard` or `,normal` suffix picks the PX4 stream profile; by default port
14550 is a ground station ('normal', MAV_x_MODE Normal) and any other port the
'onboard' API profile. Defaults: udpout:127.0.0.1:14540 and
udpout:127.0.0.1:14550, like PX4 SITL.

`--speed K` runs K times real time; every MAVLink timestamp is sim time. The
loop steps the world whenever sim time is due, sends each step's bytes as one
datagram per endpoint, and waits for input in select() between steps, so it
idles when nothing is due. SIGINT and SIGTERM stop it after the current step;
the report is then written.

Paced (`pace_companion_hz`, `sim --pace-companion HZ`, what `companion demo`
asks for with its stream rate): K x is a ceiling, not a promise. The SITL waits for a companion
that streams setpoints while in command (PX4 OFFBOARD, ArduPilot GUIDED,
armed) and falls behind (sim.pacing has the rule), and it slows rather than
bursting to catch up when it is itself descheduled. With the clock shared
(sim.clock_file) neither side's deadlines expire because the machine is
busy; a companion silent for a second of wall time is let go (the
autopilot's offboard-loss failsafe then fires, as it would on a vehicle).
`realtime()` reports the pace achieved and the waits.
"""

from __future__ import annotations

import errno
import logging
import math
import selectors
import signal
import socket
import time
from dataclasses import dataclass

from companion.core.connection import parse_connection
from companion.core.errors import LinkError
from sim.pacing import CompanionPacer
from sim.world import World

log = logging.getLogger(__name__)

DEFAULT_ENDPOINTS = ("udpout:127.0.0.1:14540", "udpout:127.0.0.1:14550")
GCS_PORT = 14550
MAX_DATAGRAM = 65535
PACE_POLL_S = 0.002      # wall s: how often a waiting SITL looks again
MAX_LAG_S = 0.1          # sim s: behind schedule by more, the SITL slows instead of bursting


@dataclass(frozen=True)
class EndpointSpec:
    kind: str          # "udpout" | "udpin"
    host: str
    port: int
    profile: str       # "onboard" | "normal"
    text: str

    @property
    def name(self) -> str:
        return self.text


def parse_endpoint(text: str) -> EndpointSpec:
    """'udpout:127.0.0.1:14540[,onboard|,normal]' -> EndpointSpec; ValueError
    naming the endpoint if malformed (companion.core.connection checks the
    form: scheme, host, port 1-65535)."""
    spec, _, profile = text.partition(",")
    kind = spec.partition(":")[0]
    if kind.lower() not in ("udpout", "udpin", "udp"):
        what = "empty" if not spec.strip() else f"unsupported kind {kind!r}"
        raise ValueError(f"endpoint {text!r}: {what}; the SITL speaks udpout:HOST:PORT or udpin:HOST:PORT "
                         "(or udp:HOST:PORT), optionally followed by ,onboard or ,normal")
    try:
        conn = parse_connection(spec)
    except LinkError as err:
        raise ValueError(f"endpoint {text!r}: {err.why}") from None
    if profile and profile not in ("onboard", "normal"):
        raise ValueError(f"endpoint {text!r}: profile {profile!r} (onboard or normal)")
    profile = profile or ("normal" if conn.port == GCS_PORT else "onboard")
    return EndpointSpec(conn.scheme, conn.host, conn.port, profile, text)


class _UdpEndpoint:
    def __init__(self, spec: EndpointSpec):
        self.spec = spec
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        if spec.kind == "udpin":
            # No SO_REUSEADDR: on Linux it would let us share a port someone
            # already listens on and steal their datagrams; refuse instead.
            try:
                self.sock.bind((spec.host, spec.port))
            except OSError as err:
                self.sock.close()
                why = "is already in use" if err.errno == errno.EADDRINUSE else f"cannot be bound: {err.strerror}"
                raise ValueError(f"endpoint {spec.text!r}: {spec.host}:{spec.port} {why}") from None
            self.peer = None
        else:
            self.sock.bind(("0.0.0.0", 0))
            self.peer = (spec.host, spec.port)
        self.sent = self.received = self.send_errors = 0

    def send(self, data: bytes) -> None:
        if not data or self.peer is None:
            return
        try:
            self.sock.sendto(data, self.peer)
            self.sent += 1
        except OSError as err:   # nobody listening yet (ICMP refused) is normal for UDP
            self.send_errors += 1
            log.debug("%s: send failed: %s", self.spec.text, err)

    def receive(self) -> list[bytes]:
        out = []
        while True:
            try:
                data, addr = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                return out
            except OSError as err:  # e.g. ECONNREFUSED reported on the next call
                log.debug("%s: receive failed: %s", self.spec.text, err)
                return out
            self.received += 1
            if self.spec.kind == "udpin":
                self.peer = addr
            out.append(data)

    def close(self) -> None:
        self.sock.close()


class SimServer:
    """Runs `world` at `speed` x real time on the given endpoints."""

    def __init__(self, world: World, endpoints: list[EndpointSpec], speed: float = 1.0,
                 duration_s: float | None = None, clock=time.monotonic, *,
                 pace_companion_hz: float | None = None, publish=None):
        if not (speed > 0 and math.isfinite(speed)):
            raise ValueError(f"speed must be a positive number, got {speed!r}")
        self.world = world
        self.speed = float(speed)
        self.duration_s = duration_s
        self.clock = clock
        self.pacer = None if pace_companion_hz is None else CompanionPacer.for_stream(pace_companion_hz)
        self.publish = publish          # publish(sim_s) after every step (sim.clock_file)
        self.stopping = False
        self.slowdowns = 0
        self._wall_s = self._sim_s = 0.0
        self._endpoints: list[_UdpEndpoint] = []
        try:
            for spec in endpoints:
                self._endpoints.append(_UdpEndpoint(spec))
        except ValueError:
            for ep in self._endpoints:
                ep.close()
            raise
        for ep in self._endpoints:
            world.add_endpoint(ep.spec.name, ep.spec.profile)
        self._selector = selectors.DefaultSelector()
        for ep in self._endpoints:
            self._selector.register(ep.sock, selectors.EVENT_READ, ep)

    def bound_ports(self) -> dict[str, int]:
        """The local port of each endpoint's socket (udpout ones are ephemeral)."""
        return {ep.spec.name: ep.sock.getsockname()[1] for ep in self._endpoints}

    def stop(self, *_args) -> None:
        self.stopping = True

    def install_signal_handlers(self) -> None:
        signal.signal(signal.SIGINT, self.stop)
        signal.signal(signal.SIGTERM, self.stop)

    def run(self) -> None:
        world = self.world
        first_wall = start_wall = self.clock()
        first_sim = start_sim = world.now
        log.info("sim running %s at %gx on %s%s", world.flavor, self.speed,
                 ", ".join(ep.spec.text for ep in self._endpoints),
                 ", pacing the companion" if self.pacer else "")
        if self.publish is not None:
            self.publish(world.now)
        try:
            while not self.stopping:
                if self.duration_s is not None and world.now >= self.duration_s - 1e-9:
                    break
                wall = self.clock()
                due_sim = start_sim + (wall - start_wall) * self.speed
                if self.pacer is not None and due_sim - world.now > MAX_LAG_S:
                    # Behind (descheduled, or waiting): slow down, never burst to catch up.
                    self.slowdowns += 1
                    start_wall, start_sim = wall, world.now
                    due_sim = world.now + world.dt
                stepped = 0
                waiting = False
                while world.now + world.dt <= due_sim + 1e-9 and not self.stopping and stepped < 1000:
                    self._receive(0.0)
                    waiting = self._companion_behind()
                    if waiting:
                        break
                    world.step()
                    if self.publish is not None:
                        self.publish(world.now)
                    self._flush()
                    stepped += 1
                    if self.duration_s is not None and world.now >= self.duration_s - 1e-9:
                        break
                if waiting:     # time stands still until the setpoint comes
                    self._receive(PACE_POLL_S)
                    start_wall, start_sim = self.clock(), world.now
                    continue
                wait_wall = (world.now + world.dt - due_sim) / self.speed
                self._receive(max(0.0, min(wait_wall, 0.05)))
        finally:
            self._flush()
            self.close()
            self._wall_s = max(self.clock() - first_wall, 1e-9)
            self._sim_s = world.now - first_sim
            log.info("sim stopped at t=%.2f s after %d steps (%.1fx real time, asked %gx%s)",
                     world.now, world.steps, self._sim_s / self._wall_s, self.speed,
                     f"; waited for the companion {self.pacer.waits} times, {self.pacer.waited_wall_s:.1f} s"
                     if self.pacer else "")

    def _companion_behind(self) -> bool:
        world = self.world
        pacer = self.pacer
        if pacer is None:
            return False
        gave_up = pacer.given_up
        wait = pacer.must_wait(world.now, world.last_setpoint_s, world.companion_in_command(), self.clock())
        if pacer.given_up > gave_up:
            log.warning("t=%.2f s: no setpoint for %.1f s of wall time: the companion is gone, not slow; "
                        "the sim runs on", world.now, pacer.give_up_wall_s)
        return wait

    def realtime(self) -> dict:
        """The pace achieved (after `run`): for the report."""
        pacer = self.pacer
        return {"speed_asked_x": self.speed, "speed_achieved_x": round(self._sim_s / max(self._wall_s, 1e-9), 2),
                "wall_s": round(self._wall_s, 2), "paced": pacer is not None,
                "waits_for_companion": pacer.waits if pacer else 0,
                "waited_wall_s": round(pacer.waited_wall_s, 2) if pacer else 0.0,
                "companion_given_up": pacer.given_up if pacer else 0, "slowdowns": self.slowdowns}

    def _receive(self, timeout: float) -> None:
        for key, _ in self._selector.select(timeout):
            ep = key.data
            for data in ep.receive():
                self.world.feed(data, ep.spec.name)

    def _flush(self) -> None:
        world = self.world
        for ep in self._endpoints:
            ep.send(world.drain(ep.spec.name))

    def close(self) -> None:
        try:
            self._selector.close()
        except Exception:   # closing twice on an error path must not hide the first error
            pass
        for ep in self._endpoints:
            ep.close()
