"""What the autopilot reports: the telemetry messages built from the vehicle state.

HEARTBEAT: MAV_TYPE_QUADROTOR; autopilot MAV_AUTOPILOT_PX4 (12) or
MAV_AUTOPILOT_ARDUPILOTMEGA (3); base_mode CUSTOM_MODE_ENABLED | SAFETY_ARMED...;
custom_mode from the flavor's flight logic (sim.autopilot.px4, sim.autopilot.ardupilot).
ArduPilot sends GPS_GLOBAL_ORIGIN and HOME_POSITION once when the EKF origin
is set (AP_AHRS set_home / set_origin -> gcs().send_message(MSG_HOME / MSG_ORIGIN)).

`Telemetry` is the part of sim.autopilot.autopilot.Autopilot that turns its state into
messages: each `*_fields` method gives a message's constructor arguments in
order (None = not sent now), the others build the message object.
"""

from __future__ import annotations

import math

from companion.core.frames import EARTH_RADIUS_M, GeoOrigin
from companion.mavlink import dialect as d
from sim.autopilot.setpoints import YAW_BIT, YAW_RATE_BIT

PX4_VERSION = (1 << 24) | (17 << 16) | (0 << 8) | 255        # v1.17.0 official
ARDUPILOT_VERSION = (4 << 24) | (6 << 16) | (0 << 8) | 255   # Copter 4.6.0 official

SENSORS = (d.MAV_SYS_STATUS_SENSOR_3D_GYRO | d.MAV_SYS_STATUS_SENSOR_3D_ACCEL
           | d.MAV_SYS_STATUS_SENSOR_3D_MAG | d.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
           | d.MAV_SYS_STATUS_SENSOR_GPS | d.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
           | d.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION | d.MAV_SYS_STATUS_SENSOR_YAW_POSITION
           | d.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL | d.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
           | d.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS | d.MAV_SYS_STATUS_AHRS
           | d.MAV_SYS_STATUS_PREARM_CHECK)
NEED_POSITION_SENSORS = (d.MAV_SYS_STATUS_SENSOR_GPS | d.MAV_SYS_STATUS_AHRS
                         | d.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL | d.MAV_SYS_STATUS_PREARM_CHECK)


class GeoProjection:
    """Scalar azimuthal-equidistant projection (the one companion.core.frames uses),
    fast enough for 50 Hz GLOBAL_POSITION_INT without numpy per call."""

    def __init__(self, origin: GeoOrigin):
        self.origin = origin
        self.lat0 = math.radians(origin.lat_deg)
        self.lon0 = math.radians(origin.lon_deg)
        self.sin_lat0, self.cos_lat0 = math.sin(self.lat0), math.cos(self.lat0)

    def to_geodetic(self, north_m: float, east_m: float) -> tuple[float, float]:
        x, y = north_m / EARTH_RADIUS_M, east_m / EARTH_RADIUS_M
        c = math.hypot(x, y)
        if c == 0.0:
            return self.origin.lat_deg, self.origin.lon_deg
        sin_c, cos_c = math.sin(c), math.cos(c)
        lat = math.asin(cos_c * self.sin_lat0 + x * sin_c * self.cos_lat0 / c)
        lon = self.lon0 + math.atan2(y * sin_c, c * self.cos_lat0 * cos_c - x * self.sin_lat0 * sin_c)
        return math.degrees(lat), math.degrees(lon)


class Telemetry:
    """The message builders (a mixin of sim.autopilot.autopilot.Autopilot: reads its
    `state`, `logic`, `target`, `origin`, `_geo`, `_now` and battery use)."""

    def _time_ms(self) -> int:
        return int(self._now * 1000.0) & 0xFFFFFFFF

    def _position_known(self) -> bool:
        return self.logic.estimator_ready(self._now)

    # Each *_fields method gives a message's constructor arguments in order.
    def _heartbeat_fields(self):
        logic = self.logic
        autopilot = d.MAV_AUTOPILOT_PX4 if self.flavor == "px4" else d.MAV_AUTOPILOT_ARDUPILOTMEGA
        return (d.MAV_TYPE_QUADROTOR, autopilot, logic.base_mode(),
                logic.custom_mode(), logic.system_status(self._now), 3)

    def _sys_status_fields(self):
        health = SENSORS if self._position_known() else SENSORS & ~NEED_POSITION_SENSORS
        remaining = self._battery_remaining()
        voltage_mv = int(4 * (3.5 + 0.7 * remaining / 100.0) * 1000)
        current_ca = int(1500 if self.logic.armed else 50)
        return (SENSORS, SENSORS, health, 200, voltage_mv, current_ca,
                remaining, 0, 0, 0, 0, 0, 0, 0, 0, 0)

    def _battery_remaining(self) -> int:
        return max(0, min(100, int(round(100.0 * (1.0 - self.consumed_mah / self.battery_capacity_mah)))))

    def _extended_sys_state_fields(self):
        return (d.MAV_VTOL_STATE_UNDEFINED, self.logic.landed_state(self.state))

    def _attitude_fields(self):
        s = self.state
        return (self._time_ms(), s.roll_rad, s.pitch_rad, s.yaw_rad, s.p_rad_s, s.q_rad_s, s.r_rad_s)

    def _local_position_fields(self):
        if not self._position_known():
            return None   # no LOCAL_POSITION_NED before the EKF has an origin
        s = self.state
        return (self._time_ms(), s.north_m, s.east_m, s.down_m, s.v_north_m_s, s.v_east_m_s, s.v_down_m_s)

    def _home_down(self) -> float:
        home = self.logic.home_ned
        return home[2] if home else 0.0

    def _global_position_fields(self):
        if not self._position_known():
            return None
        s = self.state
        lat, lon = self._geo.to_geodetic(s.north_m, s.east_m)
        hdg = int(round(math.degrees(s.yaw_rad) * 100.0)) % 36000
        return (
            self._time_ms(), int(round(lat * 1e7)), int(round(lon * 1e7)),
            int(round((self.origin.alt_m - s.down_m) * 1000.0)),
            int(round((self._home_down() - s.down_m) * 1000.0)),
            int(round(s.v_north_m_s * 100.0)), int(round(s.v_east_m_s * 100.0)),
            int(round(s.v_down_m_s * 100.0)), hdg)

    def _gps_raw_fields(self):
        s = self.state
        lat, lon = self._geo.to_geodetic(s.north_m, s.east_m)
        ground = math.hypot(s.v_north_m_s, s.v_east_m_s)
        cog = int(round(math.degrees(math.atan2(s.v_east_m_s, s.v_north_m_s)) * 100.0)) % 36000
        alt_mm = int(round((self.origin.alt_m - s.down_m) * 1000.0))
        return (
            int(self._now * 1e6), d.GPS_FIX_TYPE_3D_FIX, int(round(lat * 1e7)), int(round(lon * 1e7)),
            alt_mm, 80, 120, int(round(ground * 100.0)), cog, 12, alt_mm, 500, 800, 200, 0, 0)

    def _altitude_fields(self):
        s = self.state
        amsl = self.origin.alt_m - s.down_m
        return (int(self._now * 1e6), amsl, amsl, -s.down_m, self._home_down() - s.down_m, math.nan,
                max(0.0, self._home_down() - s.down_m))

    def _battery(self):
        remaining = self._battery_remaining()
        cell_mv = int((3.5 + 0.7 * remaining / 100.0) * 1000)
        cells = [cell_mv] * 4 + [65535] * 6
        return d.MAVLink_battery_status_message(
            0, d.MAV_BATTERY_FUNCTION_ALL, d.MAV_BATTERY_TYPE_LIPO, 32767, cells,
            1500 if self.logic.armed else 50, int(self.consumed_mah), -1, remaining,
            0, d.MAV_BATTERY_CHARGE_STATE_OK, [0, 0, 0, 0], 0, 0)

    def _home_position(self):
        home = self.logic.home_ned
        if home is None:
            return None
        lat, lon = self._geo.to_geodetic(home[0], home[1])
        return d.MAVLink_home_position_message(
            int(round(lat * 1e7)), int(round(lon * 1e7)), int(round((self.origin.alt_m - home[2]) * 1000)),
            home[0], home[1], home[2], [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, int(self._now * 1e6))

    def _gps_origin(self):
        if not self._position_known():
            return None
        o = self.origin
        return d.MAVLink_gps_global_origin_message(int(round(o.lat_deg * 1e7)), int(round(o.lon_deg * 1e7)),
                                                   int(round(o.alt_m * 1000)), int(self._now * 1e6))

    def _position_target_fields(self):
        t = self.target
        if t is None:
            return None
        values, mask = [], 0
        for bit, value in ((1, t.north_m), (2, t.east_m), (4, t.down_m), (8, t.v_north_m_s),
                           (16, t.v_east_m_s), (32, t.v_down_m_s), (64, t.a_north_m_s2),
                           (128, t.a_east_m_s2), (256, t.a_down_m_s2), (YAW_BIT, t.yaw_rad),
                           (YAW_RATE_BIT, t.yaw_rate_rad_s)):
            if value is None:
                mask |= bit
                values.append(0.0)
            else:
                values.append(value)
        return (self._time_ms(), d.MAV_FRAME_LOCAL_NED, mask, *values)

    def _vfr_hud_fields(self):
        s = self.state
        ground = math.hypot(s.v_north_m_s, s.v_east_m_s)
        heading = int(round(math.degrees(s.yaw_rad))) % 360
        return (ground, ground, heading, 50 if self.logic.armed else 0,
                self.origin.alt_m - s.down_m, -s.v_down_m_s)

    def _autopilot_version(self):
        caps = (d.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | d.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | d.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT | d.MAV_PROTOCOL_CAPABILITY_MISSION_INT
                | d.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | d.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT)
        if self.flavor == "px4":
            caps |= d.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
            version = PX4_VERSION
        else:
            caps |= d.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
            version = ARDUPILOT_VERSION
        return d.MAVLink_autopilot_version_message(
            caps, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0x5157494C444C4946 + self.system_id,
            [0] * 18)


def object_builder(cls, fields):
    """A builder of the message object from a *_fields method."""
    def build():
        values = fields()
        return None if values is None else cls(*values)
    return build
