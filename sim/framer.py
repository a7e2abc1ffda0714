"""MAVLink 2 framing of the SITL's own messages (sim.world's endpoints):
byte-identical to pymavlink's `msg.pack()`, several times cheaper."""

from __future__ import annotations

import operator
import struct

from companion.mavlink import dialect
from companion.mavlink.codec import Codec
from sim.autopilot.streams import Fields

_HEADER_V2 = struct.Struct("<BBBBBBBHB")


class Framer:
    """MAVLink 2 framing of the sim's own messages, byte-identical to
    pymavlink's `msg.pack()` (trailing-zero truncation, CRC with CRC_EXTRA)
    but several times cheaper: the payload is packed once per message however
    many endpoints it goes to, and the CRC is fastcrc's C MCRF4XX. Falls back
    to pymavlink when fastcrc is missing or a message has a field it cannot pack."""

    _specs: dict = {}
    _field_specs: dict = {}

    def __init__(self, system_id: int, component_id: int):
        self.system_id, self.component_id = system_id, component_id
        self.seq = 0
        self._fallback = Codec(system_id, component_id)

    @classmethod
    def payload(cls, msg) -> tuple[bytes, int, int] | None:
        spec = cls._specs.get(type(msg))
        if spec is None:
            spec = cls._specs[type(msg)] = cls._spec(type(msg))
        getter, flatten, single = spec
        try:
            values = getter(msg)
            if single:
                values = (values,)
            if flatten:
                flat = []
                for value, is_array in zip(values, flatten):
                    if is_array:
                        flat.extend(value)
                    else:
                        flat.append(value)
                values = flat
            payload = msg.unpacker.pack(*values)
        except (struct.error, TypeError):
            return None
        return payload.rstrip(b"\x00") or payload[:1], msg.crc_extra, msg.get_msgId()

    @classmethod
    def payload_of_fields(cls, fields: Fields) -> tuple[bytes, int, int] | None:
        """payload() of `fields.build()`, from the constructor arguments without
        building the object: the wire order is a fixed permutation of them."""
        spec = cls._field_specs.get(fields.cls)
        if spec is None:
            spec = cls._field_specs[fields.cls] = cls._fields_spec(fields.cls)
        if spec is False:
            return None          # arrays or strings: build the object
        reorder, pack, crc_extra, msg_id = spec
        try:
            payload = pack(*(reorder(fields.values) if reorder is not None else fields.values))
        except (struct.error, TypeError):
            return None
        return payload.rstrip(b"\x00") or payload[:1], crc_extra, msg_id

    @staticmethod
    def _fields_spec(cls_):
        if any(cls_.array_lengths):
            return False
        names = list(cls_.fieldnames)
        order = [names.index(name) for name in cls_.ordered_fieldnames]
        reorder = None if order == list(range(len(order))) else operator.itemgetter(*order)
        if reorder is not None and len(order) == 1:
            return False
        return reorder, cls_.unpacker.pack, cls_.crc_extra, cls_.id

    @staticmethod
    def _spec(cls_):
        names = cls_.ordered_fieldnames
        types = dict(zip(cls_.fieldnames, cls_.fieldtypes))
        lengths = cls_.array_lengths
        arrays = [length > 0 and types[name] != "char" for name, length in zip(names, lengths)]
        # strings are packed from the generated `_<name>_raw` bytes, as pymavlink's pack() does
        attrs = [f"_{name}_raw" if types[name] == "char" and length > 0 else name
                 for name, length in zip(names, lengths)]
        return operator.attrgetter(*attrs), (arrays if any(arrays) else None), len(names) == 1

    def frame(self, msg, packed) -> bytes:
        if packed is None or dialect.mcrf4xx is None:
            self._fallback._mav.seq = self.seq
            data = self._fallback.encode(msg)
            self.seq = (self.seq + 1) % 256
            return data
        payload, crc_extra, msg_id = packed
        header = _HEADER_V2.pack(253, len(payload), 0, 0, self.seq, self.system_id, self.component_id,
                                 msg_id & 0xFFFF, msg_id >> 16)
        self.seq = (self.seq + 1) % 256
        body = header + payload
        crc = dialect.mcrf4xx(body[1:] + bytes((crc_extra,)), 0xFFFF)
        return body + bytes((crc & 0xFF, crc >> 8))
