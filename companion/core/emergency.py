"""Keep-out emergencies: when an animal's keep-out, not only its caution ring, is at stake.

    latch = EmergencyLatch(enter_s=15.0)
    at_stake = latch.update(now, time_to_keepout_s(zones, north, east, now, limits))

Inside a caution ring the drone flies no faster than the species' approach
speed (research/wildlife-approach.md §6(b)3), escapes included: a drone that
backs away slowly and early keeps both the ring's speed rule and the
keep-out. The one exception is an animal closing faster than the drone may
back away: fleeing at the ring's speed, the animal would reach its keep-out
(plus sigmas and margin) within `enter_s`. Then the keep-out outranks the
speed rule and the drone leaves at cruise speed; the navigator counts each
such episode so that reports keep it apart from protocol breaches.

`time_to_keepout_s` assumes the worst useful case for the drone: it backs
straight away from the animal at the ring's approach speed while the animal
keeps its velocity. The latch adds hysteresis: it enters below `enter_s` and
leaves only once every animal is more than `CLEAR_FACTOR` × `enter_s` away
from that, so a speed hovering near the threshold does not flicker between
slow and fast.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from companion.core.prediction import AnimalZone

CLEAR_FACTOR = 2.0


@dataclass(frozen=True)
class FleeLimits:
    """The numbers guidance uses inside a caution ring."""
    approach_speed_fraction: float      # guidance flies this fraction of the approach speed
    sigma_scale: float                  # keep-outs grow by this many track sigmas
    margin_m: float                     # and by this margin


def time_to_keepout_s(zones: Sequence[AnimalZone], north_m: float, east_m: float, now: float,
                      limits: FleeLimits) -> float:
    """The soonest any blocking animal reaches its keep-out edge around the
    drone while the drone backs away at that ring's speed (0: already inside;
    inf: no animal gains on it)."""
    soonest = math.inf
    for z in zones:
        if not z.blocks:
            continue
        an, ae = z.position_at(now)
        dn, de = north_m - an, east_m - ae
        d = math.hypot(dn, de)
        room = d - (z.keepout_m + limits.sigma_scale * z.sigma_at(now) + limits.margin_m)
        if room <= 0:
            return 0.0
        closing = (z.v_north_m_s * dn + z.v_east_m_s * de) / d      # the animal's speed toward the drone
        gain = closing - z.max_approach_speed_m_s * limits.approach_speed_fraction
        if gain > 0:
            soonest = min(soonest, room / gain)
    return soonest


class EmergencyLatch:
    """Is a keep-out at stake? With hysteresis, and the episodes it saw."""

    def __init__(self, enter_s: float) -> None:
        self.enter_s = enter_s
        self.active = False
        self.episodes: list[tuple[float, float]] = []     # (start_s, end_s); the last is open while active

    def update(self, now: float, time_to_keepout: float) -> bool:
        if self.active and time_to_keepout > CLEAR_FACTOR * self.enter_s:
            self.active = False
        elif not self.active and time_to_keepout < self.enter_s:
            self.active = True
            self.episodes.append((now, now))
        if self.active:
            self.episodes[-1] = (self.episodes[-1][0], now)
        return self.active
