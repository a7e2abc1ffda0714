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
  `attitude_setpoint_rad`, `thrust_setpoint_n`. The cascade runs compiled
  (sim/physics/_cascade.c); sim.physics.controller_reference.ReferenceController
  is the same in pure Python, bit for bit, and the place to read it.
* sim.physics.mixer: `mix(vehicle, thrust_n, tau_p, tau_q, tau_r)`, the
  quad-X allocator the cascade ends in, and `MOTORS_OFF`, (0, 0, 0, 0) for a
  disarmed vehicle.
"""

from __future__ import annotations

import logging
import math
from array import array
from typing import TYPE_CHECKING

from sim.physics import _cascade
from sim.physics.control_target import ControlTarget
from sim.physics.controller_params import ControllerParams
from sim.physics.dynamics import QuadState
from sim.physics.mixer import mixer_constants

if TYPE_CHECKING:   # type hints only: importing sim.physics.vehicle would pull in the YAML reader
    from sim.physics.vehicle import VehicleParams

log = logging.getLogger(__name__)

_RESET_STATE = (0.0,) * _cascade.STATE_SIZE    # zero integrators, no history, no held yaw
_VEL_SP, _ACC_SP, _ATT_SP = _cascade.VEL_SP, _cascade.ACC_SP, _cascade.ATT_SP


def _wrap_pi(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def cascade_gains(vehicle: VehicleParams, c: ControllerParams) -> tuple:
    """The cascade's gains and limits, and what follows from them, in the
    order the update unpacks them (and _cascade.c's `Gains`)."""
    g = vehicle.gravity_m_s2
    return (c.pos_p_xy, c.pos_p_z, c.vel_p_xy, c.vel_i_xy, c.vel_d_xy, c.vel_p_z, c.vel_i_z,
            c.vel_d_z, c.vel_max_xy_m_s, c.vel_max_up_m_s, c.vel_max_down_m_s,
            c.acc_max_xy_m_s2, c.acc_max_up_m_s2, c.acc_max_down_m_s2, c.position_derivative_ff,
            c.att_p_roll, c.att_p_pitch, c.att_p_yaw, c.rate_max_rp_rad_s, c.rate_max_yaw_rad_s,
            c.rate_p_rp, c.rate_i_rp, c.rate_d_rp, c.rate_p_yaw, c.rate_i_yaw,
            c.rate_int_max_rad_s2, g, math.tan(c.tilt_max_rad), math.tan(c.tilt_max_land_rad),
            c.thrust_min * vehicle.max_total_thrust_n, c.thrust_max * vehicle.max_total_thrust_n,
            c.brake_fraction * c.acc_max_xy_m_s2,
            c.brake_fraction * c.acc_max_up_m_s2,       # braking a descent
            c.brake_fraction * c.acc_max_down_m_s2,     # braking a climb
            vehicle.mass_kg, vehicle.ixx_kg_m2, vehicle.iyy_kg_m2, vehicle.izz_kg_m2)


def unpack_target(t: ControlTarget, rate_max_yaw_rad_s: float) -> tuple:
    """What the cycle needs from a target; pure, so worked out once per target."""
    lim = rate_max_yaw_rad_s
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


def idle_thrusts(vehicle: VehicleParams, c: ControllerParams) -> tuple[float, float, float, float]:
    """Each rotor's thrust (N) at idle throttle."""
    f = c.idle_throttle * vehicle.motor_max_thrust_n
    return (f, f, f, f)


class Controller:
    """The cascade with its integrators. Pure apart from its own state.

    `update` is the compiled kernel (_cascade.c: 0.5 us a cycle where the
    Python took 3.9, tools/bench_physics.py with and without --reference).
    Its gains and everything the cycle keeps (integrators, derivative
    history, held yaw, mixer saturation, the setpoints) are two float64
    arrays it reads and writes in place, `_gains` and `_memory` (slots:
    _cascade's constants). What depends only on the target is worked out
    once per target object, in Python.
    """

    def __init__(self, vehicle: VehicleParams, params: ControllerParams | None = None) -> None:
        self.vehicle = vehicle
        self.params = c = params if params is not None else ControllerParams()
        self._gains = array("d", cascade_gains(vehicle, c) + mixer_constants(vehicle))
        self._memory = array("d", _RESET_STATE)
        self._target_ref: ControlTarget | None = None
        self._target_values: tuple = ()

    def reset(self) -> None:
        """Forget integrators, derivative history and the held yaw (call on arming)."""
        self._memory = array("d", _RESET_STATE)

    def idle(self) -> tuple[float, float, float, float]:
        """Armed on the ground: integrators cleared, rotors at idle thrust."""
        self.reset()
        return idle_thrusts(self.vehicle, self.params)

    def update(self, state: QuadState, target: ControlTarget,
               dt: float) -> tuple[float, float, float, float]:
        """One control cycle of `dt` seconds -> rotor thrust commands (N).

        InvalidInput for dt <= 0 or a non-finite state, raised before the
        controller's state changes.
        """
        if target is not self._target_ref:
            self._target_values = unpack_target(target, self.params.rate_max_yaw_rad_s)
            self._target_ref = target
        return _cascade.update(self._gains, self._memory, self._target_values, state, dt)

    @property
    def velocity_setpoint_ned(self) -> tuple[float, float, float]:
        m = self._memory
        return (m[_VEL_SP], m[_VEL_SP + 1], m[_VEL_SP + 2])

    @property
    def acceleration_setpoint_ned(self) -> tuple[float, float, float]:
        m = self._memory
        return (m[_ACC_SP], m[_ACC_SP + 1], m[_ACC_SP + 2])

    @property
    def attitude_setpoint_rad(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw) the cascade asked for."""
        m = self._memory
        return (m[_ATT_SP], m[_ATT_SP + 1], m[_ATT_SP + 2])

    @property
    def thrust_setpoint_n(self) -> float:
        return self._memory[_cascade.THRUST_SP]
