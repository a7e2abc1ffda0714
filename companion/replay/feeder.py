"""Our own .tlog as the driver loop's transport: one recorded pass per `wait`.

The daemon and the lockstep runner record every pass of the driver loop
(companion.mavlink.driver) in its order: the packets received (inbound: any
source component but ours), then what the tick at the same `now` sent
(ours). So a pass of the log is a run of inbound records with one timestamp
followed by our records with that timestamp; the next pass begins where the
timestamp changes or an inbound record follows one of ours. A pass whose
tick sent nothing left only its inbound records. Records of ids our dialect
lacks are counted (`unknown`) and skipped: the node never saw them either.

The clock is the log's: `now()` is the pass's whole-microsecond stamp / 1e6,
bit for bit the `now` the node saw. What the driver sends is kept for the
caller to compare (`take_sent`); nothing goes anywhere.

The tlog reader has already framed, checked and decoded every record, so
`decoded(raw)` is this link's decoder: it hands back the reader's packet for
what `receive()` returned, instead of decoding every inbound packet a second
time (other bytes are decoded by a Codec).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from companion.mavlink.codec import Codec, Packet
from companion.mavlink.tlog import TlogRecord


@dataclass
class LogPass:
    stamp_us: int
    inbound: list[Packet] = field(default_factory=list)
    outbound: list[TlogRecord] = field(default_factory=list)    # what the flight sent, in order
    unknown_before: int = 0     # unknown records read up to the next pass (counted as they come)

    @property
    def time_s(self) -> float:
        return self.stamp_us / 1e6


class LogFeeder:
    """`LogFeeder(records, own_component)`: call `wait` to reach the first
    pass (the driver's `wait_first`), then once per pass; `current` is None
    when the log is over."""

    def __init__(self, records: Iterable[TlogRecord], own_component: int, connection: str = "tlog") -> None:
        self.connection = connection
        self.closed = False
        self.own = own_component
        self.inbound = self.outbound = self.unknown = 0     # records up to the current pass
        self._unknown_read = 0
        self.current: LogPass | None = None
        self._passes = self._split(records)
        self._next = next(self._passes, None)
        self._sent: list[bytes] = []
        self._handed: dict[int, Packet] = {}
        self._codec = Codec(255, 0)

    # ---- the transport ------------------------------------------------------
    def wait(self, _timeout_s: float = 0.0) -> None:
        """On to the next recorded pass (the log's time, not a timeout's)."""
        self.current, self._next = self._next, next(self._passes, None)
        self._sent = []
        if self.current is not None:
            self.inbound += len(self.current.inbound)
            self.outbound += len(self.current.outbound)
            self.unknown = self.current.unknown_before
        else:
            self.unknown = self._unknown_read

    def receive(self) -> list[bytes]:
        inbound = self.current.inbound if self.current is not None else []
        self._handed = {id(p.raw): p for p in inbound}
        return [p.raw for p in inbound]

    def decoded(self, raw: bytes) -> list[Packet]:
        packet = self._handed.get(id(raw))
        if packet is not None and packet.raw is raw:
            return [packet]
        return self._codec.decode_packets(raw)

    def send(self, data: bytes) -> bool:
        self._sent.append(data)
        return True

    def close(self) -> None:
        self.closed = True

    # ---- the clock and the pass ---------------------------------------------
    def now(self) -> float:
        return self.current.time_s

    def has_pass(self) -> bool:
        return self.current is not None

    @property
    def records_reached(self) -> int:
        return self.inbound + self.outbound + self.unknown

    @property
    def is_last(self) -> bool:
        return self._next is None

    def take_sent(self) -> list[bytes]:
        """What the driver sent during the current pass."""
        sent, self._sent = self._sent, []
        return sent

    def _split(self, records: Iterable[TlogRecord]) -> Iterator[LogPass]:
        current: LogPass | None = None
        for record in records:
            msg = record.message
            if msg is None:
                self._unknown_read += 1
                continue
            stamp_us = round(record.time_s * 1e6)
            ours = msg.get_srcComponent() == self.own
            if current is not None and (stamp_us != current.stamp_us or (not ours and current.outbound)):
                current.unknown_before = self._unknown_read
                yield current
                current = None
            if current is None:
                current = LogPass(stamp_us)
            if ours:
                current.outbound.append(record)
            else:
                current.inbound.append(Packet(record.raw, msg))
        if current is not None:
            current.unknown_before = self._unknown_read
            yield current
