"""The one loop that drives the pure node, whatever carries its bytes.

One pass at `now`:
  1. every link's transport hands over what it received; the link's own
     decoder (its Codec, which verifies MAVLink 2 signatures) frames and
     decodes it; each packet is recorded, then each message goes to the
     bridge (detector links: tracks only);
  2. the node ticks at the same `now`; each packet it produces goes out on
     the autopilot link and is recorded, before the node replans.
That order (inbound first, the tick at the same `now`, then what the tick
sent) is what a .tlog holds, and what `companion replay` re-runs.

Three shells run this same loop with their own transports and clocks:
companion.runtime.daemon (pymavlink links, the anchored wall clock),
companion.app.lockstep (a MemoryPipe to the sim World, the sim's clock) and
companion.replay.rerun's replay of our own .tlog (a LogFeeder, the log's
clock). The driver holds no clock: `now` is always an argument. It lives
in the MAVLink boundary, below those three (sibling layers that must not
import each other), so each of them can run it.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from companion.core.node import Node
from companion.mavlink import dialect
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Packet
from companion.mavlink.transport import Transport

PacketSink = Callable[[float, bytes, bool], None]     # (now, raw packet, outgoing)
HAND_BACK_S = 5.0       # on the way out, the shells wait at most this long for the guard's hand-back (`finish`)
Contain = Callable[[str, Exception], None]            # (stage, error): count and log, carry on


class PassKind(enum.Enum):
    TICK = "tick"               # receive, then tick (every pass of the daemon and the lockstep runner)
    RECEIVE = "receive"         # receive only (a replayed pass whose tick sent nothing)
    SHUTDOWN = "shutdown"       # receive, then the node's shutdown instead of a tick


@dataclass(frozen=True)
class Port:
    """One link as the driver sees it: `role` is what the bridge accepts
    from it ("autopilot": everything; "detector": ANIMAL_TRACK only);
    `decode` frames and decodes (and verifies) its bytes."""
    role: str
    transport: Transport
    decode: Callable[[bytes], list[Packet]]


class Driver:
    """`Driver(bridge, ports, record=..., contain=...)`; the first port is
    the autopilot's: the node's packets go out on it and its `wait` paces
    the loop.

    `record(now, raw, outgoing)` gets every packet in and out. `contain`
    (the daemon's) catches an exception from one message, the tick or the
    shutdown, so one bad packet never ends the loop; without it exceptions
    propagate (lockstep and replay want to see them). `before_tick(now)`
    runs between receiving and ticking (lockstep tests switch modes or
    watch the node there)."""

    def __init__(self, bridge: CompanionBridge, ports: Sequence[Port], *, record: PacketSink | None = None,
                 contain: Contain | None = None, before_tick: Callable[[float], None] | None = None) -> None:
        if not ports:
            raise ValueError("the driver needs at least the autopilot's port")
        self.bridge = bridge
        self.ports = tuple(ports)
        self.autopilot = self.ports[0]
        self.record = record
        self.contain = contain
        self.before_tick = before_tick

    @property
    def node(self) -> Node:
        return self.bridge.node

    def run(self, clock: Callable[[], float], *, wait_s: float, done: Callable[[], bool],
            running: Callable[[], bool] | None = None, after_pass: Callable[[float], None] | None = None,
            pass_kind: Callable[[], PassKind] | None = None, wait_first: bool = False) -> None:
        """Pass after pass while `running()` (asked before every pass): read
        the clock, one pass, `after_pass(now)`; return once `done()` (asked
        after every pass), else wait on the autopilot's transport up to
        `wait_s` and go again. `wait_first` waits before the first pass too
        (the lockstep World steps first; the log feeder reaches its first pass)."""
        kind = pass_kind or (lambda: PassKind.TICK)
        running = running or (lambda: True)
        if wait_first:
            self.autopilot.transport.wait(wait_s)
        while running():
            now = clock()
            self.step(now, kind())
            if after_pass is not None:
                after_pass(now)
            if done():
                return
            self.autopilot.transport.wait(wait_s)

    def step(self, now: float, kind: PassKind = PassKind.TICK) -> None:
        """One pass at `now` (see the module docstring)."""
        self.receive(now)
        if self.before_tick is not None:
            self.before_tick(now)
        if kind is PassKind.TICK:
            self.tick(now)
        elif kind is PassKind.SHUTDOWN:
            self.shutdown(now)

    def receive(self, now: float) -> None:
        """What every link received, decoded, recorded, then handed to the bridge."""
        for port in self.ports:
            packets = [packet for chunk in port.transport.receive() for packet in port.decode(chunk)]
            if self.record is not None:
                for packet in packets:
                    self.record(now, packet.raw, False)
            for packet in packets:
                if packet.message is not None:
                    self._hand_over(packet.message, now, port.role)

    def tick(self, now: float) -> None:
        """The node's tick at `now`: each packet out (and recorded) before it replans."""
        try:
            self.bridge.tick(now, send=lambda raw: self._send(now, raw))
        except Exception as exc:
            if self.contain is None:
                raise
            self.contain("tick", exc)

    def shutdown(self, now: float) -> None:
        """The node stops commanding (hands over to the autopilot's hold,
        tells the operator); its last packets go out and are recorded."""
        try:
            for item in self.node.shutdown(now):
                msg = self.bridge.to_message(item)
                if msg is not None:
                    self._send(now, self.bridge.codec.encode(msg))
        except Exception as exc:
            if self.contain is None:
                raise
            self.contain("shutdown", exc)

    def finish(self, clock: Callable[[], float], *, wait_s: float, timeout_s: float) -> bool:
        """After `shutdown`: keep passing (receive, tick) while the node hands back what
        its guard changed (node.guard.busy: parameters, fence, rally points), at most
        `timeout_s` of `clock`. True if the hand-back finished."""
        start = clock()
        if self.node.guard.busy:
            self.run(clock, wait_s=wait_s, wait_first=True,
                     done=lambda: not self.node.guard.busy or clock() - start >= timeout_s)
        return not self.node.guard.busy

    def close(self) -> None:
        for port in self.ports:
            port.transport.close()

    def _send(self, now: float, raw: bytes) -> None:
        if self.autopilot.transport.send(raw) and self.record is not None:
            self.record(now, raw, True)

    def _hand_over(self, msg: dialect.MAVLink_message, now: float, role: str) -> None:
        try:
            self.bridge.receive_message(msg, now, role)
        except Exception as exc:
            if self.contain is None:
                raise
            self.contain(f"{msg.get_type()} from {role}", exc)
