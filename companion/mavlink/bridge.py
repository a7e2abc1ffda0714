"""The companion between MAVLink messages and the pure node: translate ->
node.handle, and node.tick -> encode. No sockets, no clock and no decoding:
companion.mavlink.driver decodes what each link received and drives a
`CompanionBridge` at the daemon's, the replay's or the lockstep sim's time.
"""

from __future__ import annotations

import logging
from collections.abc import Callable

from companion.core.messages import Command, NodeOutput, OperatorText, OwnHeartbeat, Setpoint
from companion.core.node import Node
from companion.core.protocol import PROTOCOL_OUT
from companion.core.telemetry import Rejected
from companion.mavlink import codec as mav
from companion.mavlink import dialect
from companion.mavlink.codec import Codec
from companion.mavlink.protocol_codec import to_message as protocol_message

log = logging.getLogger(__name__)


class CompanionBridge:
    """`codec` encodes what the node sends (our system and component ids,
    sequence numbers, signing); it is also the autopilot link's decoder, so
    one codec serves that link both ways."""

    def __init__(self, node: Node, codec: Codec | None = None) -> None:
        link = node.config.link
        self.node = node
        self.codec = codec or Codec(link.system_id, link.component_id)

    def receive_message(self, msg: dialect.MAVLink_message, now: float, link: str = "autopilot") -> None:
        """One decoded message from the autopilot or a detector link."""
        kind = msg.get_type()
        if link != "autopilot" and kind != "ANIMAL_TRACK":
            return          # detector links carry tracks only
        source = (msg.get_srcSystem(), msg.get_srcComponent())
        value = mav.translate(msg, self.node.origin, received_time_s=now)
        if isinstance(value, Rejected):
            self.node.handle_rejected(kind, f"from {source}: {value.reason}", now)
            return
        self.node.handle(value, now, source)

    def tick(self, now: float, send: Callable[[bytes], None]) -> None:
        """The packets the node wants sent at `now`, encoded; each goes to
        `send` before the node replans (Node.replan_if_due), so a plan never
        delays a setpoint."""
        for item in self.node.tick(now):
            msg = self.to_message(item)
            if msg is not None:
                send(self.codec.encode(msg))
        self.node.replan_if_due(now)

    def to_message(self, item: NodeOutput) -> dialect.MAVLink_message | None:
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
        if isinstance(item, PROTOCOL_OUT):      # parameters, fence and rally (core.autopilot_guard)
            return protocol_message(item, target[0], target[1])
        log.error("node produced %r, which has no MAVLink form", item)
        return None
