"""What the vehicle should do: `ControlTarget`, the input of
sim.physics.controller.Controller.

Per-axis position / velocity / acceleration NED, `yaw_rad`,
`yaw_rate_rad_s`; None = not controlled, like PX4's NaN setpoint fields.
Non-finite values raise companion.core.errors.InvalidInput.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from companion.core.errors import InvalidInput
from sim.physics.dynamics import QuadState


def _check_finite(name: str, value) -> None:
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise InvalidInput(name, value, "must be a finite number or None")


@dataclass(frozen=True)
class ControlTarget:
    """What the vehicle should do. None = that field is not controlled."""
    north_m: float | None = None
    east_m: float | None = None
    down_m: float | None = None
    v_north_m_s: float | None = None
    v_east_m_s: float | None = None
    v_down_m_s: float | None = None
    a_north_m_s2: float | None = None
    a_east_m_s2: float | None = None
    a_down_m_s2: float | None = None
    yaw_rad: float | None = None
    yaw_rate_rad_s: float | None = None

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            _check_finite(name, getattr(self, name))

    @classmethod
    def position(cls, north_m: float, east_m: float, down_m: float,
                 yaw_rad: float | None = None) -> ControlTarget:
        return cls(north_m=north_m, east_m=east_m, down_m=down_m, yaw_rad=yaw_rad)

    @classmethod
    def velocity(cls, v_north_m_s: float, v_east_m_s: float, v_down_m_s: float,
                 yaw_rad: float | None = None) -> ControlTarget:
        return cls(v_north_m_s=v_north_m_s, v_east_m_s=v_east_m_s, v_down_m_s=v_down_m_s,
                   yaw_rad=yaw_rad)

    @classmethod
    def hold(cls, state: QuadState) -> ControlTarget:
        """Stay where the vehicle is now, facing where it faces."""
        return cls(north_m=state.north_m, east_m=state.east_m, down_m=state.down_m,
                   yaw_rad=state.yaw_rad)

    @property
    def position_ned(self) -> tuple[float | None, float | None, float | None]:
        return (self.north_m, self.east_m, self.down_m)

    @property
    def velocity_ned(self) -> tuple[float | None, float | None, float | None]:
        return (self.v_north_m_s, self.v_east_m_s, self.v_down_m_s)

    @property
    def acceleration_ned(self) -> tuple[float | None, float | None, float | None]:
        return (self.a_north_m_s2, self.a_east_m_s2, self.a_down_m_s2)
