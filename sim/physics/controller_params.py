"""Gains and limits of sim.physics.controller's cascade, PX4 defaults where
they exist (PX4 parameter names in the comments)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from companion.core.errors import InvalidInput


@dataclass(frozen=True)
class ControllerParams:
    """Gains and limits. PX4 parameter names (and their defaults) in comments.

    Limits as in PX4-Autopilot src/modules/mc_pos_control/
    multicopter_position_control_limits_params.yaml (MPC_XY_VEL_MAX 12,
    MPC_Z_VEL_MAX_UP 3, MPC_Z_VEL_MAX_DN 1.5, MPC_TILTMAX_AIR 45, MPC_THR_MIN 0.12).
    """
    pos_p_xy: float = 0.95                 # MPC_XY_P
    pos_p_z: float = 1.0                   # MPC_Z_P
    vel_p_xy: float = 2.5                  # MPC_XY_VEL_P_ACC (PX4 default 1.8; stiffer here
                                           # because OFFBOARD steps reach the cascade raw)
    vel_i_xy: float = 0.4                  # MPC_XY_VEL_I_ACC
    vel_d_xy: float = 0.2                  # MPC_XY_VEL_D_ACC
    vel_p_z: float = 4.0                   # MPC_Z_VEL_P_ACC
    vel_i_z: float = 2.0                   # MPC_Z_VEL_I_ACC
    vel_d_z: float = 0.0                   # MPC_Z_VEL_D_ACC
    vel_max_xy_m_s: float = 12.0           # MPC_XY_VEL_MAX
    vel_max_up_m_s: float = 3.0            # MPC_Z_VEL_MAX_UP
    vel_max_down_m_s: float = 1.5          # MPC_Z_VEL_MAX_DN
    acc_max_xy_m_s2: float = 5.0           # MPC_ACC_HOR_MAX
    acc_max_up_m_s2: float = 4.0           # MPC_ACC_UP_MAX
    acc_max_down_m_s2: float = 3.0         # MPC_ACC_DOWN_MAX
    brake_fraction: float = 0.5            # share of the acceleration limit planned for braking
    position_derivative_ff: bool = False   # feed d(vel_sp)/dt forward (not in PX4)
    tilt_max_rad: float = math.radians(45.0)   # MPC_TILTMAX_AIR
    tilt_max_land_rad: float = math.radians(12.0)  # MPC_TILTMAX_LND, while on the ground
    thrust_min: float = 0.12               # MPC_THR_MIN (fraction of max total thrust)
    thrust_max: float = 1.0                # MPC_THR_MAX
    att_p_roll: float = 6.5                # MC_ROLL_P
    att_p_pitch: float = 6.5               # MC_PITCH_P
    att_p_yaw: float = 2.8                 # MC_YAW_P
    rate_max_rp_rad_s: float = math.radians(220.0)   # MC_ROLLRATE_MAX / MC_PITCHRATE_MAX
    rate_max_yaw_rad_s: float = math.radians(200.0)  # MC_YAWRATE_MAX
    rate_p_rp: float = 25.0                # (rad/s^2)/(rad/s); physical, not MC_ROLLRATE_P
    rate_i_rp: float = 20.0
    rate_d_rp: float = 0.02
    rate_p_yaw: float = 10.0
    rate_i_yaw: float = 5.0
    rate_int_max_rad_s2: float = 10.0      # integrator authority limit (angular acceleration)
    idle_throttle: float = 0.05            # per-motor thrust fraction while armed on the ground

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise InvalidInput(name, value, "must be a finite number >= 0")
        for name in ("tilt_max_rad", "tilt_max_land_rad"):
            if not 0 < getattr(self, name) < math.pi / 2:
                raise InvalidInput(name, getattr(self, name), "must be in (0, pi/2)")
        if not self.thrust_min < self.thrust_max <= 1.0:
            raise InvalidInput("thrust_max", self.thrust_max, "need thrust_min < thrust_max <= 1")
