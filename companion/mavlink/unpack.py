"""A MAVLink payload -> its message object, as pymavlink's `MAVLink.decode` builds it.

`Codec` frames and CRC-checks every received packet itself
(companion.mavlink.framing.probe) before it decodes; pymavlink's decode
would parse the header again and compute the CRC a second time, in Python
around the C CRC. `message_from_frame` does what is left for an unsigned
MAVLink 2 frame that probe() found KNOWN: unpack the zero-padded payload,
put the fields in declaration order, cut strings at their NULs, build the
message and its header -- field for field the object pymavlink's decode
returns (tests/mavlink/test_unpack.py compares them over every message of
a lockstep flight). `message_from_payload` is the same without a frame: the
lockstep runner's direct mode (companion.app.lockstep) hands the node what
the sim packed, with the same float32 rounding as the wire.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any

from companion.mavlink import dialect

# per message class: (unpacker.unpack, unpacker.size, reorder or None, post-processing or None)
_Spec = tuple[Callable[[bytes | bytearray], tuple[Any, ...]], int,
              Callable[[tuple[Any, ...]], tuple[Any, ...]] | None, Callable[[Any], list[Any]] | None]
_MessageType = type[dialect.MAVLink_message]
_specs: dict[_MessageType, _Spec] = {}


def _spec(msgtype: _MessageType) -> _Spec:
    order_map, len_map = msgtype.orders, msgtype.lengths
    unpacker = msgtype.unpacker
    post: Callable[[Any], list[Any]] | None = None
    reorder = None
    has_strings = any(t == "char" for t in msgtype.fieldtypes)
    if sum(len_map) == len(len_map):
        if order_map != list(range(len(order_map))):
            reorder = operator.itemgetter(*order_map) if len(order_map) > 1 else (lambda t: (t[order_map[0]],))
        if has_strings:
            post = _strip_strings
    else:
        def arrays(t: tuple[Any, ...]) -> list[Any]:      # pymavlink's loop, verbatim
            out: list[Any] = []
            for order in order_map:
                length = len_map[order]
                tip = sum(len_map[:order])
                value = t[tip]
                out.append(value if length == 1 or isinstance(value, bytes) else list(t[tip:tip + length]))
            return _strip_strings(out)
        post = arrays
    spec = (unpacker.unpack, unpacker.size, reorder, post)
    _specs[msgtype] = spec
    return spec


def _strip_strings(values: Any) -> list[Any]:
    out = list(values)
    for i, value in enumerate(out):
        if isinstance(value, bytes):
            out[i] = value.rstrip(b"\x00")
    return out


def fields_of(msgtype: _MessageType, payload: bytes | bytearray) -> Any:
    """The constructor arguments of `msgtype` from a (possibly truncated) payload."""
    spec = _specs.get(msgtype)
    if spec is None:
        spec = _spec(msgtype)
    unpack, size, reorder, post = spec
    if len(payload) < size:
        payload = bytes(payload) + bytes(size - len(payload))
    elif len(payload) > size:
        payload = payload[:size]
    t = unpack(payload)
    if reorder is not None:
        t = reorder(t)
    return post(t) if post is not None else t


def message_from_payload(msg_id: int, payload: bytes, system_id: int, component_id: int,
                         seq: int = 0) -> dialect.MAVLink_message:
    """The message a receiver decodes from `payload` sent by (system_id,
    component_id); raises KeyError for an id outside the dialect and what the
    message's constructor raises for values it refuses."""
    msgtype = dialect.mavlink_map[msg_id]
    m = msgtype(*fields_of(msgtype, payload))
    m._header = dialect.MAVLink_header(msg_id, 0, 0, len(payload), seq, system_id, component_id)
    return m


def message_from_frame(frame: bytes) -> dialect.MAVLink_message:
    """pymavlink's `MAVLink.decode(bytearray(frame))` of an unsigned MAVLink 2
    frame whose length, id and CRC probe() has checked (no signing set up)."""
    msg_id = frame[7] | frame[8] << 8 | frame[9] << 16
    msgtype = dialect.mavlink_map[msg_id]
    msgbuf = bytearray(frame)
    m = msgtype(*fields_of(msgtype, msgbuf[10:-2]))
    m._msgbuf = msgbuf
    m._payload = msgbuf[6:-2]       # sic: pymavlink slices from 6 for MAVLink 2 as well
    m._crc = frame[-2] | frame[-1] << 8
    m._header = dialect.MAVLink_header(msg_id, frame[2], frame[3], frame[1], frame[4], frame[5], frame[6])
    return m
