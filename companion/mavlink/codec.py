"""The pure MAVLink codec: bytes <-> messages of the wildlife dialect, and
messages <-> the plain values the companion's core uses.

No sockets, no clock, no pymavlink globals: a `Codec` wraps its own instance
of the generated `dialect.MAVLink` (file=None) and never raises on received
bytes. It frames packets itself so that one corrupt byte costs one byte, not
the next good packet (pymavlink's robust parser drops a whole frame's worth
of bytes after a bad CRC); what it skips it counts in `stats`.

Translators return a value or a `Rejected(reason)`; builders return message
objects to pass to `Codec.encode`.
"""

from __future__ import annotations

import collections
import logging
import math
from dataclasses import dataclass, field

from companion.core.errors import InvalidInput
from companion.core.frames import GeoOrigin
from companion.mavlink import dialect
from companion.core.telemetry import (
    MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_INVALID, MAV_AUTOPILOT_PX4,
    MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, MAV_MODE_FLAG_SAFETY_ARMED, MAV_TYPE_ONBOARD_CONTROLLER,
    Attitude, CommandAck, ExtendedSysState, GlobalOrigin, GlobalPosition, Heartbeat,
    HomePosition, LandedState, LocalPosition, Rejected, StatusText, px4_modes,
)
from companion.core.messages import AnimalObservation, PositionFrame, Setpoint
from companion.core.species import normalize_name

logger = logging.getLogger(__name__)

MAGIC_V1 = 0xFE
MAGIC_V2 = 0xFD
_MAGICS = (MAGIC_V1, MAGIC_V2)
SIGNING_EPOCH_UNIX_S = 1420070400   # 2015-01-01 00:00 UTC; timestamps tick in 10 us
MAX_ANIMAL_SPEED_M_S = 40.0         # faster than any land animal (cheetah ~ 30 m/s)
MAX_UNKNOWN_CHAIN = 16              # frames of unknown ids checked ahead before trusting one
UNKNOWN_SPECIES = "unknown"          # configs/species.yaml's precautionary row
_NAME_CHARS = frozenset("abcdefghijklmnopqrstuvwxyz0123456789_")

# POSITION_TARGET_TYPEMASK (common.xml, message 84): bits say what to IGNORE.
# X/Y/Z 1/2/4, VX/VY/VZ 8/16/32, AX/AY/AZ 64/128/256, FORCE_SET 512,
# YAW 1024, YAW_RATE 2048. Position-only = 3576, as in the ArduPilot wiki
# (copter-commands-in-guided-mode) and PX4 offboard docs.
TYPEMASK_VX_IGNORE = 8
TYPEMASK_VY_IGNORE = 16
TYPEMASK_VZ_IGNORE = 32
TYPEMASK_ACCEL_IGNORE = 64 | 128 | 256
TYPEMASK_YAW_IGNORE = 1024
TYPEMASK_YAW_RATE_IGNORE = 2048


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

    def __post_init__(self):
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
    stats: collections.Counter = field(default_factory=collections.Counter, init=False)

    def __post_init__(self):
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
            if buf[i] not in _MAGICS:
                j = next_magic(buf, i + 1)
                self._skip(j - i)
                i = j
                continue
            kind, total = probe(buf, i)
            if kind == INCOMPLETE:
                if not _valid_packet_after(buf, i + 1):
                    break                       # wait for the rest of this packet
                kind = BAD_FRAMING              # a real packet starts inside it: this was noise
            elif kind == UNKNOWN and not _plausible_unknown(buf, i, total):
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


# ---- framing (pure functions on a buffer) -------------------------------------

KNOWN, UNKNOWN, INCOMPLETE, BAD_CRC, BAD_FRAMING = "known", "unknown", "incomplete", "bad_crc", "bad_framing"


def next_magic(buf, start: int) -> int:
    """Index of the next MAVLink start byte at or after `start` (len(buf) if none)."""
    hits = [k for k in (buf.find(MAGIC_V1, start), buf.find(MAGIC_V2, start)) if k >= 0]
    return min(hits) if hits else len(buf)


def probe(buf, i: int) -> tuple[str, int]:
    """Classify the frame starting at buf[i] (a start byte) without decoding it:
    (KNOWN | UNKNOWN | INCOMPLETE | BAD_CRC | BAD_FRAMING, frame length).
    KNOWN means our dialect has the id and the CRC (with CRC_EXTRA) matches;
    UNKNOWN ids cannot be CRC-checked. Signatures are not checked here."""
    n = len(buf)
    if n - i < 3:
        return INCOMPLETE, 0
    if buf[i] == MAGIC_V2:
        incompat = buf[i + 2]
        if incompat & ~dialect.MAVLINK_IFLAG_SIGNED:
            return BAD_FRAMING, 0
        header = dialect.HEADER_LEN_V2
        signature = dialect.MAVLINK_SIGNATURE_BLOCK_LEN if incompat else 0
    else:
        header, signature = dialect.HEADER_LEN_V1, 0
    total = header + buf[i + 1] + 2 + signature
    if n - i < total:
        return INCOMPLETE, total
    if header == dialect.HEADER_LEN_V2:
        msg_id = buf[i + 7] | buf[i + 8] << 8 | buf[i + 9] << 16
    else:
        msg_id = buf[i + 5]
    kind = dialect.mavlink_map.get(msg_id)
    if kind is None:
        return UNKNOWN, total
    crc_end = i + total - signature - 2
    crc = dialect.x25crc(bytes(buf[i + 1:crc_end]) + bytes((kind.crc_extra,))).crc
    if crc != buf[crc_end] | buf[crc_end + 1] << 8:
        return BAD_CRC, total
    return KNOWN, total


def split_packets(data: bytes) -> list[bytes]:
    """Split bytes we built ourselves (whole packets, back to back) into one
    bytes object per packet; anything that does not frame is returned as a
    final remainder so nothing is lost."""
    out, i = [], 0
    while i < len(data):
        kind, total = probe(data, i) if data[i] in _MAGICS else (BAD_FRAMING, 0)
        if kind not in (KNOWN, UNKNOWN):
            out.append(bytes(data[i:]))
            break
        out.append(bytes(data[i:i + total]))
        i += total
    return out


def _valid_packet_after(buf, start: int, stop: int | None = None) -> bool:
    """Does a complete, CRC-valid packet start in buf[start:stop]?"""
    stop = len(buf) if stop is None else stop
    j = next_magic(buf, start)
    while j < stop:
        if probe(buf, j)[0] == KNOWN:
            return True
        j = next_magic(buf, j + 1)
    return False


def _plausible_unknown(buf, i: int, total: int) -> bool:
    """An unknown-id frame can't be CRC-checked, so trust its length only if
    it swallows no valid packet and what follows it looks like a stream: the
    end of data, a valid packet, a partial packet at the end, or more unknown
    frames that chain on the same way."""
    if _valid_packet_after(buf, i + 1, i + total):
        return False
    end = i + total
    for _ in range(MAX_UNKNOWN_CHAIN):
        if end >= len(buf):
            return True
        kind, total = probe(buf, end) if buf[end] in _MAGICS else (BAD_FRAMING, 0)
        if kind == KNOWN:
            return True
        if kind == INCOMPLETE:
            return not _valid_packet_after(buf, end + 1)
        if kind != UNKNOWN or _valid_packet_after(buf, end + 1, end + total):
            return False
        end += total
    return True     # that many unknown frames chaining exactly is no accident


def _signing_ticks(unix_s: float) -> int:
    return max(0, int((unix_s - SIGNING_EPOCH_UNIX_S) * 100_000))


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


# ---- ANIMAL_TRACK <-> AnimalObservation -----------------------------------

def animal_track_to_observation(msg, origin: GeoOrigin | None = None, *,
                                received_time_s: float = 0.0,
                                max_speed_m_s: float = MAX_ANIMAL_SPEED_M_S):
    """ANIMAL_TRACK -> AnimalObservation in LOCAL_NED, or Rejected(reason).

    time_s is the message's time_usec in seconds (the sender's clock: UNIX
    time for a real detector), or `received_time_s` when time_usec is 0.
    GLOBAL_INT positions are projected about `origin` (the EKF origin).
    """
    # A garbled species name must not make the animal invisible: it becomes
    # "unknown", which the species table maps to its most cautious row.
    species = normalize_name(msg.species)
    if not species or not all(ch in _NAME_CHARS for ch in species):
        species = UNKNOWN_SPECIES
    floats = {name: getattr(msg, name) for name in
              ("x", "y", "z", "alt", "vx", "vy", "vz", "pos_std", "vel_std", "confidence", "alert_radius")}
    bad = [name for name, v in floats.items() if not math.isfinite(v)]
    if bad:
        return Rejected(f"non-finite {', '.join(bad)}")
    if not 0.0 <= msg.confidence <= 1.0:
        return Rejected(f"confidence {msg.confidence} outside 0..1")
    for name in ("pos_std", "vel_std", "alert_radius"):
        if floats[name] < 0:
            return Rejected(f"negative {name} {floats[name]}")
    speed = math.hypot(msg.vx, msg.vy, msg.vz)
    if speed > max_speed_m_s:
        return Rejected(f"speed {speed:.1f} m/s above {max_speed_m_s} m/s")
    if msg.frame == PositionFrame.LOCAL_NED:
        north, east, down = msg.x, msg.y, msg.z
    elif msg.frame == PositionFrame.GLOBAL_INT:
        if origin is None:
            return Rejected("GLOBAL_INT track but no geo origin known yet")
        if abs(msg.lat) > 900_000_000 or abs(msg.lon) > 1_800_000_000:
            return Rejected(f"lat/lon {msg.lat}, {msg.lon} degE7 out of range")
        north, east, down = origin.to_ned(msg.lat * 1e-7, msg.lon * 1e-7, msg.alt)
    else:
        return Rejected(f"unknown frame {msg.frame} (want LOCAL_NED=1 or GLOBAL_INT=5)")
    time_s = msg.time_usec * 1e-6 if msg.time_usec else received_time_s
    return AnimalObservation(
        time_s=time_s, track_id=msg.track_id, species=species,
        north_m=float(north), east_m=float(east), down_m=float(down),
        v_north_m_s=msg.vx, v_east_m_s=msg.vy, v_down_m_s=msg.vz,
        position_sigma_m=msg.pos_std, velocity_sigma_m_s=msg.vel_std, confidence=msg.confidence,
        alert_radius_override_m=msg.alert_radius if msg.alert_radius > 0 else None,
        lost=bool(msg.flags & dialect.ANIMAL_TRACK_FLAGS_LOST),
        frame=PositionFrame.LOCAL_NED, source_component=msg.get_srcComponent())


def observation_to_animal_track(obs: AnimalObservation, *, frame: PositionFrame | None = None,
                                origin: GeoOrigin | None = None,
                                coasted: bool = False) -> dialect.MAVLink_animal_track_message:
    """AnimalObservation -> ANIMAL_TRACK (what a detector sends).

    `frame` defaults to the observation's own. A LOCAL_NED observation sent
    as GLOBAL_INT is projected about `origin`; a GLOBAL_INT observation
    carries lat/lon degrees in north_m/east_m and AMSL altitude in down_m.
    """
    frame = PositionFrame(obs.frame if frame is None else frame)
    values = (obs.time_s, obs.north_m, obs.east_m, obs.down_m, obs.v_north_m_s, obs.v_east_m_s,
              obs.v_down_m_s, obs.position_sigma_m, obs.velocity_sigma_m_s, obs.confidence)
    if not _finite(*values) or obs.time_s < 0:
        raise InvalidInput("observation", obs, "needs finite values and time_s >= 0")
    species = obs.species.encode("ascii")
    if len(species) > 24:
        raise InvalidInput("species", obs.species, "longer than 24 characters")
    x = y = z = alt = 0.0
    lat = lon = 0
    if frame == PositionFrame.LOCAL_NED:
        if obs.frame != PositionFrame.LOCAL_NED:
            raise InvalidInput("frame", frame, "cannot send a GLOBAL_INT observation as LOCAL_NED")
        x, y, z = obs.north_m, obs.east_m, obs.down_m
    elif obs.frame == PositionFrame.GLOBAL_INT:
        lat, lon, alt = round(obs.north_m * 1e7), round(obs.east_m * 1e7), obs.down_m
    else:
        if origin is None:
            raise InvalidInput("origin", None, "needed to send a LOCAL_NED observation as GLOBAL_INT")
        lat_deg, lon_deg, alt = origin.to_geodetic(obs.north_m, obs.east_m, obs.down_m)
        lat, lon = round(float(lat_deg) * 1e7), round(float(lon_deg) * 1e7)
    flags = (dialect.ANIMAL_TRACK_FLAGS_LOST if obs.lost else 0) | \
            (dialect.ANIMAL_TRACK_FLAGS_COASTED if coasted else 0)
    return dialect.MAVLink_animal_track_message(
        round(obs.time_s * 1e6), obs.track_id, species, int(frame), x, y, z, lat, lon, float(alt),
        obs.v_north_m_s, obs.v_east_m_s, obs.v_down_m_s, obs.position_sigma_m,
        obs.velocity_sigma_m_s, obs.confidence, obs.alert_radius_override_m or 0.0, flags)


# ---- Setpoint -> SET_POSITION_TARGET_LOCAL_NED ----------------------------

def setpoint_type_mask(sp: Setpoint) -> int:
    """Ignore bits for `sp`: position always used, acceleration never,
    each velocity axis / yaw / yaw rate ignored when it is None."""
    mask = TYPEMASK_ACCEL_IGNORE
    mask |= TYPEMASK_VX_IGNORE if sp.v_north_m_s is None else 0
    mask |= TYPEMASK_VY_IGNORE if sp.v_east_m_s is None else 0
    mask |= TYPEMASK_VZ_IGNORE if sp.v_down_m_s is None else 0
    mask |= TYPEMASK_YAW_IGNORE if sp.yaw_rad is None else 0
    mask |= TYPEMASK_YAW_RATE_IGNORE if sp.yaw_rate_rad_s is None else 0
    return mask


def setpoint_to_message(sp: Setpoint, target_system: int, target_component: int = 1):
    """SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED with finite numbers
    in every field: old PX4 dropped the whole message if any field was NaN
    (mavlink_receiver.cpp, values_finite check), so ignored fields carry 0."""
    values = [sp.north_m, sp.east_m, sp.down_m, sp.v_north_m_s, sp.v_east_m_s, sp.v_down_m_s,
              sp.yaw_rad, sp.yaw_rate_rad_s]
    values = [0.0 if v is None else float(v) for v in values]
    if not _finite(*values, sp.time_s):
        raise InvalidInput("setpoint", sp, "non-finite value")
    n, e, d, vn, ve, vd, yaw, yaw_rate = values
    time_boot_ms = int(sp.time_s * 1000) & 0xFFFFFFFF
    return dialect.MAVLink_set_position_target_local_ned_message(
        time_boot_ms, target_system, target_component, dialect.MAV_FRAME_LOCAL_NED,
        setpoint_type_mask(sp), n, e, d, vn, ve, vd, 0.0, 0.0, 0.0, yaw, yaw_rate)


# ---- telemetry -> values --------------------------------------------------

def heartbeat_from(msg) -> Heartbeat:
    px4_main = px4_sub = copter = None
    if msg.autopilot == MAV_AUTOPILOT_PX4:
        px4_main, px4_sub = px4_modes(msg.custom_mode)
    elif msg.autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA:
        copter = msg.custom_mode
    return Heartbeat(
        system_id=msg.get_srcSystem(), component_id=msg.get_srcComponent(),
        autopilot=msg.autopilot, vehicle_type=msg.type, base_mode=msg.base_mode,
        custom_mode=msg.custom_mode, system_status=msg.system_status,
        armed=bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED),
        px4_main_mode=px4_main, px4_sub_mode=px4_sub, copter_mode=copter)


def local_position_from(msg):
    values = (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz)
    if not _finite(*values):
        return Rejected("non-finite LOCAL_POSITION_NED")
    return LocalPosition(msg.time_boot_ms / 1000.0, *values)


def global_position_from(msg) -> GlobalPosition:
    return GlobalPosition(msg.time_boot_ms / 1000.0, msg.lat * 1e-7, msg.lon * 1e-7,
                          msg.alt / 1000.0, msg.relative_alt / 1000.0,
                          msg.vx / 100.0, msg.vy / 100.0, msg.vz / 100.0)


def attitude_from(msg):
    values = (msg.roll, msg.pitch, msg.yaw, msg.yawspeed)
    if not _finite(*values):
        return Rejected("non-finite ATTITUDE")
    return Attitude(msg.time_boot_ms / 1000.0, *values)


def extended_sys_state_from(msg) -> ExtendedSysState:
    try:
        landed = LandedState(msg.landed_state)
    except ValueError:
        landed = LandedState.UNDEFINED
    return ExtendedSysState(landed, msg.vtol_state)


def _lat_lon_out_of_range(kind: str, lat_e7: int, lon_e7: int) -> Rejected | None:
    """A corrupt or hostile origin must not become the frame every track and
    waypoint is projected about: |lat| <= 90 deg, |lon| <= 180 deg (degE7)."""
    if abs(lat_e7) > 900_000_000 or abs(lon_e7) > 1_800_000_000:
        return Rejected(f"{kind} lat/lon {lat_e7}, {lon_e7} degE7 out of range "
                        "(|lat| <= 90, |lon| <= 180 degrees)")
    return None


def global_origin_from(msg):
    if msg.latitude == 0 and msg.longitude == 0:
        return Rejected("GPS_GLOBAL_ORIGIN at 0, 0: origin not set")
    bad = _lat_lon_out_of_range("GPS_GLOBAL_ORIGIN", msg.latitude, msg.longitude)
    if bad is not None:
        return bad
    return GlobalOrigin(GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0))


def home_position_from(msg):
    if not _finite(msg.x, msg.y, msg.z):
        return Rejected("non-finite HOME_POSITION x/y/z")
    bad = _lat_lon_out_of_range("HOME_POSITION", msg.latitude, msg.longitude)
    if bad is not None:
        return bad
    home = GeoOrigin(msg.latitude * 1e-7, msg.longitude * 1e-7, msg.altitude / 1000.0)
    return HomePosition(home, msg.x, msg.y, msg.z)


def command_ack_from(msg) -> CommandAck:
    return CommandAck(msg.command, msg.result, msg.target_system, msg.target_component,
                      msg.progress, msg.result_param2)


def statustext_from(msg) -> StatusText:
    return StatusText(msg.severity, msg.text, msg.id, msg.chunk_seq)


_TRANSLATORS = {
    "HEARTBEAT": heartbeat_from,
    "LOCAL_POSITION_NED": local_position_from,
    "GLOBAL_POSITION_INT": global_position_from,
    "ATTITUDE": attitude_from,
    "EXTENDED_SYS_STATE": extended_sys_state_from,
    "GPS_GLOBAL_ORIGIN": global_origin_from,
    "HOME_POSITION": home_position_from,
    "COMMAND_ACK": command_ack_from,
    "STATUSTEXT": statustext_from,
}


def translate(msg, origin: GeoOrigin | None = None, *, received_time_s: float = 0.0):
    """Any message -> its value, a Rejected, or None if the core has no use for it."""
    kind = msg.get_type()
    if kind == "ANIMAL_TRACK":
        return animal_track_to_observation(msg, origin, received_time_s=received_time_s)
    translator = _TRANSLATORS.get(kind)
    return None if translator is None else translator(msg)


# ---- command builders -----------------------------------------------------

def command_long(target_system: int, target_component: int, command: int, *params: float,
                 confirmation: int = 0):
    """COMMAND_LONG with up to 7 params (missing ones are 0)."""
    if len(params) > 7:
        raise InvalidInput("params", params, "COMMAND_LONG has 7 params")
    p = [float(v) for v in params] + [0.0] * (7 - len(params))
    return dialect.MAVLink_command_long_message(target_system, target_component, command,
                                                confirmation, *p)


def set_message_interval(target_system: int, target_component: int, message_id: int,
                         rate_hz: float):
    """MAV_CMD_SET_MESSAGE_INTERVAL (511): param1 message id, param2 interval
    in us; -1 disables (common.xml). rate_hz 0 disables the stream."""
    if rate_hz < 0 or not math.isfinite(rate_hz):
        raise InvalidInput("rate_hz", rate_hz, "must be >= 0")
    interval_us = -1.0 if rate_hz == 0 else 1e6 / rate_hz
    return command_long(target_system, target_component, dialect.MAV_CMD_SET_MESSAGE_INTERVAL,
                        message_id, interval_us)


def request_message(target_system: int, target_component: int, message_id: int):
    """MAV_CMD_REQUEST_MESSAGE (512): one instance of `message_id`."""
    return command_long(target_system, target_component, dialect.MAV_CMD_REQUEST_MESSAGE, message_id)


def do_set_mode_px4(target_system: int, target_component: int, main: int, sub: int = 0):
    """MAV_CMD_DO_SET_MODE (176): param1 MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    param2 custom main mode, param3 sub mode (common.xml; PX4
    mavlink_receiver.cpp maps SET_MODE to the same params; pymavlink
    set_mode_px4 sends (1, 6, 0) for OFFBOARD)."""
    return command_long(target_system, target_component, dialect.MAV_CMD_DO_SET_MODE,
                        MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, main, sub)


def do_set_mode_ardupilot(target_system: int, target_component: int, custom_mode: int):
    """MAV_CMD_DO_SET_MODE with param2 the Copter mode number (as pymavlink's
    set_mode_apm sends it)."""
    return command_long(target_system, target_component, dialect.MAV_CMD_DO_SET_MODE,
                        MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, custom_mode)


def arm(target_system: int, target_component: int = 1, *, force: bool = False):
    """MAV_CMD_COMPONENT_ARM_DISARM (400): param1 1, param2 21196 forces."""
    return command_long(target_system, target_component, dialect.MAV_CMD_COMPONENT_ARM_DISARM,
                        1, 21196 if force else 0)


def disarm(target_system: int, target_component: int = 1, *, force: bool = False):
    return command_long(target_system, target_component, dialect.MAV_CMD_COMPONENT_ARM_DISARM,
                        0, 21196 if force else 0)


def nav_takeoff(target_system: int, target_component: int, altitude_m: float):
    """MAV_CMD_NAV_TAKEOFF (22), altitude in param7.

    The flavors read param7 differently: ArduPilot Copter as metres above
    home, PX4 multicopter as AMSL metres (PX4 issue #4705; summary table in
    mavlink/mavlink PR #2516). Yaw/lat/lon (params 4-6) are NaN = "current",
    as common.xml documents for yaw and PX4 uses for position.
    """
    if not math.isfinite(altitude_m):
        raise InvalidInput("altitude_m", altitude_m, "must be finite")
    nan = math.nan
    return command_long(target_system, target_component, dialect.MAV_CMD_NAV_TAKEOFF,
                        0, 0, 0, nan, nan, nan, altitude_m)


def heartbeat_onboard_controller(system_status: int = dialect.MAV_STATE_ACTIVE):
    """Our own HEARTBEAT: MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID
    ("no valid autopilot, e.g. a GCS or other MAVLink component", minimal.xml)."""
    return dialect.MAVLink_heartbeat_message(MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID,
                                             0, 0, system_status, 3)


def statustext(text: str, severity: int = dialect.MAV_SEVERITY_INFO):
    """STATUSTEXT for the operator (50 characters max; longer text is cut)."""
    raw = text.encode("ascii", errors="replace")[:50]
    return dialect.MAVLink_statustext_message(severity, raw, 0, 0)
