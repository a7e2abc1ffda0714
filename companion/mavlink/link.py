"""A MAVLink link: the only companion module that touches pymavlink's
connection layer (mavutil).

mavutil opens the transport from a connection string; its own parser and
process-wide dialect are never used. Raw bytes go from `mavfile.recv()` into
our `Codec` (wildlife dialect, MAVLink 2) and from the codec to
`mavfile.write()`.

Connection strings are pymavlink's:
  udpin:0.0.0.0:14540    listen; replies go to every peer heard from
                         (mavutil keeps a client set; with one autopilot that
                         is the last sender)
  udpout:127.0.0.1:14580 send to a fixed address, read the replies
  tcp:127.0.0.1:5760     connect to a TCP server
  /dev/ttyAMA0,921600    serial device and baud rate (needs pyserial)
"""

from __future__ import annotations

import logging
import select
import time
from typing import Callable

from pymavlink import mavutil

from companion.core.errors import CompanionError
from companion.mavlink.codec import Codec, Packet, split_packets

logger = logging.getLogger(__name__)

READ_SIZE = 65535        # a whole UDP datagram, or that much of a stream
MAX_READS_PER_CALL = 256  # bound the work of one receive() on a flooded link


class LinkError(CompanionError):
    """A connection string that cannot be opened, or a transport that died."""

    def __init__(self, connection: str, why: str) -> None:
        super().__init__(f"{connection}: {why}")
        self.connection = connection
        self.why = why


def open_transport(connection: str, system_id: int, component_id: int):
    """Open a pymavlink mavfile for `connection` (see the module docstring)."""
    device, baud = connection, 115200
    is_serial = "," in connection and not connection.startswith(("udp", "tcp", "mcast", "uds", "unix"))
    if is_serial:
        device, _, baud_text = connection.rpartition(",")
        try:
            baud = int(baud_text)
        except ValueError:
            raise LinkError(connection, f"baud rate {baud_text!r} is not a number") from None
    try:
        return mavutil.mavlink_connection(device, baud=baud, source_system=system_id,
                                          source_component=component_id, retries=0, autoreconnect=False)
    except ModuleNotFoundError as err:
        raise LinkError(connection, f"{err.name} is needed for this link (pip install pyserial)") from err
    except (OSError, ValueError) as err:
        raise LinkError(connection, str(err)) from err


class Link:
    """One MAVLink connection: non-blocking receive, send, optional recording.

    `recorder` (a TlogRecorder) gets every packet in and out with
    `clock()` (UNIX seconds; injected so tests can fix it).
    """

    def __init__(self, connection: str, codec: Codec, *, recorder=None,
                 clock: Callable[[], float] = time.time) -> None:
        self.connection = connection
        self.codec = codec
        self.recorder = recorder
        self.clock = clock
        self.closed = False
        self._file = open_transport(connection, codec.system_id, codec.component_id)
        self._stream = connection.startswith(("tcp:", "tcpin:", "uds:", "unix:"))
        logger.info("MAVLink link open: %s", connection)

    def fileno(self) -> int | None:
        return getattr(self._file, "fd", None)

    def wait(self, timeout_s: float) -> bool:
        """Block up to `timeout_s` until there is something to read."""
        fd = self.fileno()
        if fd is None or self.closed:
            time.sleep(timeout_s)       # serial without a fd: poll
            return True
        readable, _, _ = select.select([fd], [], [], max(0.0, timeout_s))
        return bool(readable)

    def receive_packets(self) -> list[Packet]:
        """Every packet that has arrived since the last call (never blocks)."""
        packets: list[Packet] = []
        for _ in range(MAX_READS_PER_CALL):
            data = self._read()
            if not data:
                break
            packets += self.codec.decode_packets(data)
        if packets and self.recorder is not None:
            now = self.clock()
            for packet in packets:
                self.recorder.record(now, packet.raw)
        return packets

    def receive(self) -> list:
        """Decoded messages of the wildlife dialect that have arrived."""
        return [p.message for p in self.receive_packets() if p.message is not None]

    def send(self, data: bytes) -> None:
        """Write encoded packet bytes (one or more whole packets)."""
        if self.closed:
            return
        try:
            self._file.write(data)
        except OSError as err:
            self.codec.stats["send_errors"] += 1
            logger.warning("send on %s failed: %s", self.connection, err)
            return
        if self.recorder is not None:
            now = self.clock()
            for packet in split_packets(data):
                self.recorder.record(now, packet)

    def send_message(self, msg) -> bytes:
        """Encode `msg` with our codec and send it; returns the bytes sent."""
        data = self.codec.encode(msg)
        self.send(data)
        return data

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self._file.close()
            except OSError:
                pass
            logger.info("MAVLink link closed: %s", self.connection)

    def __enter__(self) -> "Link":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _read(self) -> bytes:
        if self.closed:
            return b""
        fd = self.fileno()
        if fd is not None and not select.select([fd], [], [], 0)[0]:
            return b""
        try:
            data = self._file.recv(READ_SIZE)
        except OSError as err:
            self.codec.stats["receive_errors"] += 1
            logger.warning("receive on %s failed: %s", self.connection, err)
            return b""
        if not data and self._stream and fd is not None:
            # readable yet empty: the peer closed the stream
            logger.error("MAVLink stream %s closed by the peer", self.connection)
            self.close()
            return b""
        return bytes(data) if isinstance(data, (bytes, bytearray)) else data.encode("latin-1")
