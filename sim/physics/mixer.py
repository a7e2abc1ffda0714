"""The quad-X mixer: total thrust and body torques -> 4 rotor thrusts (N).

`mix` is the allocator; `allocate` is the same on precomputed
`mixer_constants` and also says how much of roll/pitch and of yaw it could
deliver, which the controller feeds back to its rate integrators. The
controller's compiled cascade (sim/physics/_cascade.c) carries the same
allocator, bit for bit; `allocate` here is its reference and what `mix` runs.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:   # type hints only: importing sim.physics.vehicle would pull in the YAML reader
    from sim.physics.vehicle import VehicleParams

MOTORS_OFF = (0.0, 0.0, 0.0, 0.0)      # a disarmed vehicle's commands
_SQRT2 = math.sqrt(2.0)


def mix(vehicle: VehicleParams, thrust_n: float, tau_p: float, tau_q: float,
        tau_r: float) -> tuple[float, float, float, float]:
    """Quad-X allocation: total thrust (N) and body torques (N m) -> 4 rotor thrusts.

    The inverse of sim.physics.dynamics.rotor_torques (rotors 1 FR, 2 RR, 3 RL, 4 FL).
    When the motors cannot do it all, roll/pitch come first, then the
    collective, then yaw (PX4's allocator also drops yaw first; no airmode):
    the result is always in [0, motor_max_thrust_n].
    """
    return allocate(mixer_constants(vehicle), thrust_n, tau_p, tau_q, tau_r)[0]


def mixer_constants(vehicle: VehicleParams) -> tuple[float, float, float]:
    """(motor_max_thrust_n, 1 / (4 * l / sqrt2), 4 * yaw_torque_per_thrust_m)."""
    return (vehicle.motor_max_thrust_n, _SQRT2 / (4.0 * vehicle.arm_length_m),
            4.0 * vehicle.yaw_torque_per_thrust_m)


def allocate(mixer: tuple[float, float, float], thrust_n: float, tau_p: float, tau_q: float,
              tau_r: float):
    """mix() plus the shares of roll/pitch and of yaw it could deliver (0..1)."""
    f_max, k_arm, k_yaw4 = mixer
    x = tau_p * k_arm
    y = tau_q * k_arm
    z = tau_r / k_yaw4
    # Roll/pitch share per rotor (1 FR, 2 RR, 3 RL, 4 FL); yaw adds +z to 1, 3 and -z to 2, 4.
    r1, r2, r3, r4 = -x + y, -x - y, x - y, x + y
    lo, hi = min(r1, r2, r3, r4), max(r1, r2, r3, r4)
    if hi - lo > f_max:
        # Roll/pitch alone wider than the motors' range: scale it into range, no yaw.
        k = f_max / (hi - lo)
        return ((r1 - lo) * k, (r2 - lo) * k, (r3 - lo) * k, (r4 - lo) * k), k, 0.0
    base = thrust_n / 4.0 if thrust_n > 0.0 else 0.0
    if base + hi > f_max:
        base = f_max - hi            # keep roll/pitch authority, give up collective
    rp_k = 1.0
    if base + lo < 0.0:
        # Low collective: shrink roll/pitch rather than add thrust (no airmode).
        rp_k = base / -lo if base > 0.0 else 0.0
        r1, r2, r3, r4 = r1 * rp_k, r2 * rp_k, r3 * rp_k, r4 * rp_k
    # Then as much yaw as fits around that collective.
    yaw_k = 1.0
    if z != 0.0:
        if z > 0.0:     # rotors 1, 3 speed up, 2, 4 slow down
            room = min(f_max - base - r1, f_max - base - r3, base + r2, base + r4)
        else:
            room = min(base + r1, base + r3, f_max - base - r2, f_max - base - r4)
        if room < abs(z):
            yaw_k = max(0.0, room / abs(z))
    zz = yaw_k * z
    f1, f2, f3, f4 = base + r1 + zz, base + r2 - zz, base + r3 + zz, base + r4 - zz
    return ((f1 if 0.0 < f1 < f_max else (0.0 if f1 <= 0.0 else f_max)),
            (f2 if 0.0 < f2 < f_max else (0.0 if f2 <= 0.0 else f_max)),
            (f3 if 0.0 < f3 < f_max else (0.0 if f3 <= 0.0 else f_max)),
            (f4 if 0.0 < f4 < f_max else (0.0 if f4 <= 0.0 else f_max))), rp_k, yaw_k
