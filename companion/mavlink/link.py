"""A MAVLink link: the only companion module that touches pymavlink's
connection layer (mavutil).

mavutil opens the transport from a connection string; its own parser and
process-wide dialect are never used. `Link` is a transport of raw bytes
(companion.mavlink.transport): what `mavfile.recv()` returns goes to the
driver loop, which decodes it with the link's `Codec` (wildlife dialect,
MAVLink 2), and encoded packets go to `mavfile.write()`.

Connection strings are pymavlink's, checked first by
companion.core.connection.parse_connection (the accepted forms are listed
there; a bad one is a LinkError naming it):
  udpin:0.0.0.0:14540    listen; replies go to every peer heard from
                         (mavutil keeps a client set; with one autopilot that
                         is the last sender); a port already in use is refused
  udpout:127.0.0.1:14580 send to a fixed address, read the replies
  tcp:127.0.0.1:5760     connect to a TCP server (tcpin: listen for one)
  /dev/ttyAMA0,921600    serial device and baud rate (needs pyserial)
"""

from __future__ import annotations

import collections
import errno
import logging
import select
import socket
import time
from typing import Any

from pymavlink import mavutil

from companion.core.connection import Connection, parse_connection
from companion.core.errors import LinkError

__all__ = ["Link", "LinkError", "open_transport"]

logger = logging.getLogger(__name__)

READ_SIZE = 65535        # a whole UDP datagram, or that much of a stream
MAX_READS_PER_CALL = 256  # bound the work of one receive() on a flooded link


def open_transport(connection: str, system_id: int, component_id: int) -> Any:
    """Open a pymavlink mavfile for `connection` (companion.core.connection
    parses and checks it first); LinkError names the string and why."""
    conn = parse_connection(connection)
    if conn.scheme != "serial":
        _check_network(conn)
    try:
        return mavutil.mavlink_connection(conn.pymavlink_device, baud=conn.baud, source_system=system_id,
                                          source_component=component_id, retries=0, autoreconnect=False)
    except ModuleNotFoundError as err:
        raise LinkError(connection, f"{err.name} is needed for this link (pip install pyserial)") from err
    except OSError as err:
        if err.errno == errno.EADDRINUSE:
            raise LinkError(connection, _in_use(conn)) from err
        raise LinkError(connection, f"{conn.endpoint}: {err.strerror or err}") from err
    except (ValueError, OverflowError) as err:
        raise LinkError(connection, str(err)) from err


def _check_network(conn: Connection) -> None:
    """The host resolves; a UDP port to listen on is free. pymavlink binds
    with SO_REUSEADDR, which on Linux lets a second listener share the port
    and silently steal the datagrams; a plain bind first says who is there."""
    try:
        socket.getaddrinfo(conn.host, conn.port, socket.AF_INET, socket.SOCK_DGRAM)
    except (socket.gaierror, UnicodeError) as err:
        raise LinkError(conn.text, f"cannot resolve host {conn.host!r}: {err}") from None
    if conn.scheme != "udpin":
        return
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.bind((conn.host, conn.port))
        except OSError as err:
            if err.errno == errno.EADDRINUSE:
                raise LinkError(conn.text, _in_use(conn)) from None
            raise LinkError(conn.text, f"cannot listen on {conn.endpoint}: {err.strerror or err}") from None


def _in_use(conn: Connection) -> str:
    return (f"{conn.endpoint} is already in use (another companion, MAVProxy or ground station "
            f"listening there?); pick another port or stop that program")


class Link:
    """One MAVLink connection as a transport (companion.mavlink.transport):
    raw bytes in and out, no decoding and no recording (the driver loop does
    both). `stats` counts send and receive errors; `last_send_s` is the
    perf_counter time of the last write (the daemon's loop latency)."""

    def __init__(self, connection: str, system_id: int = 255, component_id: int = 0) -> None:
        self.connection = connection
        self.closed = False
        self.stats: collections.Counter[str] = collections.Counter()
        self.last_send_s: float | None = None
        self._file = open_transport(connection, system_id, component_id)
        self._stream = parse_connection(connection).is_stream
        logger.info("MAVLink link open: %s", connection)

    def fileno(self) -> int | None:
        return getattr(self._file, "fd", None)

    def wait(self, timeout_s: float) -> None:
        """Block up to `timeout_s` until there is something to read."""
        fd = self.fileno()
        if fd is None or self.closed:
            time.sleep(timeout_s)       # serial without a fd: poll
            return
        select.select([fd], [], [], max(0.0, timeout_s))

    def receive(self) -> list[bytes]:
        """Every chunk (a datagram, a stream read) that has arrived since the
        last call; never blocks."""
        chunks: list[bytes] = []
        for _ in range(MAX_READS_PER_CALL):
            data = self._read()
            if not data:
                break
            chunks.append(data)
        return chunks

    def send(self, data: bytes) -> bool:
        """Write encoded packet bytes (one or more whole packets); False if
        they did not go out."""
        if self.closed:
            return False
        try:
            self._file.write(data)
        except OSError as err:
            self.stats["send_errors"] += 1
            logger.warning("send on %s failed: %s", self.connection, err)
            return False
        self.last_send_s = time.perf_counter()
        return True

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                self._file.close()
            except OSError:
                pass
            logger.info("MAVLink link closed: %s", self.connection)

    def __enter__(self) -> Link:
        return self

    def __exit__(self, *exc: object) -> None:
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
            self.stats["receive_errors"] += 1
            logger.warning("receive on %s failed: %s", self.connection, err)
            return b""
        if not data and self._stream and fd is not None:
            # readable yet empty: the peer closed the stream
            logger.error("MAVLink stream %s closed by the peer", self.connection)
            self.close()
            return b""
        return bytes(data) if isinstance(data, (bytes, bytearray)) else data.encode("latin-1")
