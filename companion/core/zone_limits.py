"""What the animals' zones allow guidance this tick: caution-ring braking and keep-out closing.

    limits = zone_limits(zones, vehicle, direction, path_ahead, now, speed, why, cfg,
                         ring_buffer_m=5.0, sigma_scale=2.0)
    limits.speed_m_s, limits.why, limits.ring_cap_m_s

Each zone's caution ring (caution + ring_buffer_m + sigma_scale × sigma)
caps the 3-D speed at approach_speed_fraction × the species' approach speed
inside it, and the vehicle must already be that slow where it enters. Where
it will enter is a question of the path, not of the distance to the ring: a
route running round the ring at cruise, a few metres outside it, never
enters and need not brake (a radial braking curve slowed such a drone to
its braking speed all the way round, and made the planner keep a whole
stopping distance off every ring). So outside a ring the cap is the
smaller of

* the braking curve to where the path ahead first enters the ring, less
  what the animal can walk toward the vehicle while it brakes:
  v <= sqrt(approach² + 2 a (s - closing × brake time));
* the radial gap the ring could close while the vehicle brakes, at the
  animal's closing speed (its track's, plus its velocity sigma, at least
  RING_CLOSING_FLOOR_M_S: a grazer can turn toward the drone):
  v <= approach + a × gap / closing. Off the path (a gust, a turn) the
  vehicle still cannot be carried into a ring at speed.

Keep-outs keep guidance's closing-speed limit: the vehicle could stop before
the keep-out's edge along the direction it flies.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from companion.core.config import GuidanceConfig
from companion.core.polyline import first_entry_m
from companion.core.prediction import AnimalZone
from companion.core.state import NedState

# The slowest an animal is taken to close on the vehicle while it brakes for the ring.
RING_CLOSING_FLOOR_M_S = 1.0


def ring_brake_gap_m(cruise_speed_m_s: float, accel_m_s2: float) -> float:
    """How far outside a ring a vehicle at cruise can pass without the
    radial cap slowing it: what an animal closing at the floor speed walks
    while the vehicle brakes from cruise (to standstill, an upper bound)."""
    return RING_CLOSING_FLOOR_M_S * cruise_speed_m_s / accel_m_s2


@dataclass(frozen=True)
class ZoneLimits:
    """What the animals' zones allow this tick (before guidance's ring memory)."""
    speed_m_s: float
    why: str
    nearest_m: float              # horizontal, to the nearest predicted animal (inf: none)
    in_caution_ring: bool
    ring_cap_m_s: float           # a 3-D speed cap: the judge of protocol counts climbs too
    inside_cap_m_s: float         # the approach speed of the rings the vehicle is in


def zone_limits(zones: Sequence[AnimalZone], vehicle: NedState, direction: np.ndarray, path_ahead: np.ndarray,
                now: float, speed: float, why: str, cfg: GuidanceConfig, *, ring_buffer_m: float,
                sigma_scale: float, ring_caps: bool = True) -> ZoneLimits:
    """Cut `speed` for every zone (module docstring); `direction` is a unit
    vector (or zero) the vehicle flies along, `path_ahead` the K×2 path from
    the vehicle's projection on. `ring_caps` off lifts the rings' caps."""
    if not zones:
        return ZoneLimits(speed, why, math.inf, False, math.inf, math.inf)
    a = cfg.max_accel_m_s2
    here = np.array([vehicle.north_m, vehicle.east_m])
    # Per zone: where it is now, its ring's radius, the fastest it may walk.
    table = np.array([(*z.position_at(now), z.caution_m + ring_buffer_m + sigma_scale * z.sigma_at(now),
                       math.hypot(z.v_north_m_s, z.v_east_m_s) + z.velocity_sigma_m_s) for z in zones])
    rel = table[:, :2] - here
    dist = np.hypot(rel[:, 0], rel[:, 1])
    gap = dist - table[:, 2]
    # A zone farther out than braking from `speed` spans (with the animal closing meanwhile) cuts
    # nothing: no ring cap, and its keep-out (inside its ring) leaves room to stop. Guidance runs
    # at the setpoint rate over every track; most are far.
    reach = speed * speed / (2.0 * a) + np.maximum(table[:, 3], RING_CLOSING_FLOOR_M_S) * speed / a + 1.0
    near = np.flatnonzero(gap < reach).tolist()
    entries = first_entry_m(np.vstack((here, path_ahead)), table[near, :3]) if ring_caps and near else None
    ring_cap = inside_cap = math.inf
    for j, k in enumerate(near):
        z, d, to_animal = zones[k], float(dist[k]), rel[k]
        approach = z.max_approach_speed_m_s * cfg.approach_speed_fraction
        if gap[k] < 0:
            inside_cap = min(inside_cap, approach)
        if entries is not None:
            closing = _closing_m_s(z, to_animal, d)
            walked = closing * max(speed - approach, 0.0) / a         # while the vehicle brakes
            along = math.sqrt(approach ** 2 + 2.0 * a * max(float(entries[j]) - walked, 0.0))
            cap = min(along, approach + a * max(float(gap[k]), 0.0) / closing)
            ring_cap = min(ring_cap, cap)
            if cap < speed:
                speed, why = cap, "caution_ring"
        if z.blocks and d > 1e-9:
            cos = float(direction @ to_animal) / d        # of the angle to the animal
            if cos > 0:
                room = max(d - z.keepout_m - sigma_scale * z.sigma_at(now), 0.0)
                limit = math.sqrt(2.0 * a * room) / cos
                if limit < speed:
                    speed, why = limit, "keep_out"
    return ZoneLimits(speed, why, float(dist.min()), bool((gap < 0).any()), ring_cap, inside_cap)


def _closing_m_s(zone: AnimalZone, to_animal: np.ndarray, d: float) -> float:
    """How fast the animal may walk at the vehicle: its track's velocity
    toward it, plus the velocity sigma, at least the floor."""
    toward = -(zone.v_north_m_s * to_animal[0] + zone.v_east_m_s * to_animal[1]) / d if d > 1e-9 else 0.0
    return max(float(toward) + zone.velocity_sigma_m_s, RING_CLOSING_FLOOR_M_S)
