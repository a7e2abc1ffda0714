"""The last word on every setpoint guidance sends: geofence and speed limits.

    sp = clamp_setpoint(guidance_config, sp)
"""

from __future__ import annotations

import math

from companion.core.config import GuidanceConfig
from companion.core.messages import Setpoint


def clamp_setpoint(cfg: GuidanceConfig, sp: Setpoint) -> Setpoint:
    """The setpoint inside the geofence box (a velocity pointing out of the box
    at its wall is zeroed), horizontal and total speed <= max_speed_m_s, vertical
    speed within the climb / descent limits."""
    n, e, d = sp.north_m, sp.east_m, sp.down_m
    vn, ve, vd = sp.v_north_m_s, sp.v_east_m_s, sp.v_down_m_s
    fence = cfg.geofence
    if fence.enabled:
        n = min(max(n, fence.north_min_m), fence.north_max_m)
        e = min(max(e, fence.east_min_m), fence.east_max_m)
        d = min(max(d, -fence.altitude_max_m), -fence.altitude_min_m)
        # At a wall, no velocity pointing further out.
        if vn is not None and ((n >= fence.north_max_m and vn > 0) or (n <= fence.north_min_m and vn < 0)):
            vn = 0.0
        if ve is not None and ((e >= fence.east_max_m and ve > 0) or (e <= fence.east_min_m and ve < 0)):
            ve = 0.0
        if vd is not None and ((d <= -fence.altitude_max_m and vd < 0) or (d >= -fence.altitude_min_m and vd > 0)):
            vd = 0.0
    if vd is not None:
        vd = min(max(vd, -cfg.max_climb_m_s), cfg.max_descent_m_s)
    if vn is not None and ve is not None:
        horizontal = math.hypot(vn, ve)
        total = math.hypot(horizontal, vd or 0.0)
        if total > cfg.max_speed_m_s:
            scale = cfg.max_speed_m_s / total
            vn, ve = vn * scale, ve * scale
            vd = vd * scale if vd is not None else None
    return Setpoint(sp.time_s, n, e, d, vn, ve, vd, sp.yaw_rad, sp.yaw_rate_rad_s)
