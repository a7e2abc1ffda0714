"""Rigid-body quadrotor: the paper's section 2 (equations 1-12), in NED.

Pure: `step(state, motor_commands, params, dt)` returns the next state and
reads nothing else. Plain floats throughout (for 3-vectors they are several
times faster than small numpy arrays; see tools/bench_physics.py).

Frames and conventions
* World frame: MAVLink LOCAL_NED (x north, y east, z down), metres.
* Body frame: FRD (x forward, y right, z down). Attitude is ZYX Euler roll,
  pitch, yaw in radians, exactly MAVLink ATTITUDE's; body rates p, q, r are
  ATTITUDE's rollspeed, pitchspeed, yawspeed. Yaw is wrapped to (-pi, pi].
* The paper writes Newton's law (eqs. 4-6) in its own frame, x east / y north
  / z up with an FLU body. The one conversion is `_thrust_acceleration_ned`:
  it maps our angles to the paper's (roll' = roll, pitch' = -pitch,
  yaw' = pi/2 - yaw, because R_enu = T R_ned B with T = NED->ENU and
  B = FRD->FLU, both 180-degree rotations), evaluates eqs. 4-6 literally and
  turns the result into NED with companion.core.frames.enu_to_ned.
  Eqs. 1-3 (Euler kinematics) and 10-12 (Euler's rotation equations) hold as
  written for FRD body rates.

Rotors (quad-X, numbered clockwise seen from above like the paper's 1-4):
    1 front-right (CCW), 2 rear-right (CW), 3 rear-left (CCW), 4 front-left (CW)
  PX4's quad-X numbers the same rotors 1, 4, 2, 3 (its 1 FR CCW, 2 RL CCW,
  3 FL CW, 4 RR CW). Each rotor sits at arm_length/sqrt(2) from both body
  axes, so eqs. 7-8 become
      roll torque  = l/sqrt2 * (-F1 - F2 + F3 + F4)
      pitch torque = l/sqrt2 * ( F1 - F2 - F3 + F4)
  Yaw torque is NOT eq. 9 (lift x arm): a real rotor yaws the frame by its
  aerodynamic drag torque, modelled as k_yaw * F_i, opposite to its spin
  (a CCW rotor pushes the body CW = positive yaw in FRD):
      yaw torque   = k_yaw * (F1 - F2 + F3 - F4)

Motors: commands are per-rotor thrusts in newtons, clamped to
[0, motor_max_thrust_n]; the actual thrust follows with a first-order lag
(separate up/down time constants). Drag is linear on the air-relative
velocity (velocity minus wind). Ground: the vehicle never goes below
`ground_down_m`; touching it, it rests (no sinking, no sliding, level, rates
zero) until the thrust lifts it again; `QuadState.on_ground` says so.

Integration is semi-implicit (symplectic) Euler: velocities and rates first,
then positions and angles with the new ones. Stable at 250 Hz and 500 Hz for
the X500 parameters (tests/sim/test_dynamics.py).

API
* `QuadState` (immutable NamedTuple; the field order is part of the API):
  north_m, east_m, down_m, v_north_m_s, v_east_m_s, v_down_m_s, roll_rad,
  pitch_rad, yaw_rad, p_rad_s, q_rad_s, r_rad_s, motor_thrusts_n (4, N,
  lagged actual thrusts), on_ground. Properties: altitude_m, climb_rate_m_s,
  position_ned, velocity_ned, attitude_rad, body_rates_rad_s, speed_m_s,
  ground_speed_m_s, tilt_rad, total_thrust_n. Constructors:
  `QuadState.landed(north_m, east_m, down_m, yaw_rad)`,
  `QuadState.hovering(params, north_m, east_m, down_m, yaw_rad)`;
  `state.replace(**fields)` for a changed copy.
* `step(state, motor_commands, params, dt, wind_ned=(0, 0, 0), ground_down_m=0.0)`
  -> next QuadState; InvalidInput for dt <= 0 or non-finite commands/wind.
  Compiled (sim/physics/_cascade.c); `step_reference` is the same in Python,
  bit for bit.
* `rotor_torques(f1, f2, f3, f4, params)` -> body torques (N m).
PX4's rotor numbering is from the quad-X diagram of its Airframes Reference
(docs.px4.io/main/en/airframes/airframe_reference).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

from companion.core.errors import InvalidInput
from companion.core.frames import enu_to_ned
from sim.physics import _cascade

if TYPE_CHECKING:   # type hints only: importing sim.physics.vehicle would pull in the YAML reader
    from sim.physics.vehicle import VehicleParams

_INV_SQRT2 = 1.0 / math.sqrt(2.0)
_PI = math.pi
_TWO_PI = 2.0 * math.pi
_MIN_COS_PITCH = 1e-6   # eqs. 1 and 3 divide by cos(pitch): keep it off zero
_new_state = tuple.__new__  # QuadState without its keyword-parsing __new__ (hot path)


class QuadState(NamedTuple):
    """Vehicle state. Position/velocity NED, Euler attitude, FRD body rates.

    Immutable. A NamedTuple rather than a frozen dataclass because `step` makes
    one per physics step and that is 8x cheaper (0.45 vs 3.5 us); derive a
    changed copy with `state.replace(yaw_rad=...)`.
    """
    north_m: float = 0.0
    east_m: float = 0.0
    down_m: float = 0.0
    v_north_m_s: float = 0.0
    v_east_m_s: float = 0.0
    v_down_m_s: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    yaw_rad: float = 0.0
    p_rad_s: float = 0.0            # body roll rate
    q_rad_s: float = 0.0            # body pitch rate
    r_rad_s: float = 0.0            # body yaw rate
    motor_thrusts_n: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # lagged, actual
    on_ground: bool = False

    def replace(self, **changes) -> QuadState:
        """A copy with some fields changed (like dataclasses.replace)."""
        return self._replace(**changes)

    @classmethod
    def landed(cls, north_m: float = 0.0, east_m: float = 0.0, down_m: float = 0.0,
               yaw_rad: float = 0.0) -> QuadState:
        """At rest on the ground at `down_m`, motors stopped."""
        return cls(north_m=north_m, east_m=east_m, down_m=down_m, yaw_rad=yaw_rad,
                   on_ground=True)

    @classmethod
    def hovering(cls, params: VehicleParams, north_m: float = 0.0, east_m: float = 0.0,
                 down_m: float = -10.0, yaw_rad: float = 0.0) -> QuadState:
        """Level and still in the air, each motor at hover thrust."""
        f = params.hover_thrust_per_motor_n
        return cls(north_m=north_m, east_m=east_m, down_m=down_m, yaw_rad=yaw_rad,
                   motor_thrusts_n=(f, f, f, f))

    @property
    def altitude_m(self) -> float:
        """Height above the local origin (= -down)."""
        return -self.down_m

    @property
    def climb_rate_m_s(self) -> float:
        return -self.v_down_m_s

    @property
    def position_ned(self) -> tuple[float, float, float]:
        return (self.north_m, self.east_m, self.down_m)

    @property
    def velocity_ned(self) -> tuple[float, float, float]:
        return (self.v_north_m_s, self.v_east_m_s, self.v_down_m_s)

    @property
    def attitude_rad(self) -> tuple[float, float, float]:
        return (self.roll_rad, self.pitch_rad, self.yaw_rad)

    @property
    def body_rates_rad_s(self) -> tuple[float, float, float]:
        return (self.p_rad_s, self.q_rad_s, self.r_rad_s)

    @property
    def speed_m_s(self) -> float:
        """3-D speed over ground."""
        return math.sqrt(self.v_north_m_s ** 2 + self.v_east_m_s ** 2 + self.v_down_m_s ** 2)

    @property
    def ground_speed_m_s(self) -> float:
        """Horizontal speed."""
        return math.hypot(self.v_north_m_s, self.v_east_m_s)

    @property
    def tilt_rad(self) -> float:
        """Angle between the body z axis and the vertical."""
        return math.acos(max(-1.0, min(1.0, math.cos(self.roll_rad) * math.cos(self.pitch_rad))))

    @property
    def total_thrust_n(self) -> float:
        return sum(self.motor_thrusts_n)


def _thrust_acceleration_ned(thrust_per_mass: float, cr: float, sr: float, cp: float, sp: float,
                             cy: float, sy: float) -> tuple[float, float, float]:
    """Thrust plus gravity as NED acceleration (gravity added by the caller).

    The paper's eqs. 4-6 live in x east / y north / z up. With its angles
    roll' = roll, pitch' = -pitch, yaw' = pi/2 - yaw:
    cos(yaw') = sin(yaw), sin(yaw') = cos(yaw), sin(pitch') = -sin(pitch).
    """
    cpsi, spsi = sy, cy              # cos(yaw'), sin(yaw')
    sth, cth = -sp, cp               # sin(pitch'), cos(pitch')
    a_east = thrust_per_mass * (cr * cpsi * sth + sr * spsi)        # eq. 4 (/m)
    a_north = thrust_per_mass * (cr * sth * spsi - cpsi * sr)       # eq. 5 (/m)
    a_up = thrust_per_mass * cr * cth                               # eq. 6 (/m), without -g
    return enu_to_ned(a_east, a_north, a_up)


def rotor_torques(f1: float, f2: float, f3: float, f4: float,
                  params: VehicleParams) -> tuple[float, float, float]:
    """Body torques (N m, FRD) of rotor thrusts 1 FR, 2 RR, 3 RL, 4 FL.

    Eqs. 7-8 for the X layout (moment arm l/sqrt2 about both axes). Yaw is the
    rotors' drag torque k_yaw * F_i with alternating spin, not eq. 9's lift x arm.
    """
    arm = params.arm_length_m * _INV_SQRT2
    return (arm * (-f1 - f2 + f3 + f4),
            arm * (f1 - f2 - f3 + f4),
            params.yaw_torque_per_thrust_m * (f1 - f2 + f3 - f4))


def _constants(params: VehicleParams, dt: float) -> tuple:
    """What `step` needs from the (frozen) params for one dt, worked out once."""
    global _last_constants
    ix, iy, iz = params.ixx_kg_m2, params.iyy_kg_m2, params.izz_kg_m2
    m = params.mass_kg
    consts = (params.motor_max_thrust_n,
              # motors: exact discretisation of dF/dt = (c - F)/tau
              1.0 - math.exp(-dt / params.motor_time_constant_up_s),
              1.0 - math.exp(-dt / params.motor_time_constant_down_s),
              params.arm_length_m * _INV_SQRT2, params.yaw_torque_per_thrust_m,
              ix, iy, iz, iy - iz, iz - ix, ix - iy, m,
              params.drag_horizontal_n_s_m / m, params.drag_vertical_n_s_m / m, params.gravity_m_s2)
    _last_constants = (params, dt, consts)
    return consts


_last_constants: tuple = (None, None, ())


def step(state: QuadState, motor_commands, params: VehicleParams, dt: float,
         wind_ned=(0.0, 0.0, 0.0), ground_down_m: float = 0.0) -> QuadState:
    """Advance one fixed step of `dt` seconds.

    motor_commands: 4 thrusts in newtons (rotor order in the module docstring),
    clamped to [0, motor_max_thrust_n]. wind_ned: air velocity (m/s, NED).
    Raises InvalidInput for a non-positive dt or a non-finite command/wind.
    Runs compiled (sim/physics/_cascade.c), bit for bit `step_reference`.
    """
    last = _last_constants
    if last[0] is not params or last[1] != dt:
        # dt first: the constants' exp(-dt / tau) would overflow on a large negative dt
        if not dt > 0.0 or not math.isfinite(dt):
            raise InvalidInput("dt", dt, "must be a finite number > 0")
        last = (params, dt, _constants(params, dt))
    return _cascade.step(QuadState, state, motor_commands, last[2], dt, wind_ned, ground_down_m)


def step_reference(state: QuadState, motor_commands, params: VehicleParams, dt: float,
                   wind_ned=(0.0, 0.0, 0.0), ground_down_m: float = 0.0) -> QuadState:
    """`step` in pure Python: what _cascade.c's dynamics step computes, statement
    for statement (tests/sim/test_cascade.py checks it), and the place to read it.

    Hot path reference: one function on locals, as when it ran in Python. Its
    sections (motors, torques, rates, translation, kinematics, ground)
    follow the paper's equations in order, inline, because calls cost more
    than the arithmetic here.
    """
    if not dt > 0.0 or not math.isfinite(dt):
        raise InvalidInput("dt", dt, "must be a finite number > 0")
    c1, c2, c3, c4 = motor_commands
    wn, we, wd = wind_ned
    if not math.isfinite(c1 + c2 + c3 + c4 + wn + we + wd):
        raise InvalidInput("motor_commands/wind_ned", (tuple(motor_commands), tuple(wind_ned)),
                           "must be finite")
    # Every step of a run uses the same params and dt: the constants are cached
    # (params is frozen, so identity is enough).
    last = _last_constants
    consts = last[2] if last[0] is params and last[1] == dt else _constants(params, dt)
    f_max, k_up, k_down, arm, k_yaw, ix, iy, iz, iy_iz, iz_ix, ix_iy, m, kh, kv, gravity = consts
    (north, east, down, vn, ve, vd, roll, pitch, yaw, p, q, r,
     (f1, f2, f3, f4), _) = state

    # Motors: clamp, then first-order lag.
    # (conditional clamps: twice as fast as min(max()) on this hot path)
    c1 = c1 if 0.0 < c1 < f_max else (0.0 if c1 <= 0.0 else f_max)
    c2 = c2 if 0.0 < c2 < f_max else (0.0 if c2 <= 0.0 else f_max)
    c3 = c3 if 0.0 < c3 < f_max else (0.0 if c3 <= 0.0 else f_max)
    c4 = c4 if 0.0 < c4 < f_max else (0.0 if c4 <= 0.0 else f_max)
    f1 += (c1 - f1) * (k_up if c1 > f1 else k_down)
    f2 += (c2 - f2) * (k_up if c2 > f2 else k_down)
    f3 += (c3 - f3) * (k_up if c3 > f3 else k_down)
    f4 += (c4 - f4) * (k_up if c4 > f4 else k_down)

    # Body torques: rotor_torques(), inline.
    tau_p = arm * (-f1 - f2 + f3 + f4)
    tau_q = arm * (f1 - f2 - f3 + f4)
    tau_r = k_yaw * (f1 - f2 + f3 - f4)

    # Body rates, eqs. 10-12 with the inertia coupling terms.
    p_dot = (iy_iz * q * r + tau_p) / ix
    q_dot = (iz_ix * p * r + tau_q) / iy
    r_dot = (ix_iy * p * q + tau_r) / iz

    # Translation, eqs. 4-6 (converted to NED once), gravity and linear drag.
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    a_n, a_e, a_d = _thrust_acceleration_ned((f1 + f2 + f3 + f4) / m, cr, sr, cp, sp, cy, sy)
    a_n -= kh * (vn - wn)
    a_e -= kh * (ve - we)
    a_d += gravity - kv * (vd - wd)

    # Semi-implicit Euler: new velocities/rates, then positions/angles with them.
    vn += a_n * dt
    ve += a_e * dt
    vd += a_d * dt
    p += p_dot * dt
    q += q_dot * dt
    r += r_dot * dt

    # Euler-angle kinematics, eqs. 1-3.
    if abs(cp) < _MIN_COS_PITCH:
        cp = math.copysign(_MIN_COS_PITCH, cp)
    rs = r * cr + q * sr
    roll += (p + rs * sp / cp) * dt           # eq. 1
    pitch += (q * cr - r * sr) * dt           # eq. 2
    yaw += (rs / cp) * dt                     # eq. 3
    if yaw > _PI:
        yaw -= _TWO_PI
    elif yaw <= -_PI:
        yaw += _TWO_PI

    north_1 = north + vn * dt
    east_1 = east + ve * dt
    down = down + vd * dt
    on_ground = False
    if down >= ground_down_m:
        # Resting on the ground plane: no sinking, no sliding, held level.
        down = ground_down_m
        north_1, east_1 = north, east
        vn = ve = vd = 0.0
        roll = pitch = 0.0
        p = q = r = 0.0
        on_ground = True
    return _new_state(QuadState, (north_1, east_1, down, vn, ve, vd, roll, pitch, yaw, p, q, r,
                                  (f1, f2, f3, f4), on_ground))
