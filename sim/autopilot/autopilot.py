"""The MAVLink-speaking autopilot: what a PX4 or ArduPilot Copter says and answers.

Pure (clock injected): `handle(msg, now, link)` and `tick(now)` return
`Outgoing` messages (pymavlink message objects from our dialect, each with the
link it goes to, None = every link); `update(now, state, dt)` gives the
controller its target. The world (sim.world) does the bytes.

`Autopilot` holds one vehicle's MAVLink state and composes the parts, one
module each, every one checked against the firmware:

* sim.autopilot.streams     which telemetry goes to which link how often (PX4 / ArduPilot
                  default rates, SET_MESSAGE_INTERVAL, REQUEST_DATA_STREAM), `tick`;
* sim.autopilot.telemetry   the messages themselves (HEARTBEAT, SYS_STATUS, positions, ...);
* sim.autopilot.commands    COMMAND_LONG / COMMAND_INT and their acks, SET_MODE, PARAM,
                  mission, TIMESYNC;
* sim.autopilot.setpoints   SET_POSITION_TARGET_LOCAL_NED / _GLOBAL_INT per flavor;
* the flight logic (modes, arming, failsafes): sim.autopilot.px4, sim.autopilot.ardupilot.
"""

from __future__ import annotations

import collections
import itertools
import logging

from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from sim.autopilot.ardupilot import ArduCopterLogic
from sim.autopilot.commands import CommandHandlers
from sim.autopilot.geofence import Geofence
from sim.autopilot.mission_server import FENCE, MissionServer
from sim.autopilot.modes import SEVERITY_WARNING, FlightLogic
from sim.autopilot.params import ParamStore, params_for
from sim.autopilot.px4 import Px4Logic
from sim.autopilot.setpoints import SetpointHandlers
from sim.autopilot.streams import Fields, Outgoing, StreamScheduler
from sim.autopilot.telemetry import GeoProjection, Telemetry, object_builder
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState

log = logging.getLogger(__name__)


def logic_for(flavor: str, params: ParamStore) -> FlightLogic:
    if flavor == "px4":
        return Px4Logic(params)
    if flavor == "ardupilot":
        return ArduCopterLogic(params)
    raise ValueError(f"unknown autopilot flavor {flavor!r} (px4 or ardupilot)")


class Autopilot(StreamScheduler, Telemetry, CommandHandlers, SetpointHandlers):
    """One vehicle's MAVLink face: system `system_id`, component 1 (MAV_COMP_ID_AUTOPILOT1)."""

    def __init__(self, flavor: str, origin: GeoOrigin, params: ParamStore | None = None,
                 system_id: int = 1, component_id: int = d.MAV_COMP_ID_AUTOPILOT1,
                 battery_capacity_mah: float = 5000.0):
        self.flavor = flavor
        self.params = params if params is not None else params_for(flavor)
        self.logic: FlightLogic = logic_for(flavor, self.params)
        self.missions = MissionServer(flavor, on_commit=self._mission_committed)
        self.system_id, self.component_id = system_id, component_id
        self.origin = origin
        self._geo = GeoProjection(origin)
        self.counters: collections.Counter = collections.Counter()
        self.state = QuadState.landed()
        self.target: ControlTarget | None = None
        self.battery_capacity_mah = battery_capacity_mah
        self.consumed_mah = 0.0
        # link -> {msg_id: [interval_s, generation]}; due times live in a heap of
        # (due, tie, link, msg_id, generation): a rate change bumps the generation
        # and stale heap entries are dropped when popped.
        self._links: dict[str, dict[int, list]] = {}
        self._heap: list = []
        self._tie = itertools.count()
        self._out: list[Outgoing] = []
        self._origin_sent = False
        self._home_sent = None
        self._now = 0.0
        self._cache_time = -1.0
        self._cache: dict[int, d.MAVLink_message | None] = {}
        self._fields_cache_time = -1.0
        self._fields_cache: dict[int, Fields | d.MAVLink_message | None] = {}
        # The streams with plain scalar fields: a method giving the constructor
        # arguments (None = not sent now), packed without building the object.
        self._fields = {
            d.MAVLINK_MSG_ID_HEARTBEAT: (d.MAVLink_heartbeat_message, self._heartbeat_fields),
            d.MAVLINK_MSG_ID_SYS_STATUS: (d.MAVLink_sys_status_message, self._sys_status_fields),
            d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: (d.MAVLink_extended_sys_state_message,
                                                  self._extended_sys_state_fields),
            d.MAVLINK_MSG_ID_ATTITUDE: (d.MAVLink_attitude_message, self._attitude_fields),
            d.MAVLINK_MSG_ID_LOCAL_POSITION_NED: (d.MAVLink_local_position_ned_message,
                                                  self._local_position_fields),
            d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: (d.MAVLink_global_position_int_message,
                                                   self._global_position_fields),
            d.MAVLINK_MSG_ID_GPS_RAW_INT: (d.MAVLink_gps_raw_int_message, self._gps_raw_fields),
            d.MAVLINK_MSG_ID_ALTITUDE: (d.MAVLink_altitude_message, self._altitude_fields),
            d.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED: (d.MAVLink_position_target_local_ned_message,
                                                         self._position_target_fields),
            d.MAVLINK_MSG_ID_VFR_HUD: (d.MAVLink_vfr_hud_message, self._vfr_hud_fields),
        }
        self._builders = {mid: object_builder(cls, fields) for mid, (cls, fields) in self._fields.items()}
        self._builders.update({
            d.MAVLINK_MSG_ID_BATTERY_STATUS: self._battery,
            d.MAVLINK_MSG_ID_HOME_POSITION: self._home_position,
            d.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: self._gps_origin,
            d.MAVLINK_MSG_ID_AUTOPILOT_VERSION: self._autopilot_version,
        })

    # ------------------------------------------------------------------ flight
    def update(self, now: float, state: QuadState, dt: float) -> ControlTarget | None:
        """Run the flight logic for `dt`; returns the controller target (None = idle)."""
        self._now = now
        self.state = state
        self.target = self.logic.update(now, state, dt)
        out, text = self.missions.tick(now)
        self._out += out
        if text is not None:
            self.logic.say(SEVERITY_WARNING, text)
        if self.logic.armed:
            self.consumed_mah += 15.0 * dt / 3.6   # ~15 A hover draw of a 2 kg quad
        self._flush_logic_messages()
        return self.target

    def _flush_logic_messages(self) -> None:
        logic = self.logic
        if logic.messages:
            for severity, text in logic.messages:
                self._out.append(Outgoing(None, d.MAVLink_statustext_message(
                    severity, text.encode("ascii", "replace")[:50], 0, 0)))
            logic.messages.clear()
        if not self._origin_sent and logic.estimator_ready(self._now) and logic.home_ned is not None:
            # Both announce origin and home once they exist (ArduPilot has no stream for them).
            self._origin_sent = True
            self._home_sent = logic.home_ned
            self._out.append(Outgoing(None, self._gps_origin()))
            self._out.append(Outgoing(None, self._home_position()))
        elif self._origin_sent and logic.home_ned is not self._home_sent:
            # home moves on arming; both send HOME_POSITION when it changes
            self._home_sent = logic.home_ned
            self._out.append(Outgoing(None, self._home_position()))

    def _mission_committed(self, mission_type: int) -> None:
        """A FENCE or RALLY upload (or clear) took effect: the flight logic flies by it."""
        items = self.missions.stored[mission_type]

        def to_ne(lat_deg: float, lon_deg: float) -> tuple[float, float]:
            north, east, _ = self.origin.to_ned(lat_deg, lon_deg)
            return float(north), float(east)

        if mission_type == FENCE:
            self.logic.fence = Geofence.from_items(items, to_ne, self.logic.fence.version + 1)
        else:
            self.logic.rally_ned = [to_ne(i.x * 1e-7, i.y * 1e-7) for i in items]

    # ------------------------------------------------------------------ inbound
    def handle(self, msg, now: float, link: str) -> list[Outgoing]:
        """One decoded message from `link`. Never raises on bad content."""
        self._now = now
        try:
            handler = self._handlers.get(msg.get_msgId())
            if handler is None:
                return []
            return handler(self, msg, now, link)
        except Exception as err:   # one hostile packet must never stop the vehicle
            log.warning("ignored %s: %s", msg.get_type(), err)
            self.counters["handler_errors"] += 1
            return []

    _handlers = {
        d.MAVLINK_MSG_ID_COMMAND_LONG: CommandHandlers._on_command_long,
        d.MAVLINK_MSG_ID_COMMAND_INT: CommandHandlers._on_command_int,
        d.MAVLINK_MSG_ID_SET_MODE: CommandHandlers._on_set_mode,
        d.MAVLINK_MSG_ID_REQUEST_DATA_STREAM: CommandHandlers._on_request_data_stream,
        d.MAVLINK_MSG_ID_SET_POSITION_TARGET_LOCAL_NED: SetpointHandlers._on_set_position_target_local_ned,
        d.MAVLINK_MSG_ID_SET_POSITION_TARGET_GLOBAL_INT: SetpointHandlers._on_set_position_target_global_int,
        d.MAVLINK_MSG_ID_PARAM_REQUEST_LIST: CommandHandlers._on_param_request_list,
        d.MAVLINK_MSG_ID_PARAM_REQUEST_READ: CommandHandlers._on_param_request_read,
        d.MAVLINK_MSG_ID_PARAM_SET: CommandHandlers._on_param_set,
        **{mid: CommandHandlers._on_mission for mid in (
            d.MAVLINK_MSG_ID_MISSION_REQUEST_LIST, d.MAVLINK_MSG_ID_MISSION_CLEAR_ALL, d.MAVLINK_MSG_ID_MISSION_COUNT,
            d.MAVLINK_MSG_ID_MISSION_ITEM_INT, d.MAVLINK_MSG_ID_MISSION_ITEM, d.MAVLINK_MSG_ID_MISSION_REQUEST_INT,
            d.MAVLINK_MSG_ID_MISSION_REQUEST, d.MAVLINK_MSG_ID_MISSION_ACK)},
        d.MAVLINK_MSG_ID_TIMESYNC: CommandHandlers._on_timesync,
    }
