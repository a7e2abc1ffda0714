"""How bytes reach the driver loop (companion.mavlink.driver) and leave it.

A transport is one link's bytes, nothing more: it neither decodes nor
records (the driver does both, in one place per link) and holds no clock of
its own that the node sees. Three implementations:

* companion.mavlink.link.Link: a pymavlink connection (UDP, TCP, serial);
  `wait` blocks on the socket until input or the timeout (the daemon).
* MemoryPipe (here): an in-memory byte pipe to a peer in the same process.
  The lockstep runner steps the sim World in `on_wait`; tests play the
  autopilot themselves with `put` and `take` (no sockets, no sleeps).
* companion.replay.feeder.LogFeeder: our own .tlog, one recorded loop pass
  per `wait`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Protocol


class Transport(Protocol):
    connection: str             # what the operator reads in a log line
    closed: bool

    def receive(self) -> list[bytes]:
        """Every chunk of bytes that arrived since the last call; never blocks."""

    def send(self, data: bytes) -> bool:
        """Write whole packets; False when they did not go out (counted and logged by the transport)."""

    def wait(self, timeout_s: float) -> None:
        """Return when input may be there or after `timeout_s` of the transport's time."""

    def close(self) -> None:
        """Release the link; safe to call twice."""


class MemoryPipe:
    """Bytes to and from a peer in this process.

    The peer's side: `put(data)` queues bytes for the driver to receive,
    `take()` returns what the driver sent since the last take. With
    `on_send`, what the driver sends goes straight to that callable instead
    (the lockstep World's feed). `wait(timeout_s)` calls `on_wait(timeout_s)`
    if given (a fake clock jumps ahead, a World steps) and otherwise returns
    at once: a pipe never sleeps."""

    def __init__(self, connection: str = "memory", *, on_send: Callable[[bytes], None] | None = None,
                 on_wait: Callable[[float], None] | None = None) -> None:
        self.connection = connection
        self.closed = False
        self.on_send = on_send
        self.on_wait = on_wait
        self._inbox: deque[bytes] = deque()
        self._sent: list[bytes] = []

    # ---- the peer's side ----------------------------------------------------
    def put(self, data: bytes) -> None:
        if data:
            self._inbox.append(bytes(data))

    def take(self) -> list[bytes]:
        sent, self._sent = self._sent, []
        return sent

    # ---- the driver's side --------------------------------------------------
    def receive(self) -> list[bytes]:
        chunks = list(self._inbox)
        self._inbox.clear()
        return chunks

    def send(self, data: bytes) -> bool:
        if self.closed:
            return False
        if self.on_send is not None:
            self.on_send(data)
        else:
            self._sent.append(data)
        return True

    def wait(self, timeout_s: float) -> None:
        if self.on_wait is not None and not self.closed:
            self.on_wait(timeout_s)

    def close(self) -> None:
        self.closed = True
