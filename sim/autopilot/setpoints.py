"""SET_POSITION_TARGET_LOCAL_NED / _GLOBAL_INT -> a controller target, per flavor.

* PX4 (mavlink_receiver.cpp handle_message_set_position_target_local_ned,
  docs offboard.md "Copter/VTOL"): frames LOCAL_NED and BODY_NED only; in
  LOCAL_NED each ignore bit blanks its own axis (NaN in PX4); in BODY_NED
  velocity and acceleration are rotated by the attitude and position is
  unused; FORCE_SET with an acceleration is refused ("force not supported");
  no position, velocity or acceleration = "invalid". A valid one is proof of
  life in any mode and flown in OFFBOARD.
* ArduPilot (ArduCopter/GCS_Mavlink.cpp, wiki copter-commands-in-guided-mode):
  only in GUIDED; frames LOCAL_NED, LOCAL_OFFSET_NED, BODY_NED, BODY_OFFSET_NED
  (BODY_* rotated by heading, *_OFFSET_* and BODY_NED positions added to the
  current position, as the code does); position / velocity / acceleration
  each all-or-nothing (any ignore bit ignores the group); accepted
  combinations pos, vel, acc, pos+vel(+acc), vel+acc; anything else, an
  unknown frame or FORCE_SET: the vehicle stops and holds (mode_guided.init).
* Both: a NaN in a field the mask says to use drops the message (older PX4
  did so for any NaN; see mission-anchors §1.3) and counts it; so does a
  wrong target_system/target_component.
"""

from __future__ import annotations

import math

from companion.mavlink import dialect as d
from sim.autopilot.modes import SEVERITY_CRITICAL, Mode, has_acceleration, has_position, has_velocity
from sim.autopilot.streams import Outgoing
from sim.physics.control_target import ControlTarget
from sim.physics.dynamics import QuadState

# POSITION_TARGET_TYPEMASK (common.xml): bits IGNORE a field
POS_BITS, VEL_BITS, ACC_BITS = 0x7, 0x38, 0x1C0
FORCE_BIT, YAW_BIT, YAW_RATE_BIT = 0x200, 0x400, 0x800


def _finite(*values: float) -> bool:
    try:
        return math.isfinite(math.fsum(values))
    except (OverflowError, ValueError):
        return False


class SetpointHandlers:
    """External setpoints (a mixin of sim.autopilot.autopilot.Autopilot; `_for_us` and
    `_say` come from sim.autopilot.commands.CommandHandlers)."""

    def _on_set_position_target_local_ned(self, msg, now, link):
        if not self._for_us(msg.target_system, msg.target_component, "setpoint"):
            return []
        mask = msg.type_mask
        used = []
        if not mask & 1: used.append(msg.x)
        if not mask & 2: used.append(msg.y)
        if not mask & 4: used.append(msg.z)
        if not mask & 8: used.append(msg.vx)
        if not mask & 16: used.append(msg.vy)
        if not mask & 32: used.append(msg.vz)
        if not mask & 64: used.append(msg.afx)
        if not mask & 128: used.append(msg.afy)
        if not mask & 256: used.append(msg.afz)
        if not mask & YAW_BIT: used.append(msg.yaw)
        if not mask & YAW_RATE_BIT: used.append(msg.yaw_rate)
        if used and not _finite(*used):
            self.counters["ignored_nan_setpoint"] += 1
            return []
        if self.flavor == "px4":
            return self._px4_setpoint(msg, now, mask)
        return self._ardupilot_setpoint(msg, now, mask)

    def _px4_setpoint(self, msg, now, mask) -> list[Outgoing]:
        frame = msg.coordinate_frame
        s = self.state
        if frame == d.MAV_FRAME_LOCAL_NED:
            kw = dict(
                north_m=None if mask & 1 else msg.x, east_m=None if mask & 2 else msg.y,
                down_m=None if mask & 4 else msg.z,
                v_north_m_s=None if mask & 8 else msg.vx, v_east_m_s=None if mask & 16 else msg.vy,
                v_down_m_s=None if mask & 32 else msg.vz,
                a_north_m_s2=None if mask & 64 else msg.afx, a_east_m_s2=None if mask & 128 else msg.afy,
                a_down_m_s2=None if mask & 256 else msg.afz)
        elif frame == d.MAV_FRAME_BODY_NED:
            kw = {}
            # PX4: any ignore bit of a group ignores the whole group in BODY_NED
            if not mask & VEL_BITS:
                v = _body_to_ned(s, msg.vx, msg.vy, msg.vz)
                kw.update(v_north_m_s=v[0], v_east_m_s=v[1], v_down_m_s=v[2])
            if not mask & ACC_BITS:
                a = _body_to_ned(s, msg.afx, msg.afy, msg.afz)
                kw.update(a_north_m_s2=a[0], a_east_m_s2=a[1], a_down_m_s2=a[2])
        else:
            self.counters["ignored_bad_frame"] += 1
            return [self._say(SEVERITY_CRITICAL,
                              f"SET_POSITION_TARGET: frame {frame} unsupported")]
        target_has_acc = any(kw.get(k) is not None for k in ("a_north_m_s2", "a_east_m_s2", "a_down_m_s2"))
        if target_has_acc and mask & FORCE_BIT:
            self.counters["ignored_force_setpoint"] += 1
            return [self._say(SEVERITY_CRITICAL, "SET_POSITION_TARGET_LOCAL_NED force not supported")]
        kw["yaw_rad"] = None if mask & YAW_BIT else msg.yaw
        kw["yaw_rate_rad_s"] = None if mask & YAW_RATE_BIT else msg.yaw_rate
        target = ControlTarget(**kw)
        if not (has_position(target) or has_velocity(target) or has_acceleration(target)):
            self.counters["ignored_invalid_setpoint"] += 1
            return [self._say(SEVERITY_CRITICAL, "SET_POSITION_TARGET_LOCAL_NED invalid")]
        self.counters["setpoints"] += 1
        self.logic.external_setpoint(now, target)
        return []

    def _ardupilot_setpoint(self, msg, now, mask) -> list[Outgoing]:
        logic = self.logic
        if logic.mode != Mode.GUIDED:
            self.counters["ignored_not_guided"] += 1
            return []
        s = self.state
        frame = msg.coordinate_frame
        pos_ignore, vel_ignore, acc_ignore = bool(mask & POS_BITS), bool(mask & VEL_BITS), bool(mask & ACC_BITS)
        yaw_ignore, rate_ignore, force = bool(mask & YAW_BIT), bool(mask & YAW_RATE_BIT), bool(mask & FORCE_BIT)
        frames = (d.MAV_FRAME_LOCAL_NED, d.MAV_FRAME_LOCAL_OFFSET_NED, d.MAV_FRAME_BODY_NED,
                  d.MAV_FRAME_BODY_OFFSET_NED)
        if frame not in frames or (force and not acc_ignore):
            self.counters["ignored_bad_frame" if frame not in frames else "ignored_force_setpoint"] += 1
            logic.external_setpoint(now, None)
            logic.guided_target = _hold(s)
            return []
        body = frame in (d.MAV_FRAME_BODY_NED, d.MAV_FRAME_BODY_OFFSET_NED)
        offset = frame != d.MAV_FRAME_LOCAL_NED
        kw: dict = {}
        if not pos_ignore:
            n, e = (_rotate_yaw(s.yaw_rad, msg.x, msg.y) if body else (msg.x, msg.y))
            z = msg.z
            if offset:
                n, e, z = n + s.north_m, e + s.east_m, z + s.down_m
            kw.update(north_m=n, east_m=e, down_m=z)
        if not vel_ignore:
            vn, ve = _rotate_yaw(s.yaw_rad, msg.vx, msg.vy) if body else (msg.vx, msg.vy)
            kw.update(v_north_m_s=vn, v_east_m_s=ve, v_down_m_s=msg.vz)
        if not acc_ignore:
            an, ae = _rotate_yaw(s.yaw_rad, msg.afx, msg.afy) if body else (msg.afx, msg.afy)
            kw.update(a_north_m_s2=an, a_east_m_s2=ae, a_down_m_s2=msg.afz)
        if not yaw_ignore:
            kw["yaw_rad"] = _wrap_pi(msg.yaw + (s.yaw_rad if body else 0.0))
        if not rate_ignore:
            kw["yaw_rate_rad_s"] = msg.yaw_rate
        valid = (not pos_ignore and not vel_ignore) or (pos_ignore and not vel_ignore) or \
            (pos_ignore and vel_ignore and not acc_ignore) or \
            (not pos_ignore and vel_ignore and acc_ignore)
        if not valid:
            self.counters["ignored_invalid_setpoint"] += 1
            logic.external_setpoint(now, None)
            logic.guided_target = _hold(s)
            return []
        if "yaw_rad" not in kw and "yaw_rate_rad_s" not in kw:
            kw["yaw_rad"] = s.yaw_rad   # ArduPilot's auto_yaw holds the heading
        self.counters["setpoints"] += 1
        logic.external_setpoint(now, ControlTarget(**kw))
        return []

    def _on_set_position_target_global_int(self, msg, now, link):
        """Global targets: converted to LOCAL_NED about the EKF origin, then as above."""
        if not self._for_us(msg.target_system, msg.target_component, "setpoint"):
            return []
        mask = msg.type_mask
        north = east = down = 0.0
        if not mask & POS_BITS:
            lat, lon = msg.lat_int / 1e7, msg.lon_int / 1e7
            north, east, _ = self.origin.to_ned(lat, lon)
            if msg.coordinate_frame in (d.MAV_FRAME_GLOBAL, d.MAV_FRAME_GLOBAL_INT):
                down = self.origin.alt_m - msg.alt
            elif msg.coordinate_frame in (d.MAV_FRAME_GLOBAL_RELATIVE_ALT, d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT):
                home_down = self.logic.home_ned[2] if self.logic.home_ned else 0.0
                down = home_down - msg.alt
            else:
                self.counters["ignored_bad_frame"] += 1
                return []
        local = d.MAVLink_set_position_target_local_ned_message(
            msg.time_boot_ms, msg.target_system, msg.target_component, d.MAV_FRAME_LOCAL_NED, mask,
            north, east, down, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy, msg.afz, msg.yaw, msg.yaw_rate)
        local._header = msg._header
        return self._on_set_position_target_local_ned(local, now, link)


def _hold(s: QuadState) -> ControlTarget:
    return ControlTarget(north_m=s.north_m, east_m=s.east_m, down_m=s.down_m,
                         v_north_m_s=0.0, v_east_m_s=0.0, v_down_m_s=0.0, yaw_rad=s.yaw_rad)


def _wrap_pi(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _rotate_yaw(yaw: float, x: float, y: float) -> tuple[float, float]:
    """Heading frame (x forward, y right) -> north/east (ArduPilot rotate_body_frame_to_NE)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return x * c - y * s, x * s + y * c


def _body_to_ned(state: QuadState, x: float, y: float, z: float) -> tuple[float, float, float]:
    """FRD body -> NED with the full attitude (PX4 rotates BODY_NED setpoints by R(q))."""
    cr, sr = math.cos(state.roll_rad), math.sin(state.roll_rad)
    cp, sp = math.cos(state.pitch_rad), math.sin(state.pitch_rad)
    cy, sy = math.cos(state.yaw_rad), math.sin(state.yaw_rad)
    n = cp * cy * x + (sr * sp * cy - cr * sy) * y + (cr * sp * cy + sr * sy) * z
    e = cp * sy * x + (sr * sp * sy + cr * cy) * y + (cr * sp * sy - sr * cy) * z
    dd = -sp * x + sr * cp * y + cr * cp * z
    return n, e, dd
