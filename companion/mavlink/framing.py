"""MAVLink framing: pure functions on a byte buffer.

They find where packets start, classify a frame without decoding it
(length, known id, CRC with CRC_EXTRA) and decide whether an unknown-id
frame can be trusted. `Codec` (companion.mavlink.codec) frames received
bytes with them so that one corrupt byte costs one byte, not the next good
packet; the tlog readers frame records with them too.
"""

from __future__ import annotations

from companion.mavlink import dialect

FrameBuffer = bytes | bytearray      # what framing reads: received bytes or the codec's buffer

MAGIC_V1 = 0xFE
MAGIC_V2 = 0xFD
MAGICS = (MAGIC_V1, MAGIC_V2)
MAX_UNKNOWN_CHAIN = 16              # frames of unknown ids checked ahead before trusting one

KNOWN, UNKNOWN, INCOMPLETE, BAD_CRC, BAD_FRAMING = "known", "unknown", "incomplete", "bad_crc", "bad_framing"


def next_magic(buf: FrameBuffer, start: int) -> int:
    """Index of the next MAVLink start byte at or after `start` (len(buf) if none)."""
    hits = [k for k in (buf.find(MAGIC_V1, start), buf.find(MAGIC_V2, start)) if k >= 0]
    return min(hits) if hits else len(buf)


def probe(buf: FrameBuffer, i: int) -> tuple[str, int]:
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
        kind, total = probe(data, i) if data[i] in MAGICS else (BAD_FRAMING, 0)
        if kind not in (KNOWN, UNKNOWN):
            out.append(bytes(data[i:]))
            break
        out.append(bytes(data[i:i + total]))
        i += total
    return out


def valid_packet_after(buf: FrameBuffer, start: int, stop: int | None = None) -> bool:
    """Does a complete, CRC-valid packet start in buf[start:stop]?"""
    stop = len(buf) if stop is None else stop
    j = next_magic(buf, start)
    while j < stop:
        if probe(buf, j)[0] == KNOWN:
            return True
        j = next_magic(buf, j + 1)
    return False


def plausible_unknown(buf: FrameBuffer, i: int, total: int) -> bool:
    """An unknown-id frame can't be CRC-checked, so trust its length only if
    it swallows no valid packet and what follows it looks like a stream: the
    end of data, a valid packet, a partial packet at the end, or more unknown
    frames that chain on the same way."""
    if valid_packet_after(buf, i + 1, i + total):
        return False
    end = i + total
    for _ in range(MAX_UNKNOWN_CHAIN):
        if end >= len(buf):
            return True
        kind, total = probe(buf, end) if buf[end] in MAGICS else (BAD_FRAMING, 0)
        if kind == KNOWN:
            return True
        if kind == INCOMPLETE:
            return not valid_packet_after(buf, end + 1)
        if kind != UNKNOWN or valid_packet_after(buf, end + 1, end + total):
            return False
        end += total
    return True     # that many unknown frames chaining exactly is no accident
