"""The autopilot's answers: COMMAND_LONG / COMMAND_INT, SET_MODE, stream requests,
the PARAM protocol, the (empty) mission and TIMESYNC.

* Every command addressed to us is acked to its sender (COMMAND_ACK
  target_system/target_component = sender), UNSUPPORTED when unknown;
  refusals carry a STATUSTEXT reason. Commands for another system or component
  are ignored and counted (they are not ours to answer; PX4's
  evaluate_target_ok). DO_SET_MODE gets one ack from PX4's commander
  (mavlink_receiver.cpp only acks the commands it handles itself and forwards
  DO_SET_MODE); SIM_SETMODE_ACKS=2 adds an early ACCEPTED for clients that
  must judge modes by HEARTBEAT.
* PARAM protocol over sim.autopilot.params (PX4 encodes INT32 bytewise in param_value,
  ArduPilot casts: MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE / _C_CAST),
  the FENCE / RALLY mission protocol (sim.autopilot.mission_server; the flight
  MISSION stays empty), TIMESYNC answers, REQUEST_MESSAGE,
  SET/GET_MESSAGE_INTERVAL, REQUEST_DATA_STREAM (ArduPilot), GET_HOME_POSITION,
  REQUEST_AUTOPILOT_CAPABILITIES.

`CommandHandlers` is that part of sim.autopilot.autopilot.Autopilot; its `_on_*`
methods are entries of `Autopilot._handlers`.
"""

from __future__ import annotations

import logging
import math
import struct

from companion.mavlink import dialect as d
from sim.autopilot.modes import ACCEPTED, DENIED, FAILED, SEVERITY_CRITICAL, SEVERITY_WARNING, UNSUPPORTED, Decision
from sim.autopilot.params import PARAM_TYPE_INT32
from sim.autopilot.px4 import Px4Logic
from sim.autopilot.streams import ARDUPILOT_RATES, ARDUPILOT_STREAM_GROUPS, PX4_ONBOARD_RATES, Outgoing

log = logging.getLogger(__name__)

FORCE_ARM_MAGIC = 21196                                       # common.xml MAV_CMD 400 param2


def _text(value) -> str:
    if isinstance(value, bytes):
        value = value.decode("ascii", "replace")
    return str(value).split("\x00", 1)[0]


class CommandHandlers:
    """Commands, acks, parameters, mission and time (a mixin of sim.autopilot.autopilot.Autopilot)."""

    def _for_us(self, target_system: int, target_component: int, what: str) -> bool:
        if target_system not in (0, self.system_id) or \
                target_component not in (0, self.component_id):
            self.counters[f"ignored_wrong_target_{what}"] += 1
            self.counters["ignored_wrong_target"] += 1
            return False
        return True

    def _ack(self, msg, link: str, command: int, result: int) -> Outgoing:
        return Outgoing(link, d.MAVLink_command_ack_message(
            command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()))

    def _say(self, severity: int, text: str) -> Outgoing:
        log.info("%s: %s", self.flavor, text)
        return Outgoing(None, d.MAVLink_statustext_message(
            severity, text.encode("ascii", "replace")[:50], 0, 0))

    def _decision_out(self, msg, link, command, decision: Decision) -> list[Outgoing]:
        out = []
        if decision.reason and not decision.accepted:
            out.append(self._say(SEVERITY_CRITICAL, decision.reason))
        out.append(self._ack(msg, link, command, decision.result))
        self._flush_logic_messages()
        out.extend(self._out)
        self._out = []
        return out

    # --- commands ---------------------------------------------------------------------
    def _on_command_long(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "command"):
            return []
        params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        return self._command(msg, now, link, msg.command, params, frame=None)

    def _on_command_int(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "command"):
            return []
        params = (msg.param1, msg.param2, msg.param3, msg.param4, msg.x / 1e7, msg.y / 1e7, msg.z)
        return self._command(msg, now, link, msg.command, params, frame=msg.frame)

    def _command(self, msg, now, link, command, p, frame):
        logic, state = self.logic, self.state
        if command == d.MAV_CMD_COMPONENT_ARM_DISARM:
            force = round(p[1]) == FORCE_ARM_MAGIC if math.isfinite(p[1]) else False
            if p[0] == 1.0:
                decision = logic.arm(now, state, force)
            elif p[0] == 0.0:
                decision = logic.disarm(now, state, force)
            else:
                decision = Decision(DENIED, "Arm/disarm: param1 must be 0 or 1")
            return self._decision_out(msg, link, command, decision)
        if command == d.MAV_CMD_DO_SET_MODE:
            return self._set_mode_command(msg, now, link, p)
        if command == d.MAV_CMD_NAV_TAKEOFF:
            if self.flavor == "px4":
                # PX4: param7 is an AMSL altitude, NaN = MIS_TAKEOFF_ALT above the vehicle (Px4Logic.takeoff)
                home_amsl = self.origin.alt_m - (logic.home_ned[2] if logic.home_ned else 0.0)
                decision = logic.takeoff(now, state, p[6] if math.isfinite(p[6]) else math.nan, home_amsl)
            else:
                decision = logic.takeoff(now, state, p[6])   # ArduPilot: metres above home
            return self._decision_out(msg, link, command, decision)
        if command == d.MAV_CMD_NAV_LAND:
            return self._decision_out(msg, link, command, logic.land(now, state))
        if command == d.MAV_CMD_NAV_RETURN_TO_LAUNCH:
            return self._decision_out(msg, link, command, logic.rtl(now, state))
        if command == d.MAV_CMD_DO_REPOSITION and isinstance(logic, Px4Logic):
            return self._reposition(msg, now, link, p, frame)
        if command == d.MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(msg, link, command, p)
        if command == d.MAV_CMD_GET_MESSAGE_INTERVAL:
            mid = int(p[0]) if math.isfinite(p[0]) else -1
            entry = self._links.get(link, {}).get(mid)
            interval = -1 if entry is None else int(entry[0] * 1e6)
            return [self._ack(msg, link, command, ACCEPTED),
                    Outgoing(link, d.MAVLink_message_interval_message(mid, interval))]
        if command in (d.MAV_CMD_REQUEST_MESSAGE, d.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
                       d.MAV_CMD_GET_HOME_POSITION):
            mid = {d.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: d.MAVLINK_MSG_ID_AUTOPILOT_VERSION,
                   d.MAV_CMD_GET_HOME_POSITION: d.MAVLINK_MSG_ID_HOME_POSITION}.get(
                command, int(p[0]) if math.isfinite(p[0]) else -1)
            builder = self._builders.get(mid)
            reply = builder() if builder is not None else None
            if reply is None:
                return [self._ack(msg, link, command, DENIED if self.flavor == "px4" else FAILED)]
            return [self._ack(msg, link, command, ACCEPTED), Outgoing(link, reply)]
        self.counters["unsupported_command"] += 1
        return [self._ack(msg, link, command, UNSUPPORTED)]

    def _reposition(self, msg, now, link, p, frame):
        """PX4 DO_REPOSITION (MAVSDK goto_location, QGC "go to location"): param5/6
        lat/lon (NaN = here), param7 altitude AMSL, or above home in a
        GLOBAL_RELATIVE_ALT COMMAND_INT (NaN = current), param4 yaw (NaN = keep)."""
        s, logic = self.state, self.logic
        north, east = s.north_m, s.east_m
        if math.isfinite(p[4]) and math.isfinite(p[5]):
            north, east, _ = self.origin.to_ned(p[4], p[5])
        down = s.down_m
        if math.isfinite(p[6]):
            if frame in (d.MAV_FRAME_GLOBAL_RELATIVE_ALT, d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
                down = (logic.home_ned[2] if logic.home_ned else 0.0) - p[6]
            else:
                down = self.origin.alt_m - p[6]
        yaw = p[3] if math.isfinite(p[3]) else None
        return self._decision_out(msg, link, d.MAV_CMD_DO_REPOSITION,
                                  logic.reposition(now, s, north, east, down, yaw))

    def _set_mode_command(self, msg, now, link, p):
        logic = self.logic
        if not all(math.isfinite(v) for v in p[:3]):
            return self._decision_out(msg, link, d.MAV_CMD_DO_SET_MODE,
                                      Decision(DENIED, "Set mode: bad parameters"))
        if not int(p[0]) & d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return self._decision_out(msg, link, d.MAV_CMD_DO_SET_MODE,
                                      Decision(DENIED, "Set mode: custom mode flag not set"))
        if isinstance(logic, Px4Logic):
            mode = logic.mode_from_numbers(int(p[1]), int(p[2]))
        else:
            mode = logic.mode_from_number(int(p[1]))
        out = []
        if self.flavor == "px4" and self.params["SIM_SETMODE_ACKS"] >= 2:
            out.append(self._ack(msg, link, d.MAV_CMD_DO_SET_MODE, ACCEPTED))
        return out + self._decision_out(msg, link, d.MAV_CMD_DO_SET_MODE,
                                        logic.set_mode(now, self.state, mode))

    def _set_interval(self, msg, link, command, p):
        mid = int(p[0]) if math.isfinite(p[0]) else -1
        if mid not in self._builders or link not in self._links or not math.isfinite(p[1]):
            return [self._ack(msg, link, command, FAILED)]
        interval_us = p[1]
        if interval_us < 0:
            self._schedule(link, mid, None)
        elif interval_us == 0:   # the default rate
            defaults = ARDUPILOT_RATES if self.flavor == "ardupilot" else PX4_ONBOARD_RATES
            hz = defaults.get(mid)
            self._schedule(link, mid, None if hz is None else 1.0 / hz)
        else:
            self._schedule(link, mid, max(interval_us / 1e6, 0.001))
        return [self._ack(msg, link, command, ACCEPTED)]

    def _on_set_mode(self, msg, now, link):
        if msg.target_system not in (0, self.system_id):
            self.counters["ignored_wrong_target"] += 1
            return []
        logic = self.logic
        if isinstance(logic, Px4Logic):
            mode = logic.mode_from_numbers((msg.custom_mode >> 16) & 0xFF, (msg.custom_mode >> 24) & 0xFF)
        else:
            mode = logic.mode_from_number(msg.custom_mode)
        decision = logic.set_mode(now, self.state, mode)
        out = []
        if decision.reason and not decision.accepted:
            out.append(self._say(SEVERITY_CRITICAL, decision.reason))
        if self.flavor == "ardupilot":   # ArduPilot acks SET_MODE with COMMAND_ACK(11)
            out.append(self._ack(msg, link, d.MAVLINK_MSG_ID_SET_MODE, decision.result))
        return out

    def _on_request_data_stream(self, msg, now, link):
        if self.flavor != "ardupilot" or not self._for_us(msg.target_system, msg.target_component, "stream"):
            return []
        group = ARDUPILOT_STREAM_GROUPS.get(msg.req_stream_id, ())
        if link not in self._links:
            return []
        for mid in group:
            stop = msg.start_stop == 0 or msg.req_message_rate == 0
            self._schedule(link, mid, None if stop else 1.0 / msg.req_message_rate)
        return []

    # --- parameters, mission, time ----------------------------------------------------
    def _param_value(self, name: str, link: str) -> Outgoing:
        spec = self.params.spec(name)
        value = self.params[name]
        if spec.param_type == PARAM_TYPE_INT32 and self.flavor == "px4":
            value = struct.unpack("<f", struct.pack("<i", int(value)))[0]   # PX4: bytewise
        return Outgoing(link, d.MAVLink_param_value_message(
            name.encode("ascii"), value, spec.param_type, len(self.params), self.params.index_of(name)))

    def _decode_param(self, name: str, raw: float) -> float:
        spec = self.params.spec(name)
        if spec.param_type == PARAM_TYPE_INT32 and self.flavor == "px4":
            return float(struct.unpack("<i", struct.pack("<f", raw))[0])
        return raw

    def _on_param_request_list(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "param"):
            return []
        return [self._param_value(name, link) for name in self.params.names()]

    def _on_param_request_read(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "param"):
            return []
        name = self.params.name_at(msg.param_index) if msg.param_index >= 0 else _text(msg.param_id)
        if name is None or name not in self.params:
            self.counters["unknown_param"] += 1
            return []
        return [self._param_value(name, link)]

    def _on_param_set(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "param"):
            return []
        name = _text(msg.param_id)
        if name not in self.params:
            self.counters["unknown_param"] += 1
            return [self._say(SEVERITY_WARNING, f"Unknown parameter {name}")]
        if not self.params.set(name, self._decode_param(name, msg.param_value)):
            self.counters["rejected_param"] += 1
        # the PARAM_VALUE goes to every link, as both autopilots broadcast changes
        reply = self._param_value(name, link)
        return [Outgoing(None, reply.message)]

    def _on_mission(self, msg, now, link):
        """Every MISSION_* message addressed to us goes to the FENCE / RALLY server
        (sim.autopilot.mission_server; the plain MISSION type is refused there)."""
        if not self._for_us(msg.target_system, msg.target_component, "mission"):
            return []
        handler = {"MISSION_COUNT": self.missions.count, "MISSION_ITEM_INT": self.missions.item,
                   "MISSION_ITEM": self.missions.item, "MISSION_REQUEST_LIST": self.missions.request_list,
                   "MISSION_REQUEST_INT": self.missions.request, "MISSION_REQUEST": self.missions.request,
                   "MISSION_ACK": self.missions.ack, "MISSION_CLEAR_ALL": self.missions.clear_all}[msg.get_type()]
        return handler(msg, now, link)

    def _on_timesync(self, msg, now, link):
        if msg.tc1 != 0:
            return []   # an answer to someone's request, not a request
        return [Outgoing(link, d.MAVLink_timesync_message(int(now * 1e9), msg.ts1))]
