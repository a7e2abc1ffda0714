"""Vehicle parameters: a frozen dataclass, validated from a parsed mapping.

API (used by sim.physics.dynamics, sim.physics.controller and the autopilot):

* `VehicleParams` - mass, geometry, inertia, motors, drag. Units in the names.
  Derived: `hover_thrust_n` (= m*g, total), `hover_thrust_per_motor_n`,
  `max_total_thrust_n`, `thrust_to_weight`, `hover_throttle` (0..1, the
  normalised collective that hovers, like PX4's MPC_THR_HOVER).
* `vehicle_from_mapping(data, file)` - a VehicleParams from parsed YAML; every
  problem is a `companion.core.errors.ConfigError` naming the file and the key.

Reading the YAML file (`load_vehicle`, `default_vehicle`) is sim.vehicle_file's
job: sim.physics is pure, and dynamics and controller take a VehicleParams.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from companion.core.errors import ConfigError, InvalidInput

STANDARD_GRAVITY_M_S2 = 9.80665  # PX4 CONSTANTS_ONE_G


@dataclass(frozen=True)
class VehicleParams:
    """A quad-X multicopter. Thrusts in newtons, times in seconds."""
    mass_kg: float
    arm_length_m: float                 # rotor hub to centre of mass
    ixx_kg_m2: float
    iyy_kg_m2: float
    izz_kg_m2: float
    motor_max_thrust_n: float           # per motor
    motor_time_constant_up_s: float     # first-order lag while spinning up
    motor_time_constant_down_s: float   # ... and down (props brake slower)
    yaw_torque_per_thrust_m: float      # rotor drag torque = k * thrust (N m per N)
    drag_horizontal_n_s_m: float        # linear drag on air-relative velocity
    drag_vertical_n_s_m: float
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    name: str = "quad"

    def __post_init__(self) -> None:
        for field in ("mass_kg", "arm_length_m", "ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2",
                      "motor_max_thrust_n", "motor_time_constant_up_s",
                      "motor_time_constant_down_s", "yaw_torque_per_thrust_m", "gravity_m_s2"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidInput(field, value, "must be a finite number > 0")
        for field in ("drag_horizontal_n_s_m", "drag_vertical_n_s_m"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise InvalidInput(field, value, "must be a finite number >= 0")
        if self.max_total_thrust_n <= self.hover_thrust_n:
            raise InvalidInput("motor_max_thrust_n", self.motor_max_thrust_n,
                               f"4 motors cannot lift {self.mass_kg} kg")

    @property
    def hover_thrust_n(self) -> float:
        """Total thrust that balances gravity."""
        return self.mass_kg * self.gravity_m_s2

    @property
    def hover_thrust_per_motor_n(self) -> float:
        return self.hover_thrust_n / 4.0

    @property
    def max_total_thrust_n(self) -> float:
        return 4.0 * self.motor_max_thrust_n

    @property
    def thrust_to_weight(self) -> float:
        return self.max_total_thrust_n / self.hover_thrust_n

    @property
    def hover_throttle(self) -> float:
        """Normalised collective thrust (0..1) that hovers (PX4 MPC_THR_HOVER)."""
        return self.hover_thrust_n / self.max_total_thrust_n


_SCALARS = {  # YAML key -> VehicleParams field
    "mass_kg": "mass_kg",
    "arm_length_m": "arm_length_m",
    "motor_max_thrust_n": "motor_max_thrust_n",
    "motor_time_constant_up_s": "motor_time_constant_up_s",
    "motor_time_constant_down_s": "motor_time_constant_down_s",
    "yaw_torque_per_thrust_m": "yaw_torque_per_thrust_m",
    "drag_horizontal_n_s_m": "drag_horizontal_n_s_m",
    "drag_vertical_n_s_m": "drag_vertical_n_s_m",
    "gravity_m_s2": "gravity_m_s2",
}
_OPTIONAL = {"gravity_m_s2"}
_INERTIA = {"xx": "ixx_kg_m2", "yy": "iyy_kg_m2", "zz": "izz_kg_m2"}


def vehicle_from_mapping(data: Any, file: str = "<vehicle>") -> VehicleParams:
    """A VehicleParams from parsed YAML; ConfigError(file, key, why) on any problem."""
    if not isinstance(data, dict):
        raise ConfigError(file, "", "expected a mapping of vehicle parameters")
    known = set(_SCALARS) | {"inertia_kg_m2", "name"}
    for key in data:
        if key not in known:
            raise ConfigError(file, str(key), f"unknown key (expected one of {sorted(known)})")
    values: dict[str, Any] = {}
    for key, field in _SCALARS.items():
        if key not in data:
            if key in _OPTIONAL:
                continue
            raise ConfigError(file, key, "missing")
        values[field] = _positive_number(data[key], file, key, allow_zero=key.startswith("drag"))
    inertia = data.get("inertia_kg_m2")
    if not isinstance(inertia, dict):
        raise ConfigError(file, "inertia_kg_m2", "missing or not a mapping with xx, yy, zz")
    for key in inertia:
        if key not in _INERTIA:
            raise ConfigError(file, f"inertia_kg_m2.{key}", "unknown key (expected xx, yy, zz)")
    for key, field in _INERTIA.items():
        if key not in inertia:
            raise ConfigError(file, f"inertia_kg_m2.{key}", "missing")
        values[field] = _positive_number(inertia[key], file, f"inertia_kg_m2.{key}")
    values["name"] = str(data.get("name", Path(file).stem))
    try:
        return VehicleParams(**values)
    except InvalidInput as exc:
        raise ConfigError(file, exc.name, exc.why) from None


def _positive_number(value: Any, file: str, key: str, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(file, key, f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise ConfigError(file, key, f"must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return value
