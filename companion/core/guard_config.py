"""The `autopilot_guard` config section: what the companion writes into the
autopilot so that, if it dies silently, the autopilot's own failsafes keep
the vehicle out of every keep-out (companion.core.autopilot_guard says what,
per flavor; companion.core.guard does it).

Off unless configured (configs/default.yaml turns it on), like
`mission.resume`: a bare CompanionConfig() talks to no parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

from companion.core.errors import InvalidInput
from companion.core.value_checks import non_negative as _non_negative
from companion.core.value_checks import positive as _positive


@dataclass(frozen=True)
class AutopilotGuardConfig:
    enabled: bool = False
    loss_action: bool = True              # PX4: offboard / RC loss -> Hold (COM_OBL_RC_ACT, NAV_RCL_ACT)
    return_altitude: bool = True          # RTL_RETURN_ALT / RTL_ALT above the lids that may be overflown
    fence: bool = True                    # keep-outs mirrored as exclusion circles / polygons, fence actions
    rally: bool = True                    # rally points outside every caution ring
    fence_margin_m: float = 5.0           # added to each keep-out radius in the fence
    move_threshold_m: float = 5.0         # a zone moved (or grew) this much: upload the fence again ...
    min_upload_interval_s: float = 3.0    # ... but not more often than this
    vehicle_clearance_m: float = 15.0     # no fence edge nearer the vehicle than this (a breach would take it over)
    max_fence_circles: int = 20
    return_alt_margin_m: float = 5.0      # above the highest lid the return may cross
    max_return_alt_m: float = 120.0       # never a return altitude above this (above home)
    rally_clearance_m: float = 20.0       # rally points this much beyond every caution ring and the stand-off
    max_rally_points: int = 4
    setup_timeout_s: float = 15.0         # arming waits this long at most for the setup
    update_period_s: float = 1.0          # in flight: zones, rally points and return altitude looked at this often

    def __post_init__(self) -> None:
        for name in ("fence_margin_m", "move_threshold_m", "min_upload_interval_s", "vehicle_clearance_m",
                     "return_alt_margin_m", "rally_clearance_m"):
            _non_negative(name, getattr(self, name))
        for name in ("max_return_alt_m", "setup_timeout_s", "update_period_s"):
            _positive(name, getattr(self, name))
        if not 1 <= self.max_fence_circles <= 40:
            raise InvalidInput("max_fence_circles", self.max_fence_circles, "must be in 1..40 (PX4 stores 64 items)")
        if not 0 <= self.max_rally_points <= 8:
            raise InvalidInput("max_rally_points", self.max_rally_points, "must be in 0..8 (PX4 stores 8)")
