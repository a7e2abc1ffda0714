"""The vehicle end of the mission protocol for the FENCE and RALLY types.

Sequences and answers follow mavlink.io's mission protocol and PX4's
src/modules/mavlink/mavlink_mission.cpp (ArduPilot's
libraries/GCS_MAVLink/MissionItemProtocol*.cpp differences are noted):

* Upload: MISSION_COUNT starts it (count 0 clears the type and is ACCEPTED; more
  than the stand-in stores: MAV_MISSION_NO_SPACE; another transfer running: MAV_MISSION_ERROR,
  "busy"). Each item is asked for with MISSION_REQUEST_INT(seq), re-asked
  every 0.25 s while it does not come (MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT
  250 ms); an item out of sequence is ignored; a transfer silent for 5 s is
  dropped with "Operation timeout" (MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT;
  ArduPilot says "Fence upload timeout"). The last item is answered with
  MISSION_ACK ACCEPTED and only then does the new set replace the old one (PX4
  writes to the inactive dataman slot; ArduPilot's fence is written at
  complete(): both atomic; ArduPilot's rally upload is not atomic in reality,
  the stand-in keeps it atomic). A repeated last item after that (our ACK was
  lost) is acknowledged again.
* Refusals, answered with MISSION_ACK and the transfer dropped, the stored set
  unchanged: a frame that is not global -> MAV_MISSION_UNSUPPORTED_FRAME; a
  command the type does not hold -> MAV_MISSION_UNSUPPORTED; a non-finite
  param1 -> MAV_MISSION_INVALID_PARAM1 (ArduPilot MissionItemProtocol_Fence);
  PX4 refuses a polygon of fewer than 3 vertices at the item ("Fence: too few
  vertices", MAV_MISSION_ERROR); ArduPilot validates the whole fence at the end
  (AC_PolyFence_loader: "Non-positive circle radius", "Invalid vertex count")
  and answers the last item with MAV_MISSION_ERROR.
* Download: MISSION_REQUEST_LIST -> MISSION_COUNT, then each MISSION_REQUEST_INT
  (or MISSION_REQUEST) is answered with MISSION_ITEM_INT; the client's MISSION_ACK ends it.
* MISSION_CLEAR_ALL of a type (or MAV_MISSION_TYPE_ALL) clears and is ACCEPTED;
  ignored while a transfer runs ("IGN CLEAR CMD: Busy").
* The plain MISSION type is not flown by the stand-in: uploads of it are refused
  (MAV_MISSION_UNSUPPORTED) and it downloads as empty, as before.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from companion.mavlink import dialect as d
from sim.autopilot.geofence import (
    FENCE_COMMANDS,
    MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
    MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    MAV_CMD_NAV_RALLY_POINT,
)
from sim.autopilot.streams import Outgoing

FENCE, RALLY, ALL = d.MAV_MISSION_TYPE_FENCE, d.MAV_MISSION_TYPE_RALLY, d.MAV_MISSION_TYPE_ALL
RETRY_S = 0.25                       # PX4 MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT
TIMEOUT_S = 5.0                      # PX4 MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT
# What the stand-in stores: PX4 dataman DM_KEY_FENCE_POINTS_MAX 64, DM_KEY_SAFE_POINTS_MAX 8
# (v1.14 dataman.h); ArduPilot's limits come from its storage areas, taken alike here.
MAX_ITEMS = {FENCE: 64, RALLY: 8}
GLOBAL_FRAMES = frozenset({d.MAV_FRAME_GLOBAL, d.MAV_FRAME_GLOBAL_INT, d.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                           d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, d.MAV_FRAME_GLOBAL_TERRAIN_ALT,
                           d.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT})
POLYGONS = (MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION)
CIRCLES = (MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION)


@dataclass(frozen=True)
class StoredItem:
    command: int
    frame: int
    param1: float
    param2: float
    param3: float
    param4: float
    x: int
    y: int
    z: float


@dataclass
class _Transfer:
    upload: bool
    mission_type: int
    partner: tuple[int, int]
    link: str
    count: int
    items: list[StoredItem] = field(default_factory=list)
    last_recv_s: float = 0.0
    last_sent_s: float = 0.0


class MissionServer:
    """FENCE and RALLY storage and the vehicle side of their transfers for one autopilot.
    `on_commit(mission_type)` runs whenever a type's stored items change."""

    def __init__(self, flavor: str, on_commit=None) -> None:
        self.flavor = flavor
        self.stored: dict[int, list[StoredItem]] = {FENCE: [], RALLY: []}
        self.on_commit = on_commit or (lambda _type: None)
        self.counters: Counter = Counter()
        self._transfer: _Transfer | None = None
        self._last_upload: tuple[tuple[int, int], int, int] | None = None   # (partner, type, count) accepted

    # ---- messages ---------------------------------------------------------
    def count(self, msg, now, link) -> list[Outgoing]:
        kind, partner = msg.mission_type, (msg.get_srcSystem(), msg.get_srcComponent())
        if kind not in self.stored:
            result = d.MAV_MISSION_ACCEPTED if msg.count == 0 else d.MAV_MISSION_UNSUPPORTED
            return [self._ack(partner, link, kind, result)]
        t = self._transfer
        if t is not None:
            if t.upload and t.partner == partner and t.mission_type == kind and not t.items:
                return [self._request(t, now)]     # our first request was lost: ask again
            self.counters["mission_busy"] += 1
            return [self._ack(partner, link, kind, d.MAV_MISSION_ERROR)]
        if msg.count == 0:
            self._commit(kind, [])
            return [self._ack(partner, link, kind, d.MAV_MISSION_ACCEPTED)]
        if msg.count > MAX_ITEMS[kind]:
            return [self._ack(partner, link, kind, d.MAV_MISSION_NO_SPACE)]
        self._transfer = t = _Transfer(True, kind, partner, link, msg.count, last_recv_s=now)
        return [self._request(t, now)]

    def item(self, msg, now, link) -> list[Outgoing]:
        kind, partner = msg.mission_type, (msg.get_srcSystem(), msg.get_srcComponent())
        t = self._transfer
        if t is None or not t.upload or t.partner != partner:
            if self._last_upload == (partner, kind, msg.seq + 1):
                return [self._ack(partner, link, kind, d.MAV_MISSION_ACCEPTED)]   # a repeat: our ACK was lost
            return [self._ack(partner, link, kind, d.MAV_MISSION_ERROR)]
        if kind != t.mission_type:
            return self._fail(t, d.MAV_MISSION_ERROR)
        t.last_recv_s = now
        if msg.seq != len(t.items):
            return []                       # out of sequence: ignored, the expected one is re-asked
        if self.flavor == "ardupilot" and not math.isfinite(msg.param1):
            return self._fail(t, d.MAV_MISSION_INVALID_PARAM1)
        x, y = (msg.x, msg.y) if msg.get_type() == "MISSION_ITEM_INT" else (round(msg.x * 1e7), round(msg.y * 1e7))
        item = StoredItem(msg.command, msg.frame, msg.param1, msg.param2, msg.param3, msg.param4, x, y, msg.z)
        refusal = self._refusal(t.mission_type, item)
        if refusal is not None:
            return self._fail(t, refusal)
        t.items.append(item)
        if len(t.items) < t.count:
            return [self._request(t, now)]
        invalid = _fence_problem(t.items) if self.flavor == "ardupilot" and t.mission_type == FENCE else None
        if invalid is not None:
            return self._fail(t, d.MAV_MISSION_ERROR) + [_text(invalid)]
        self._transfer = None
        self._last_upload = (partner, kind, t.count)
        self._commit(kind, t.items)
        return [self._ack(partner, link, kind, d.MAV_MISSION_ACCEPTED)]

    def request_list(self, msg, now, link) -> list[Outgoing]:
        kind, partner = msg.mission_type, (msg.get_srcSystem(), msg.get_srcComponent())
        if kind not in self.stored:
            return [Outgoing(link, d.MAVLink_mission_count_message(partner[0], partner[1], 0, kind))]
        if self._transfer is not None and not (not self._transfer.upload and self._transfer.partner == partner):
            self.counters["mission_busy"] += 1
            return []                       # PX4: "Mission download request ignored, already active"
        items = self.stored[kind]
        self._transfer = _Transfer(False, kind, partner, link, len(items), list(items), last_recv_s=now)
        if not items:
            self._transfer = None
        return [Outgoing(link, d.MAVLink_mission_count_message(partner[0], partner[1], len(items), kind))]

    def request(self, msg, now, link) -> list[Outgoing]:
        t = self._transfer
        partner = (msg.get_srcSystem(), msg.get_srcComponent())
        if t is None or t.upload or t.partner != partner or msg.mission_type != t.mission_type:
            return []                       # PX4 ignores requests without a transfer (buggy OSDs)
        if not 0 <= msg.seq < t.count:
            return self._fail(t, d.MAV_MISSION_ERROR)
        t.last_recv_s = now
        i = t.items[msg.seq]
        return [Outgoing(link, d.MAVLink_mission_item_int_message(
            partner[0], partner[1], msg.seq, i.frame, i.command, 0, 1, i.param1, i.param2, i.param3, i.param4,
            i.x, i.y, i.z, t.mission_type))]

    def ack(self, msg, now, link) -> list[Outgoing]:
        t = self._transfer
        if t is not None and not t.upload and t.partner == (msg.get_srcSystem(), msg.get_srcComponent()):
            self._transfer = None           # the client has every item (or gave up)
        return []

    def clear_all(self, msg, now, link) -> list[Outgoing]:
        kind, partner = msg.mission_type, (msg.get_srcSystem(), msg.get_srcComponent())
        if self._transfer is not None:
            self.counters["mission_busy"] += 1
            return []
        for k in (FENCE, RALLY) if kind == ALL else ((kind,) if kind in self.stored else ()):
            self._commit(k, [])
        return [self._ack(partner, link, kind, d.MAV_MISSION_ACCEPTED)]

    def tick(self, now: float) -> tuple[list[Outgoing], str | None]:
        """Re-ask an item that does not come; drop a silent transfer. Returns
        (messages, STATUSTEXT to say or None)."""
        t = self._transfer
        if t is None:
            return [], None
        if now - t.last_recv_s > TIMEOUT_S:
            self._transfer = None
            self.counters["mission_timeouts"] += 1
            text = "Fence upload timeout" if self.flavor == "ardupilot" and t.mission_type == FENCE \
                else "Operation timeout"
            return [], text
        if t.upload and now - t.last_sent_s > RETRY_S:
            return [self._request(t, now)], None
        return [], None

    # ---- helpers ----------------------------------------------------------
    def _refusal(self, kind: int, item: StoredItem) -> int | None:
        if item.frame not in GLOBAL_FRAMES:
            return d.MAV_MISSION_UNSUPPORTED_FRAME
        allowed = FENCE_COMMANDS if kind == FENCE else {MAV_CMD_NAV_RALLY_POINT}
        if item.command not in allowed:
            return d.MAV_MISSION_UNSUPPORTED
        if self.flavor == "px4" and item.command in POLYGONS and item.param1 < 3:
            return d.MAV_MISSION_ERROR      # mavlink_mission.cpp: "Fence: too few vertices" (its log only)
        return None

    def _request(self, t: _Transfer, now: float) -> Outgoing:
        t.last_sent_s = now
        return Outgoing(t.link, d.MAVLink_mission_request_int_message(
            t.partner[0], t.partner[1], len(t.items), t.mission_type))

    def _fail(self, t: _Transfer, result: int) -> list[Outgoing]:
        self._transfer = None
        self.counters["mission_refused"] += 1
        return [self._ack(t.partner, t.link, t.mission_type, result)]

    def _ack(self, partner, link, kind, result) -> Outgoing:
        return Outgoing(link, d.MAVLink_mission_ack_message(partner[0], partner[1], result, kind))

    def _commit(self, kind: int, items: list[StoredItem]) -> None:
        self.stored[kind] = list(items)
        self.on_commit(kind)


def _text(text: str) -> Outgoing:
    return Outgoing(None, d.MAVLink_statustext_message(d.MAV_SEVERITY_WARNING, text.encode("ascii")[:50], 0, 0))


def _fence_problem(items: list[StoredItem]) -> str | None:
    """AC_PolyFence_loader's check of a whole fence (its STATUSTEXT), None if sound:
    positive circle radii, polygons of at least 3 vertices that all agree on the count."""
    k = 0
    while k < len(items):
        item = items[k]
        if item.command in CIRCLES and not item.param1 > 0:
            return "Non-positive circle radius"
        if item.command in POLYGONS:
            count = int(item.param1)
            run = items[k:k + count]
            if count < 3 or len(run) < count or any(v.command != item.command or int(v.param1) != count for v in run):
                return f"Invalid vertex count ({count})"
            k += count
            continue
        k += 1
    return None
