"""The controller cascade in pure Python: the reference the compiled kernel
(sim/physics/_cascade.c, behind sim.physics.controller.Controller) matches bit
for bit, checked by tests/sim/test_cascade.py.

`ReferenceController` is the Controller as it ran in Python before the port,
state in plain attributes (`_int_n` ... `_int_r`, `_prev_vel`, `_prev_pq`,
`_yaw_hold`, `_rp_saturated`, `_yaw_saturated` and the four setpoints); gains
and the target unpacking are the Controller's own (`cascade_gains`,
`unpack_target`). Read it to see what the cascade does (the design notes are
in sim.physics.controller); change both together.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from companion.core.errors import InvalidInput
from sim.physics.control_target import ControlTarget
from sim.physics.controller import _wrap_pi, cascade_gains, idle_thrusts, unpack_target
from sim.physics.controller_params import ControllerParams
from sim.physics.dynamics import QuadState
from sim.physics.mixer import allocate, mixer_constants

if TYPE_CHECKING:   # type hints only: importing sim.physics.vehicle would pull in the YAML reader
    from sim.physics.vehicle import VehicleParams


class ReferenceController:
    """sim.physics.controller.Controller in pure Python, same API."""

    def __init__(self, vehicle: VehicleParams, params: ControllerParams | None = None) -> None:
        self.vehicle = vehicle
        self.params = params if params is not None else ControllerParams()
        self._mixer = mixer_constants(vehicle)
        self._k = cascade_gains(vehicle, self.params)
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
        return idle_thrusts(self.vehicle, self.params)

    def update(self, state: QuadState, target: ControlTarget,
               dt: float) -> tuple[float, float, float, float]:
        """One control cycle of `dt` seconds -> rotor thrust commands (N).

        Hot path reference: Controller.update runs this compiled
        (_cascade.c's cascade(), statement for statement). One function on
        locals, its sections in cascade order, as it was when it ran in
        Python: method calls and attribute lookups were half its cost.
        """
        if not dt > 0.0 or not math.isfinite(dt):
            raise InvalidInput("dt", dt, "must be a finite number > 0")
        (north, east, down, vn, ve, vd, roll, pitch, yaw, p, q, r, _, on_ground) = state
        if not math.isfinite(north + east + down + vn + ve + vd + roll + pitch + yaw + p + q + r):
            raise InvalidInput("state", state, "non-finite value")
        if target is not self._target_ref:
            self._target_values = unpack_target(target, self.params.rate_max_yaw_rad_s)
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
