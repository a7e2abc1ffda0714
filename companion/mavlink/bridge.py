"""The companion between bytes and the pure node: decode -> translate ->
node.handle, and node.tick -> encode. No sockets and no clock: the daemon,
replay and lockstep tests all drive a `CompanionBridge` with their own time.

Every packet in and out can be handed to a recorder (`on_packet(time_s,
raw_bytes, outgoing)`), so a .tlog holds exactly what crossed the wire.
"""

from __future__ import annotations

import logging
from typing import Callable

from companion.mavlink import codec as mav
from companion.mavlink.codec import Codec
from companion.core.telemetry import Rejected
from companion.core.messages import Command, OperatorText, OwnHeartbeat, Setpoint
from companion.core.node import Node

log = logging.getLogger(__name__)

PacketSink = Callable[[float, bytes, bool], None]


class CompanionBridge:
    def __init__(self, node: Node, codec: Codec | None = None, on_packet: PacketSink | None = None) -> None:
        link = node.config.link
        self.node = node
        self.codec = codec or Codec(link.system_id, link.component_id)
        self.on_packet = on_packet

    def receive(self, data: bytes, now: float, link: str = "autopilot") -> None:
        """Bytes from one link (a UDP datagram, a serial read)."""
        for packet in self.codec.decode_packets(data):
            if self.on_packet is not None:
                self.on_packet(now, packet.raw, False)
            if packet.message is not None:
                self.receive_message(packet.message, now, link)

    def receive_message(self, msg, now: float, link: str = "autopilot") -> None:
        """One decoded message (replay feeds recorded ones here)."""
        kind = msg.get_type()
        if link != "autopilot" and kind != "ANIMAL_TRACK":
            return          # detector links carry tracks only
        source = (msg.get_srcSystem(), msg.get_srcComponent())
        value = mav.translate(msg, self.node.origin, received_time_s=now)
        if isinstance(value, Rejected):
            self.node.handle_rejected(kind, f"from {source}: {value.reason}", now)
            return
        self.node.handle(value, now, source)

    def tick(self, now: float, send: Callable[[bytes], None] | None = None) -> list[bytes]:
        """Encoded packets the node wants sent at `now`. With `send`, each goes
        out before the node replans (Node.replan_if_due), so a plan never
        delays a setpoint; without it the caller sends the returned packets."""
        out = []
        for item in self.node.tick(now):
            msg = self.to_message(item)
            if msg is None:
                continue
            raw = self.codec.encode(msg)
            if self.on_packet is not None:
                self.on_packet(now, raw, True)
            if send is not None:
                send(raw)
            out.append(raw)
        self.node.replan_if_due(now)
        return out

    def to_message(self, item):
        """A node output value -> the MAVLink message that carries it."""
        target = self.node.autopilot or (self.node.config.link.system_id,
                                         self.node.config.link.autopilot_component_id)
        if isinstance(item, Setpoint):
            return mav.setpoint_to_message(item, target[0], target[1])
        if isinstance(item, Command):
            return mav.command_long(target[0], item.target_component, item.command, *item.params)
        if isinstance(item, OperatorText):
            return mav.statustext(item.text, item.severity)
        if isinstance(item, OwnHeartbeat):
            return mav.heartbeat_onboard_controller(item.system_status)
        log.error("node produced %r, which has no MAVLink form", item)
        return None
