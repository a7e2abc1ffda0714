"""Types of the compiled SITL kernels (_cascade.c): the controller cascade with
its mixer, the mixer alone, and the dynamics step. Bit for bit their
pure-Python references (sim.physics.controller_reference, sim.physics.mixer,
sim.physics.dynamics.step_reference). Inputs are what sim.physics.controller
and sim.physics.dynamics pass; dt, the state and the commands are checked
as the Python checks them."""

from array import array
from collections.abc import Sequence
from typing import Any, TypeVar

_S = TypeVar("_S", bound=tuple[Any, ...])

GAINS_SIZE: int     # float64 values in Controller._gains (cascade_gains + mixer_constants)
STATE_SIZE: int     # float64 slots in Controller._memory
# Slots of Controller._memory. A flag (1.0 set, 0.0 None) comes before each optional value.
INT_VEL: int        # velocity-loop integrators n, e, d
INT_RATE: int       # rate-loop integrators p, q, r
PREV_VEL: int       # flag, last cycle's vn, ve, vd
PREV_PQ: int        # flag, last cycle's p, q
YAW_HOLD: int       # flag, the held yaw
SATURATED: int      # roll/pitch, yaw saturated at the mixer (1.0 / 0.0)
VEL_SP: int         # velocity_setpoint_ned (3)
ACC_SP: int         # acceleration_setpoint_ned (3)
ATT_SP: int         # attitude_setpoint_rad (3)
THRUST_SP: int      # thrust_setpoint_n

def update(gains: array, memory: array, target_values: tuple, state: Sequence[Any],
           dt: float) -> tuple[float, float, float, float]:
    """Controller.update's cascade; target_values is unpack_target(target)."""

def allocate(mixer: tuple[float, float, float], thrust_n: float, tau_p: float, tau_q: float,
             tau_r: float) -> tuple[tuple[float, float, float, float], float, float]: ...

def step(state_type: type[_S], state: Sequence[Any], motor_commands: Sequence[float],
         constants: tuple, dt: float, wind_ned: Sequence[float], ground_down_m: float) -> _S:
    """dynamics.step after its constants: a new state_type (QuadState)."""
