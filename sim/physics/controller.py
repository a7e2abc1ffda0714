"""Cascaded multicopter controller, shaped like PX4's.

position (P) -> velocity (PID) -> acceleration -> thrust vector + yaw
-> attitude (P) -> body rates (PID) -> mixer -> 4 rotor thrusts (N).

This follows PX4's Multicopter Control Architecture (docs.px4.io,
flight_stack/controller_diagrams: "standard cascaded control architecture ...
the position loop is only used when holding position or when the requested
velocity in an axis is null") and PositionControl.cpp in mc_pos_control:
* _positionControl: vel_sp = MPC_XY_P/MPC_Z_P * position error + velocity
  feed-forward; horizontal norm limited to MPC_XY_VEL_MAX, vertical to
  MPC_Z_VEL_MAX_UP / MPC_Z_VEL_MAX_DN.
* _velocityControl: acc_sp = P*vel_error + integral - D*acceleration, plus
  the acceleration feed-forward; vertical integrator frozen while the thrust
  saturates in the error's direction, |vertical integral| <= g.
* _accelerationControl: body_z = normalize(-a_n, -a_e, g), tilt limited to
  MPC_TILTMAX_AIR, collective thrust = m (g - a_d) / body_z.z, at least
  MPC_THR_MIN.
Differences from PX4, on purpose (there is no PX4 trajectory generator in
front of this cascade, so raw OFFBOARD steps reach it):
* The P part of the position loop is also capped by a braking-distance speed
  sqrt(2 * brake_fraction * a_max * |error|), and the acceleration setpoint is
  limited to MPC_ACC_HOR_MAX / MPC_ACC_UP_MAX / MPC_ACC_DOWN_MAX.
* Horizontal anti-windup freezes the integrator while the acceleration is
  limited (PX4 uses tracking anti-windup with gain 2/P), vertical also while
  the vertical acceleration limit holds; MPC_XY_VEL_P_ACC is 2.5, not 1.8.
  Together: a 10 m step settles in ~3 s with ~1% overshoot.
* Attitude control uses Euler-angle errors mapped to body rates through the
  inverse of the paper's eqs. 1-3, not PX4's quaternion reduced attitude;
  fine within the 45 degree tilt limit.
* Rate gains are physical (angular acceleration per rate error, times the
  inertia, plus the gyroscopic term of eqs. 10-12), not PX4's normalised ones.
* yaw None holds the yaw captured when yaw control was given up (PX4 takes
  the current yaw every cycle, which drifts); yaw_rate alone integrates the
  held yaw. An axis with no position, velocity or acceleration setpoint
  (PX4 rejects that setpoint as invalid) brakes to zero velocity.

API
* `ControlTarget` (frozen, sim.physics.control_target): per-axis position / velocity / acceleration NED,
  `yaw_rad`, `yaw_rate_rad_s`; None = not controlled, like PX4's NaN fields.
  Per axis: position given -> position control with the velocity (if any) as
  feed-forward; else velocity given -> velocity control; else acceleration
  given -> acceleration only. Acceleration, when given, is always added as
  feed-forward. Non-finite values raise companion.core.errors.InvalidInput.
* `ControllerParams` (frozen, sim.physics.controller_params): gains and
  limits, PX4 defaults where they exist.
* `Controller(vehicle, params)`: `update(state, target, dt) -> (f1, f2, f3, f4)`
  rotor thrust commands in newtons (rotor order as sim.physics.dynamics), `reset()`
  on arming, `idle()` for armed-on-the-ground. After update the setpoints it
  used are readable: `velocity_setpoint_ned`, `acceleration_setpoint_ned`,
  `attitude_setpoint_rad`, `thrust_setpoint_n`.
* sim.physics.mixer: `mix(vehicle, thrust_n, tau_p, tau_q, tau_r)`, the
  quad-X allocator the cascade ends in, and `MOTORS_OFF`, (0, 0, 0, 0) for a
  disarmed vehicle.
"""

from __future__ import annotations

import logging
import math
from typing import TYPE_CHECKING

from companion.core.errors import InvalidInput
from sim.physics.control_target import ControlTarget
from sim.physics.controller_params import ControllerParams
from sim.physics.dynamics import QuadState
from sim.physics.mixer import allocate, mixer_constants

if TYPE_CHECKING:   # type hints only: importing sim.physics.vehicle would pull in the YAML reader
    from sim.physics.vehicle import VehicleParams

log = logging.getLogger(__name__)


def _wrap_pi(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Controller:
    """The cascade with its integrators. Pure apart from its own state.

    Written with plain floats, one axis per line: it runs every physics step,
    and this is several times faster than lists or small numpy arrays
    (tools/bench_physics.py). For the same reason `update` is one function
    (sections in cascade order) working on locals, with the gains unpacked
    from one tuple and what depends only on the target worked out once per
    target object: method calls and attribute lookups were half its cost.
    """

    def __init__(self, vehicle: VehicleParams, params: ControllerParams | None = None) -> None:
        self.vehicle = vehicle
        self.params = c = params if params is not None else ControllerParams()
        # Constants of the hot path, worked out once.
        self._g = vehicle.gravity_m_s2
        self._tan_tilt = math.tan(c.tilt_max_rad)
        self._tan_tilt_land = math.tan(c.tilt_max_land_rad)
        self._thrust_lo = c.thrust_min * vehicle.max_total_thrust_n
        self._thrust_hi = c.thrust_max * vehicle.max_total_thrust_n
        self._brake_xy = c.brake_fraction * c.acc_max_xy_m_s2
        self._brake_up = c.brake_fraction * c.acc_max_up_m_s2       # braking a descent
        self._brake_down = c.brake_fraction * c.acc_max_down_m_s2   # braking a climb
        self._mixer = mixer_constants(vehicle)
        self._k = (c.pos_p_xy, c.pos_p_z, c.vel_p_xy, c.vel_i_xy, c.vel_d_xy, c.vel_p_z, c.vel_i_z,
                   c.vel_d_z, c.vel_max_xy_m_s, c.vel_max_up_m_s, c.vel_max_down_m_s,
                   c.acc_max_xy_m_s2, c.acc_max_up_m_s2, c.acc_max_down_m_s2, c.position_derivative_ff,
                   c.att_p_roll, c.att_p_pitch, c.att_p_yaw, c.rate_max_rp_rad_s, c.rate_max_yaw_rad_s,
                   c.rate_p_rp, c.rate_i_rp, c.rate_d_rp, c.rate_p_yaw, c.rate_i_yaw,
                   c.rate_int_max_rad_s2, self._g, self._tan_tilt, self._tan_tilt_land,
                   self._thrust_lo, self._thrust_hi, self._brake_xy, self._brake_up, self._brake_down,
                   vehicle.mass_kg, vehicle.ixx_kg_m2, vehicle.iyy_kg_m2, vehicle.izz_kg_m2)
        self._target_ref: ControlTarget | None = None
        self._target_values: tuple = ()
        self.reset()

    def reset(self) -> None:
        """Forget integrators, derivative history and the held yaw (call on arming)."""
        self._int_n = self._int_e = self._int_d = 0.0      # velocity loop (m/s^2)
        self._int_p = self._int_q = self._int_r = 0.0      # rate loop (rad/s^2)
        self._prev_vel: tuple[float, float, float] | None = None
        self._prev_pq: tuple[float, float] | None = None
        self._yaw_hold: float | None = None
        self._rp_saturated = False
        self._yaw_saturated = False
        self.velocity_setpoint_ned = (0.0, 0.0, 0.0)
        self.acceleration_setpoint_ned = (0.0, 0.0, 0.0)
        self.attitude_setpoint_rad = (0.0, 0.0, 0.0)
        self.thrust_setpoint_n = 0.0

    def idle(self) -> tuple[float, float, float, float]:
        """Armed on the ground: integrators cleared, rotors at idle thrust."""
        self.reset()
        f = self.params.idle_throttle * self.vehicle.motor_max_thrust_n
        return (f, f, f, f)

    def _unpack_target(self, t: ControlTarget) -> tuple:
        """What the cycle needs from a target; pure, so worked out once per target."""
        lim = self.params.rate_max_yaw_rad_s
        rate = t.yaw_rate_rad_s
        rate = 0.0 if rate is None else min(max(rate, -lim), lim)
        pn, pe, fn, fe, an, ae = t.north_m, t.east_m, t.v_north_m_s, t.v_east_m_s, t.a_north_m_s2, t.a_east_m_s2
        pd, fd, ad = t.down_m, t.v_down_m_s, t.a_down_m_s2
        return (pn, pe, pd, fn, fe, fd, an, ae, ad,
                None if t.yaw_rad is None else _wrap_pi(t.yaw_rad), rate, t.yaw_rate_rad_s is not None,
                # axes on the velocity loop: position or velocity given, or nothing at all
                pn is not None or fn is not None or an is None,
                pe is not None or fe is not None or ae is None,
                pd is not None or fd is not None or ad is None)

    def update(self, state: QuadState, target: ControlTarget,
               dt: float) -> tuple[float, float, float, float]:
        """One control cycle of `dt` seconds -> rotor thrust commands (N).

        Hot path: one function on locals, see tools/bench_physics.py. It runs
        every physics step; its sections follow the cascade in order, and it
        stays one function because method calls and attribute lookups were
        half its cost (see the class docstring).
        """
        if not dt > 0.0 or not math.isfinite(dt):
            raise InvalidInput("dt", dt, "must be a finite number > 0")
        (north, east, down, vn, ve, vd, roll, pitch, yaw, p, q, r, _, on_ground) = state
        if not math.isfinite(north + east + down + vn + ve + vd + roll + pitch + yaw + p + q + r):
            raise InvalidInput("state", state, "non-finite value")
        if target is not self._target_ref:
            self._target_values = self._unpack_target(target)
            self._target_ref = target
        (pn, pe, pd, fn, fe, fd, an, ae, ad, yaw_target, yaw_rate_ff, yaw_rate_given,
         loop_n, loop_e, loop_d) = self._target_values
        (pos_p_xy, pos_p_z, vel_p_xy, vel_i_xy, vel_d_xy, vel_p_z, vel_i_z, vel_d_z, vel_max_xy,
         vel_max_up, vel_max_down, acc_max_xy, acc_max_up, acc_max_down, derivative_ff,
         att_p_roll, att_p_pitch, att_p_yaw, rate_max_rp, rate_max_yaw, rate_p_rp, rate_i_rp,
         rate_d_rp, rate_p_yaw, rate_i_yaw, rate_int_max, g, tan_tilt, tan_tilt_land, thrust_lo,
         thrust_hi, brake_xy, brake_up, brake_down, mass, ix, iy, iz) = self._k

        # -- yaw setpoint and yaw-rate feed-forward --------------------------------------
        if yaw_target is not None:
            self._yaw_hold = None
            yaw_sp = yaw_target
        else:
            if self._yaw_hold is None:
                self._yaw_hold = yaw
            if yaw_rate_given:
                self._yaw_hold = _wrap_pi(self._yaw_hold + yaw_rate_ff * dt)
            yaw_sp = self._yaw_hold

        # -- position P -> limited velocity setpoint -> velocity PID -> acceleration -----
        # Per axis: position given -> position loop (+ velocity feed-forward); else
        # velocity given -> velocity loop; else acceleration given -> that
        # acceleration alone; nothing given -> velocity loop to zero.
        # P part, capped at the braking-distance speed sqrt(2 a |e|) (module
        # docstring); dn/de/dd is its time derivative for a still target,
        # fed forward only if position_derivative_ff.
        sp_n = sp_e = sp_d = 0.0
        dn = de = dd = 0.0
        if pn is not None or pe is not None:
            e_n = pn - north if pn is not None else 0.0
            e_e = pe - east if pe is not None else 0.0
            e_xy = math.hypot(e_n, e_e)
            cap = math.sqrt(2.0 * brake_xy * e_xy)
            if pos_p_xy * e_xy > cap > 0.0:
                ux, uy = e_n / e_xy, e_e / e_xy
                sp_n, sp_e = ux * cap, uy * cap
                k = -brake_xy * (vn * ux + ve * uy) / cap
                dn, de = k * ux, k * uy
            else:
                sp_n, sp_e = pos_p_xy * e_n, pos_p_xy * e_e
                dn, de = -pos_p_xy * vn, -pos_p_xy * ve
            if pn is None:
                dn = 0.0
            if pe is None:
                de = 0.0
        if pd is not None:
            e_d = pd - down
            brake = brake_up if e_d > 0.0 else brake_down
            cap = math.sqrt(2.0 * brake * abs(e_d))
            if pos_p_z * abs(e_d) > cap > 0.0:
                sp_d = cap if e_d > 0.0 else -cap
                dd = -brake * vd / cap
            else:
                sp_d = pos_p_z * e_d
                dd = -pos_p_z * vd

        # Velocity setpoint = P part + feed-forward, within MPC_XY_VEL_MAX / MPC_Z_VEL_MAX_*.
        if fn is not None:
            sp_n += fn
        if fe is not None:
            sp_e += fe
        if fd is not None:
            sp_d += fd
        norm = math.hypot(sp_n, sp_e)
        if norm > vel_max_xy:
            sp_n *= vel_max_xy / norm
            sp_e *= vel_max_xy / norm
            dn = de = 0.0              # on the speed limit the setpoint is still
        if sp_d < -vel_max_up:
            sp_d, dd = -vel_max_up, 0.0
        elif sp_d > vel_max_down:
            sp_d, dd = vel_max_down, 0.0
        if not derivative_ff:
            dn = de = dd = 0.0
        self.velocity_setpoint_ned = (sp_n, sp_e, sp_d)

        # Velocity derivative from the last cycle (the D term works on it, as PX4's does).
        prev = self._prev_vel
        self._prev_vel = (vn, ve, vd)
        if prev is None:
            acc_n = acc_e = acc_d = 0.0
        else:
            acc_n, acc_e, acc_d = (vn - prev[0]) / dt, (ve - prev[1]) / dt, (vd - prev[2]) / dt

        err_n = err_e = err_d = 0.0
        req_n = req_e = req_d = 0.0
        if loop_n:
            err_n = sp_n - vn
            req_n = vel_p_xy * err_n + self._int_n - vel_d_xy * acc_n + dn
        else:
            self._int_n = 0.0
        if loop_e:
            err_e = sp_e - ve
            req_e = vel_p_xy * err_e + self._int_e - vel_d_xy * acc_e + de
        else:
            self._int_e = 0.0
        if loop_d:
            err_d = sp_d - vd
            req_d = vel_p_z * err_d + self._int_d - vel_d_z * acc_d + dd
        else:
            self._int_d = 0.0
        if an is not None:
            req_n += an
        if ae is not None:
            req_e += ae
        if ad is not None:
            req_d += ad

        # -- acceleration setpoint -> collective thrust (N) and roll/pitch setpoints -----
        a_n, a_e, a_d = req_n, req_e, req_d
        a_xy = math.hypot(a_n, a_e)
        if a_xy > acc_max_xy:
            a_n *= acc_max_xy / a_xy
            a_e *= acc_max_xy / a_xy
        if a_d < -acc_max_up:
            a_d = -acc_max_up
        elif a_d > acc_max_down:
            a_d = acc_max_down

        # Body z axis in NED (PX4: gravity alone sets the vertical part of the direction),
        # tilted at most MPC_TILTMAX_AIR (MPC_TILTMAX_LND until it leaves the ground,
        # so a take-off towards a distant point does not tip over on lift-off).
        bz_n, bz_e = -a_n, -a_e
        horiz = math.hypot(bz_n, bz_e)
        max_horiz = (tan_tilt_land if on_ground else tan_tilt) * g
        if horiz > max_horiz:
            bz_n *= max_horiz / horiz
            bz_e *= max_horiz / horiz
            horiz = max_horiz
        norm = math.sqrt(horiz * horiz + g * g)
        bz_n, bz_e, bz_d = bz_n / norm, bz_e / norm, g / norm

        thrust = mass * (g - a_d) / bz_d
        if thrust < thrust_lo:
            thrust = thrust_lo
        elif thrust > thrust_hi:
            thrust = thrust_hi

        # Integrators: frozen on the ground and while the output they feed saturates
        # in the error's direction (thrust or vertical acceleration limit; horizontal
        # acceleration/tilt limit). PX4 freezes vertically the same way and uses a
        # tracking anti-windup horizontally; freezing settles raw OFFBOARD steps faster.
        if not on_ground:
            if loop_d:
                low = thrust <= thrust_lo or req_d > acc_max_down
                high = thrust >= thrust_hi or req_d < -acc_max_up
                if not ((low and err_d >= 0.0) or (high and err_d <= 0.0)):
                    i_d = self._int_d + vel_i_z * err_d * dt
                    self._int_d = i_d if -g < i_d < g else (-g if i_d <= -g else g)
            # Horizontal acceleration this thrust really makes (keeping a_d).
            scale = (g - a_d) / bz_d
            made = (bz_n * bz_n + bz_e * bz_e) * scale * scale
            if req_n * req_n + req_e * req_e <= made * 1.0001 + 1e-9:
                lim = acc_max_xy
                if loop_n:
                    i_n = self._int_n + vel_i_xy * err_n * dt
                    self._int_n = i_n if -lim < i_n < lim else (-lim if i_n <= -lim else lim)
                if loop_e:
                    i_e = self._int_e + vel_i_xy * err_e * dt
                    self._int_e = i_e if -lim < i_e < lim else (-lim if i_e <= -lim else lim)
        self.acceleration_setpoint_ned = (a_n, a_e, a_d)

        # Roll/pitch that put the body z axis there, given the yaw setpoint's heading:
        # rotate by -yaw, then (cos r sin p, -sin r, cos r cos p) = that vector.
        cy, sy = math.cos(yaw_sp), math.sin(yaw_sp)
        zx = cy * bz_n + sy * bz_e
        zy = -sy * bz_n + cy * bz_e
        roll_sp = -math.asin(zy if -1.0 < zy < 1.0 else (-1.0 if zy <= -1.0 else 1.0))
        pitch_sp = math.atan2(zx, bz_d)
        self.attitude_setpoint_rad = (roll_sp, pitch_sp, yaw_sp)
        self.thrust_setpoint_n = thrust

        # -- attitude: Euler-angle P loop -> body-rate setpoints (inverse of eqs. 1-3) ---
        roll_dot = att_p_roll * (roll_sp - roll)
        pitch_dot = att_p_pitch * (pitch_sp - pitch)
        yaw_dot = att_p_yaw * _wrap_pi(yaw_sp - yaw) + yaw_rate_ff
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        p_sp = roll_dot - yaw_dot * sp
        q_sp = pitch_dot * cr + yaw_dot * sr * cp
        r_sp = -pitch_dot * sr + yaw_dot * cr * cp
        lim, lim_r = rate_max_rp, rate_max_yaw
        p_sp = p_sp if -lim < p_sp < lim else (-lim if p_sp <= -lim else lim)
        q_sp = q_sp if -lim < q_sp < lim else (-lim if q_sp <= -lim else lim)
        r_sp = r_sp if -lim_r < r_sp < lim_r else (-lim_r if r_sp <= -lim_r else lim_r)

        # -- rates: body-rate PID -> torques (N m), cancelling eqs. 10-12's coupling -----
        prev = self._prev_pq
        self._prev_pq = (p, q)
        if prev is None:
            dp = dq = 0.0
        else:
            dp, dq = (p - prev[0]) / dt, (q - prev[1]) / dt
        e_p, e_q, e_r = p_sp - p, q_sp - q, r_sp - r
        if not on_ground:
            lim = rate_int_max
            if not self._rp_saturated:
                i_p = self._int_p + rate_i_rp * e_p * dt
                i_q = self._int_q + rate_i_rp * e_q * dt
                self._int_p = i_p if -lim < i_p < lim else (-lim if i_p <= -lim else lim)
                self._int_q = i_q if -lim < i_q < lim else (-lim if i_q <= -lim else lim)
            if not self._yaw_saturated:
                i_r = self._int_r + rate_i_yaw * e_r * dt
                self._int_r = i_r if -lim < i_r < lim else (-lim if i_r <= -lim else lim)
        alpha_p = rate_p_rp * e_p + self._int_p - rate_d_rp * dp
        alpha_q = rate_p_rp * e_q + self._int_q - rate_d_rp * dq
        alpha_r = rate_p_yaw * e_r + self._int_r
        tau_p = ix * alpha_p - (iy - iz) * q * r
        tau_q = iy * alpha_q - (iz - ix) * p * r
        tau_r = iz * alpha_r - (ix - iy) * p * q

        # -- mixer ----------------------------------------------------------------------
        commands, rp_share, yaw_share = allocate(self._mixer, thrust, tau_p, tau_q, tau_r)
        # Like PX4's allocator feeding saturation back to the rate controller: no
        # integrating into an axis the motors could not deliver.
        self._rp_saturated = rp_share < 0.999
        self._yaw_saturated = yaw_share < 0.999
        return commands
