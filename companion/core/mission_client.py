"""A mission-protocol client for the FENCE and RALLY types, as a pure state machine.

    client = MissionClient(our_ids=(1, 191))
    client.upload(MISSION_TYPE_FENCE, items)     # queued; one transfer at a time
    client.download(MISSION_TYPE_RALLY)
    client.clear(MISSION_TYPE_FENCE)
    client.handle(value, now)                    # MissionRequestIn / MissionAckIn / MissionCountIn / MissionItemIn
    out = client.tick(now)                       # what to send now
    client.results                               # TransferResult per finished transfer (drained by the caller)

The sequences are mavlink.io's mission protocol (services/mission.md):
upload MISSION_COUNT -> MISSION_REQUEST_INT(0) -> MISSION_ITEM_INT(0) ... ->
MISSION_ACK; download MISSION_REQUEST_LIST -> MISSION_COUNT -> our
MISSION_REQUEST_INT / their MISSION_ITEM_INT ... -> our MISSION_ACK(accepted);
clear MISSION_CLEAR_ALL -> MISSION_ACK. "A timeout should be set for all
messages that require a response. If the expected response is not received
before the timeout then the message must be resent ... Timeout (default):
1500 ms ... Retries (max): 5" -- after that the transfer fails. An error
MISSION_ACK ends the transfer ("errors are considered unrecoverable";
ArduPilot would let an item be retried, PX4 would not: we follow the
spec). An out-of-sequence item is dropped and the expected one re-requested.
A duplicate request (our item was lost) is answered again. Only one
transfer runs at a time (PX4 mavlink_mission.cpp refuses a second:
`_transfer_in_progress`); a new upload of a type replaces one still queued.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from companion.core.protocol import (
    MISSION_ACCEPTED,
    MISSION_TYPE_NAMES,
    MissionAckIn,
    MissionAckOut,
    MissionClearOut,
    MissionCountIn,
    MissionCountOut,
    MissionItem,
    MissionItemIn,
    MissionItemOut,
    MissionOut,
    MissionRequestIn,
    MissionRequestListOut,
    MissionRequestOut,
    ProtocolIn,
)

TIMEOUT_S = 1.5          # mavlink.io mission protocol: default timeout 1500 ms
RETRIES = 5              # ... retries (max) 5


@dataclass(frozen=True)
class TransferResult:
    op: str                          # "upload" | "download" | "clear"
    mission_type: int
    ok: bool
    result: int | None               # the MISSION_ACK's MAV_MISSION_RESULT (None: no answer)
    why: str                         # "" when ok
    items: tuple[MissionItem, ...] = ()

    @property
    def type_name(self) -> str:
        return MISSION_TYPE_NAMES.get(self.mission_type, str(self.mission_type))


@dataclass
class _Transfer:
    op: str
    mission_type: int
    items: list[MissionItem] = field(default_factory=list)
    count: int = 0                   # download: items announced
    last: MissionOut | None = None   # the message a timeout resends
    next_seq: int = 0                # upload: highest seq asked + 1; download: the item we wait for
    sends: int = 0
    due_s: float = -math.inf


class MissionClient:
    def __init__(self, our_ids: tuple[int, int], *, timeout_s: float = TIMEOUT_S, retries: int = RETRIES) -> None:
        self.our_ids = our_ids
        self.timeout_s = timeout_s
        self.retries = retries
        self.results: list[TransferResult] = []
        self._queue: list[_Transfer] = []
        self._current: _Transfer | None = None
        self._out: list[MissionOut] = []

    # ---- requests -------------------------------------------------------
    def upload(self, mission_type: int, items: list[MissionItem] | tuple[MissionItem, ...]) -> None:
        self._enqueue(_Transfer("upload", mission_type, list(items)))

    def download(self, mission_type: int) -> None:
        self._enqueue(_Transfer("download", mission_type))

    def clear(self, mission_type: int) -> None:
        self._enqueue(_Transfer("clear", mission_type))

    def cancel_queued(self) -> None:
        """Drop what has not started (a hand-back replaces it); the running transfer finishes."""
        self._queue.clear()

    @property
    def busy(self) -> bool:
        return self._current is not None or bool(self._queue)

    def pending(self, mission_type: int, op: str | None = None) -> bool:
        return any(t.mission_type == mission_type and (op is None or t.op == op)
                   for t in ([self._current] if self._current else []) + self._queue)

    # ---- in / out -------------------------------------------------------
    def handle(self, value: ProtocolIn, now: float) -> None:
        t = self._current
        if t is None or not isinstance(value, (MissionRequestIn, MissionAckIn, MissionCountIn, MissionItemIn)):
            return
        if not self._for_us(value.target) or value.mission_type != t.mission_type:
            return
        if isinstance(value, MissionAckIn):
            self._on_ack(t, value)
        elif t.op == "upload" and isinstance(value, MissionRequestIn):
            self._on_request(t, value, now)
        elif t.op == "download" and isinstance(value, MissionCountIn) and t.next_seq == 0 and not t.items:
            t.count = value.count
            self._progress(t, now)
        elif t.op == "download" and isinstance(value, MissionItemIn):
            if value.seq == t.next_seq and value.seq < t.count:
                t.items.append(value.item)
                t.next_seq += 1
                self._progress(t, now)
            elif t.next_seq < t.count:   # out of sequence: dropped, the expected one asked again
                self._send(t, MissionRequestOut(t.next_seq, t.mission_type), now)

    def tick(self, now: float) -> list[MissionOut]:
        t = self._current
        if t is None and self._queue:
            t = self._current = self._queue.pop(0)
            self._progress(t, now)
        elif t is not None and now >= t.due_s:
            if t.sends > self.retries:
                self._finish(t, False, None, f"no answer after {self.retries} retries")
            elif t.last is not None:
                self._send(t, t.last, now)
        out, self._out = self._out, []
        return out

    # ---- the sequences ---------------------------------------------------
    def _progress(self, t: _Transfer, now: float) -> None:
        """Send what the transfer needs next, for its current state."""
        t.sends = 0
        if t.op == "clear":
            self._send(t, MissionClearOut(t.mission_type), now)
        elif t.op == "upload":
            self._send(t, MissionCountOut(len(t.items), t.mission_type), now)
        elif t.last is None:
            self._send(t, MissionRequestListOut(t.mission_type), now)
        elif t.next_seq < t.count:
            self._send(t, MissionRequestOut(t.next_seq, t.mission_type), now)
        else:                            # every item in: acknowledge, done
            self._out.append(MissionAckOut(MISSION_ACCEPTED, t.mission_type))
            self._finish(t, True, MISSION_ACCEPTED, "")

    def _on_request(self, t: _Transfer, req: MissionRequestIn, now: float) -> None:
        if req.seq >= len(t.items):
            self._finish(t, False, None, f"asked for item {req.seq} of {len(t.items)}")
            return
        if req.seq >= t.next_seq:
            t.sends = 0                  # progress
        t.next_seq = max(t.next_seq, req.seq + 1)
        self._send(t, MissionItemOut(req.seq, t.items[req.seq], t.mission_type), now)

    def _on_ack(self, t: _Transfer, ack: MissionAckIn) -> None:
        if ack.result != MISSION_ACCEPTED:
            self._finish(t, False, ack.result, f"refused (MAV_MISSION_RESULT {ack.result})")
        elif t.op == "clear" or (t.op == "upload" and t.next_seq >= len(t.items)):
            self._finish(t, True, ack.result, "")
        elif t.op == "upload":
            self._finish(t, False, ack.result, f"accepted after {t.next_seq} of {len(t.items)} items")

    def _send(self, t: _Transfer, msg: MissionOut, now: float) -> None:
        t.last = msg
        t.sends += 1
        t.due_s = now + self.timeout_s
        self._out.append(msg)

    def _finish(self, t: _Transfer, ok: bool, result: int | None, why: str) -> None:
        self.results.append(TransferResult(t.op, t.mission_type, ok, result, why, tuple(t.items)))
        self._current = None

    def _enqueue(self, transfer: _Transfer) -> None:
        if transfer.op == "upload":      # the latest upload of a type wins
            self._queue = [q for q in self._queue if not (q.op == "upload" and q.mission_type == transfer.mission_type)]
        self._queue.append(transfer)

    def _for_us(self, target: tuple[int, int]) -> bool:
        system, component = target
        return system in (0, self.our_ids[0]) and component in (0, self.our_ids[1])
