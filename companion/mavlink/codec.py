"""The pure MAVLink codec: bytes <-> messages of the wildlife dialect.

No sockets, no clock, no pymavlink globals: a `Codec` wraps its own instance
of the generated `dialect.MAVLink` (file=None) and never raises on received
bytes. It frames packets itself (companion.mavlink.framing) so that one
corrupt byte costs one byte, not the next good packet (pymavlink's robust
parser drops a whole frame's worth of bytes after a bad CRC); what it skips
it counts in `stats`. MAVLink 2 signing is set up from `Signing`.

Messages <-> the plain values the core uses live beside it:
companion.mavlink.inbound (translators: a value or a `Rejected(reason)`)
and companion.mavlink.outbound (builders of messages to pass to
`Codec.encode`). Callers that reach the whole boundary as one namespace
(`codec.translate`, `codec.setpoint_to_message`, `codec.probe`, ...) find
those names re-exported here.
"""

from __future__ import annotations

import collections
import logging
from dataclasses import dataclass, field

from companion.core.errors import InvalidInput
from companion.mavlink import dialect

# Re-exported: what callers reach as `codec.<name>` (see the module docstring).
from companion.mavlink.framing import (  # noqa: F401
    BAD_CRC,
    BAD_FRAMING,
    INCOMPLETE,
    KNOWN,
    MAGIC_V1,
    MAGIC_V2,
    MAGICS,
    UNKNOWN,
    next_magic,
    plausible_unknown,
    probe,
    split_packets,
    valid_packet_after,
)
from companion.mavlink.inbound import animal_track_to_observation, translate  # noqa: F401
from companion.mavlink.outbound import (  # noqa: F401
    arm,
    command_long,
    disarm,
    do_set_mode_ardupilot,
    do_set_mode_px4,
    heartbeat_onboard_controller,
    nav_takeoff,
    observation_to_animal_track,
    set_message_interval,
    setpoint_to_message,
    setpoint_type_mask,
    statustext,
)
from companion.mavlink.unpack import message_from_frame

__all__ = [
    "Codec", "Packet", "Signing",
    # companion.mavlink.framing
    "BAD_CRC", "BAD_FRAMING", "INCOMPLETE", "KNOWN", "MAGIC_V1", "MAGIC_V2", "MAGICS", "UNKNOWN", "next_magic",
    "plausible_unknown", "probe", "split_packets", "valid_packet_after",
    # companion.mavlink.inbound / outbound
    "animal_track_to_observation", "translate",
    "arm", "command_long", "disarm", "do_set_mode_ardupilot", "do_set_mode_px4", "heartbeat_onboard_controller",
    "nav_takeoff", "observation_to_animal_track", "set_message_interval", "setpoint_to_message",
    "setpoint_type_mask", "statustext",
]

logger = logging.getLogger(__name__)

SIGNING_EPOCH_UNIX_S = 1420070400   # 2015-01-01 00:00 UTC; timestamps tick in 10 us


@dataclass(frozen=True)
class Signing:
    """MAVLink 2 signing setup (https://mavlink.io/en/guide/message_signing.html).

    `initial_unix_s` is the wall-clock time at start (the codec has no clock):
    receivers reject a new stream whose timestamp is > 1 min behind theirs.
    Unsigned packets are accepted only if `accept_unsigned`, or for the ids in
    `unsigned_allowlist` (radios inject RADIO_STATUS unsigned; PX4 allows the
    same). A signed packet with a wrong signature is always rejected.
    """
    key: bytes
    initial_unix_s: float
    link_id: int = 0
    accept_unsigned: bool = False
    sign_outgoing: bool = True
    unsigned_allowlist: frozenset[int] = frozenset({dialect.MAVLINK_MSG_ID_RADIO_STATUS})

    def __post_init__(self) -> None:
        if len(self.key) != 32:
            raise InvalidInput("signing.key", f"{len(self.key)} bytes", "must be 32 bytes")
        if not 0 <= self.link_id <= 255:
            raise InvalidInput("signing.link_id", self.link_id, "must be 0..255")


@dataclass(frozen=True)
class Packet:
    """One well-framed packet as received: its exact bytes and, when our
    dialect knows the id, the decoded message (None for unknown ids)."""
    raw: bytes
    message: dialect.MAVLink_message | None


@dataclass
class Codec:
    system_id: int
    component_id: int
    signing: Signing | None = None
    stats: collections.Counter[str] = field(default_factory=collections.Counter, init=False)

    def __post_init__(self) -> None:
        self._mav = dialect.MAVLink(None, srcSystem=self.system_id, srcComponent=self.component_id)
        self._buf = bytearray()
        self._in_sync = True
        if self.signing is not None:
            s = self._mav.signing
            s.secret_key = bytes(self.signing.key)
            s.link_id = self.signing.link_id
            s.sign_outgoing = self.signing.sign_outgoing
            s.timestamp = _signing_ticks(self.signing.initial_unix_s)
            allow, allowlist = self.signing.accept_unsigned, self.signing.unsigned_allowlist
            s.allow_unsigned_callback = lambda _mav, msg_id: allow or msg_id in allowlist

    # ---- outgoing -------------------------------------------------------
    def encode(self, msg: dialect.MAVLink_message) -> bytes:
        """Pack `msg` as MAVLink 2 from our system/component, next sequence number."""
        buf = bytes(msg.pack(self._mav))
        self._mav.seq = (self._mav.seq + 1) % 256
        self.stats["sent"] += 1
        return buf

    def advance_signing_clock(self, now_unix_s: float) -> None:
        """Keep outgoing signature timestamps near wall time (call ~1 Hz)."""
        if self.signing is not None:
            self._mav.signing.timestamp = max(self._mav.signing.timestamp, _signing_ticks(now_unix_s))

    # ---- incoming -------------------------------------------------------
    def decode(self, data: bytes) -> list[dialect.MAVLink_message]:
        """Messages of our dialect found in `data` (plus any partial packet
        left from the previous call). Never raises; see `stats`."""
        return [p.message for p in self.decode_packets(data) if p.message is not None]

    def decode_packets(self, data: bytes) -> list[Packet]:
        """Every accepted, well-framed packet in `data`, unknown ids included."""
        buf = self._buf
        buf += data
        out: list[Packet] = []
        i, n = 0, len(buf)
        while i < n:
            if buf[i] not in MAGICS:
                j = next_magic(buf, i + 1)
                self._skip(j - i)
                i = j
                continue
            kind, total = probe(buf, i)
            if kind == INCOMPLETE:
                if not valid_packet_after(buf, i + 1):
                    break                       # wait for the rest of this packet
                kind = BAD_FRAMING              # a real packet starts inside it: this was noise
            elif kind == UNKNOWN and not plausible_unknown(buf, i, total):
                kind = BAD_FRAMING
            if kind in (BAD_CRC, BAD_FRAMING):
                self.stats["bad_crc" if kind == BAD_CRC else "malformed"] += 1
                self._skip(1)
                i += 1
                continue
            packet = self._accept(bytes(buf[i:i + total]), kind)
            i += total
            self._in_sync = True
            if packet is not None:
                out.append(packet)
        del buf[:i]
        return out

    def decode_frame(self, frame: bytes) -> Packet | None:
        """Decode one whole frame that probe() found KNOWN (used by the tlog
        reader, which frames by record); None if it is rejected."""
        return self._accept(bytes(frame), KNOWN)

    def _accept(self, frame: bytes, kind: str) -> Packet | None:
        """Decode a frame whose framing and CRC already check out."""
        if kind == UNKNOWN:
            self.stats["unknown"] += 1
            return Packet(frame, None)
        signed = frame[0] == MAGIC_V2 and frame[2] & dialect.MAVLINK_IFLAG_SIGNED
        if self.signing is None and frame[0] == MAGIC_V2 and not signed and kind == KNOWN:
            # probe() checked the CRC: skip pymavlink's header parse and second CRC
            try:
                msg = message_from_frame(frame)
            except Exception as err:    # a payload the message class refuses
                logger.debug("undecodable frame: %s", err)
                self.stats["malformed"] += 1
                return None
            self.stats["packets"] += 1
            return Packet(frame, msg)
        try:
            msg = self._mav.decode(bytearray(frame))
        except dialect.MAVError as err:
            if "signature" in str(err.message):
                self.stats["bad_signature" if signed else "unsigned_rejected"] += 1
            else:
                self.stats["malformed"] += 1
            return None
        except Exception as err:  # a hostile payload must never kill the daemon
            logger.debug("undecodable frame: %s", err)
            self.stats["malformed"] += 1
            return None
        if signed and self.signing is not None and not msg._signed:
            self.stats["bad_signature"] += 1    # pymavlink would let it pass as "unsigned"
            return None
        self.stats["packets"] += 1
        return Packet(frame, msg)

    def _skip(self, count: int) -> None:
        if self._in_sync:
            self.stats["corrupt_chunks"] += 1
            self._in_sync = False
        self.stats["skipped_bytes"] += count


def _signing_ticks(unix_s: float) -> int:
    return max(0, int((unix_s - SIGNING_EPOCH_UNIX_S) * 100_000))
