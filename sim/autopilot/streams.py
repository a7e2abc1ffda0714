"""The autopilot's telemetry streams: which message goes to which link, how often.

PX4: the rates of `Mavlink::configure_streams_to_default` in
src/modules/mavlink/mavlink_main.cpp, MAVLINK_MODE_ONBOARD for the 14540 API
link (LOCAL_POSITION_NED 30 Hz, ATTITUDE 100 Hz, GLOBAL_POSITION_INT 50 Hz,
SYS_STATUS 5, EXTENDED_SYS_STATE 5, ALTITUDE 10, ...), MAVLINK_MODE_NORMAL for
a ground station. ArduPilot: HEARTBEAT only until SET_MESSAGE_INTERVAL or
REQUEST_DATA_STREAM ask (SRx_ rates 0).

`StreamScheduler` is the part of sim.autopilot.autopilot.Autopilot that keeps each
link's rates and a heap of due times and, on `tick(now)`, hands out what is
due; the messages themselves come from sim.autopilot.telemetry's builders.
"""

from __future__ import annotations

import heapq
from typing import NamedTuple

from companion.mavlink import dialect as d

# Stream rates (Hz). PX4 from mavlink_main.cpp configure_streams_to_default.
PX4_ONBOARD_RATES = {
    d.MAVLINK_MSG_ID_HEARTBEAT: 1.0, d.MAVLINK_MSG_ID_SYS_STATUS: 5.0,
    d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 5.0, d.MAVLINK_MSG_ID_ATTITUDE: 100.0,
    d.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 30.0, d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 50.0,
    d.MAVLINK_MSG_ID_GPS_RAW_INT: 10.0,   # "unlimited" = on every GPS update (10 Hz in SITL)
    d.MAVLINK_MSG_ID_ALTITUDE: 10.0, d.MAVLINK_MSG_ID_BATTERY_STATUS: 0.5,
    d.MAVLINK_MSG_ID_HOME_POSITION: 0.5, d.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: 1.0,
    d.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED: 10.0, d.MAVLINK_MSG_ID_VFR_HUD: 10.0,
}
PX4_NORMAL_RATES = {
    d.MAVLINK_MSG_ID_HEARTBEAT: 1.0, d.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 1.0, d.MAVLINK_MSG_ID_ATTITUDE: 20.0,
    d.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 1.0, d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 5.0,
    d.MAVLINK_MSG_ID_GPS_RAW_INT: 1.0, d.MAVLINK_MSG_ID_ALTITUDE: 1.0,
    d.MAVLINK_MSG_ID_BATTERY_STATUS: 0.5, d.MAVLINK_MSG_ID_HOME_POSITION: 0.5,
    d.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED: 1.5, d.MAVLINK_MSG_ID_VFR_HUD: 4.0,
}
ARDUPILOT_RATES = {d.MAVLINK_MSG_ID_HEARTBEAT: 1.0}
# REQUEST_DATA_STREAM groups (ArduCopter/GCS_Mavlink.cpp STREAM_* message lists)
ARDUPILOT_STREAM_GROUPS = {
    d.MAV_DATA_STREAM_EXTENDED_STATUS: (d.MAVLINK_MSG_ID_SYS_STATUS, d.MAVLINK_MSG_ID_GPS_RAW_INT,
                                        d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE,
                                        d.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED),
    d.MAV_DATA_STREAM_POSITION: (d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
                                 d.MAVLINK_MSG_ID_LOCAL_POSITION_NED),
    d.MAV_DATA_STREAM_EXTRA1: (d.MAVLINK_MSG_ID_ATTITUDE,),
    d.MAV_DATA_STREAM_EXTRA2: (d.MAVLINK_MSG_ID_VFR_HUD,),
    d.MAV_DATA_STREAM_EXTRA3: (d.MAVLINK_MSG_ID_BATTERY_STATUS, d.MAVLINK_MSG_ID_ALTITUDE),
}
ARDUPILOT_STREAM_GROUPS[d.MAV_DATA_STREAM_ALL] = tuple(
    m for group in ARDUPILOT_STREAM_GROUPS.values() for m in group)


class Outgoing(NamedTuple):
    """A message to send: `link` names the endpoint, None = every endpoint."""
    link: str | None
    message: d.MAVLink_message


class Fields(NamedTuple):
    """A stream message not built yet: its pymavlink class and constructor
    arguments. `tick_fields` hands these to the world, which packs the values
    straight to bytes (building the object cost more than packing it);
    `build()` makes the message object."""
    cls: type
    values: tuple

    def build(self) -> d.MAVLink_message:
        return self.cls(*self.values)


# NamedTuple construction without the keyword-parsing __new__ (telemetry hot path)
_new_tuple = tuple.__new__


class StreamScheduler:
    """Per-link stream rates and the due-time heap (a mixin of sim.autopilot.autopilot.Autopilot,
    which owns the state: `_links`, `_heap`, `_tie`, `_out`, the build caches, and
    the `_fields` / `_builders` tables of sim.autopilot.telemetry)."""

    # ------------------------------------------------------------------ links
    def add_link(self, name: str, profile: str = "onboard") -> None:
        """Register an endpoint. PX4 profiles: 'onboard' (the 14540 API link) or
        'normal' (a ground station); ArduPilot links all start with HEARTBEAT only."""
        if self.flavor == "ardupilot":
            rates = ARDUPILOT_RATES
        elif profile == "normal":
            rates = PX4_NORMAL_RATES
        else:
            rates = PX4_ONBOARD_RATES
        self._links[name] = {}
        for mid, hz in rates.items():
            self._schedule(name, mid, 1.0 / hz)

    def _schedule(self, link: str, mid: int, interval_s: float | None) -> None:
        """(Re)start stream `mid` on `link` every `interval_s`, first one now; None stops it."""
        streams = self._links[link]
        old = streams.pop(mid, None)
        if interval_s is None:
            return
        generation = (old[1] + 1) if old else 0
        streams[mid] = [interval_s, generation]
        heapq.heappush(self._heap, (self._now, next(self._tie), link, mid, generation))

    @property
    def links(self) -> list[str]:
        return list(self._links)

    def stream_rate_hz(self, link: str, message_id: int) -> float:
        entry = self._links[link].get(message_id)
        return 0.0 if entry is None else 1.0 / entry[0]

    # ------------------------------------------------------------------ tick
    def tick(self, now: float) -> list[Outgoing]:
        """Messages due at `now`: queued answers and STATUSTEXT, then the streams."""
        return self._tick(now, self._build)

    def tick_fields(self, now: float) -> list[Outgoing]:
        """tick(), but a stream message with plain scalar fields comes as `Fields`
        (class + constructor arguments) rather than a built object: what the
        world packs to bytes. Same messages, same order, same values."""
        return self._tick(now, self._build_fields)

    def _tick(self, now: float, build) -> list[Outgoing]:
        self._now = now
        heap = self._heap
        logic = self.logic
        if not (self._out or logic.messages or not self._origin_sent or logic.home_ned is not self._home_sent
                or (heap and heap[0][0] <= now)):
            return []           # the common case at 250 Hz: nothing due this step
        self._flush_logic_messages()
        out, self._out = self._out, []
        links = self._links
        tie = self._tie
        heappop, heappush = heapq.heappop, heapq.heappush
        while heap and heap[0][0] <= now:
            due, _, link, mid, generation = heappop(heap)
            streams = links.get(link)
            entry = streams.get(mid) if streams is not None else None
            if entry is None or entry[1] != generation:
                continue            # stopped or rescheduled since
            msg = build(mid, now)
            if msg is not None:
                out.append(_new_tuple(Outgoing, (link, msg)))
            # stay on the rate grid; after a stall skip the missed periods (no bursts)
            interval = entry[0]
            due += interval
            if due <= now:
                due = now + interval
            heappush(heap, (due, next(tie), link, mid, generation))
        return out

    def _build(self, mid: int, now: float):
        if self._cache_time != now:
            self._cache_time = now
            self._cache.clear()
        if mid in self._cache:
            return self._cache[mid]
        builder = self._builders.get(mid)
        msg = builder() if builder is not None else None
        self._cache[mid] = msg
        return msg

    def _build_fields(self, mid: int, now: float):
        cache = self._fields_cache
        if self._fields_cache_time != now:
            self._fields_cache_time = now
            cache.clear()
        elif mid in cache:
            return cache[mid]
        spec = self._fields.get(mid)
        if spec is not None:
            values = spec[1]()
            msg = None if values is None else _new_tuple(Fields, (spec[0], values))
        else:
            builder = self._builders.get(mid)
            msg = builder() if builder is not None else None
        cache[mid] = msg
        return msg
