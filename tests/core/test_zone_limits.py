"""The zones' speed limits (companion.core.zone_limits): the reach prefilter
skips only zones that cannot cut the speed, so every answer is the plain
loop's over every zone."""

import math

import numpy as np
import pytest

from companion.core.polyline import first_entry_m
from companion.core.prediction import animal_zones
from companion.core.tracks import PredictedAnimal
from companion.core.zone_limits import RING_CLOSING_FLOOR_M_S, zone_limits
from tests.core.test_guidance import CFG, SPECIES, at

BUFFER_M, SIGMAS = 5.0, 2.0


def plain_limits(zones, vehicle, direction, path_ahead, now, speed, why, cfg):
    """The reference: the module docstring's caps, zone by zone, no prefilter."""
    a = cfg.max_accel_m_s2
    here = np.array([vehicle.north_m, vehicle.east_m])
    nearest, in_ring, ring_cap, inside_cap = math.inf, False, math.inf, math.inf
    for z in zones:
        rel = np.array(z.position_at(now)) - here
        d = float(np.hypot(*rel))
        ring = z.caution_m + BUFFER_M + SIGMAS * z.sigma_at(now)
        nearest, in_ring = min(nearest, d), in_ring or d < ring
        approach = z.max_approach_speed_m_s * cfg.approach_speed_fraction
        if d < ring:
            inside_cap = min(inside_cap, approach)
        toward = -(z.v_north_m_s * rel[0] + z.v_east_m_s * rel[1]) / d
        closing = max(toward + z.velocity_sigma_m_s, RING_CLOSING_FLOOR_M_S)
        entry = float(first_entry_m(np.vstack((here, path_ahead)), np.array([[*z.position_at(now), ring]]))[0])
        walked = closing * max(speed - approach, 0.0) / a
        cap = min(math.sqrt(approach ** 2 + 2 * a * max(entry - walked, 0.0)), approach + a * max(d - ring, 0.0) / closing)
        ring_cap = min(ring_cap, cap)
        if cap < speed:
            speed, why = cap, "caution_ring"
        cos = float(direction @ rel) / d
        if z.blocks and cos > 0:
            limit = math.sqrt(2 * a * max(d - z.keepout_m - SIGMAS * z.sigma_at(now), 0.0)) / cos
            if limit < speed:
                speed, why = limit, "keep_out"
    return speed, why, nearest, in_ring, ring_cap, inside_cap


def test_every_limit_is_the_plain_loops_over_every_zone():
    rng = np.random.default_rng(3)
    for _ in range(200):
        # Given elks standing and walking anywhere within 150 m of a vehicle on a random path
        animals = [PredictedAnimal(0.0, *rng.uniform(-150, 150, 2), 0.0, *rng.normal(0, 1.5, 2), 0.0,
                                   key=(0, k), species="elk", confidence=1.0, sigma_m=float(rng.uniform(0, 3)),
                                   sigma_growth_m_s=0.0, age_s=0.0, velocity_sigma_m_s=float(rng.uniform(0, 0.5)))
                   for k in range(int(rng.integers(1, 12)))]
        zones = animal_zones(animals, SPECIES, flight_down_m=-40.0, group_link_m=0.0)
        path = np.cumsum(rng.uniform(-40, 40, (4, 2)), axis=0)
        vehicle = at(*(path[0] + rng.normal(0, 2, 2)))
        heading = path[1] - path[0]
        direction = heading / np.hypot(*heading)
        speed = float(rng.uniform(0.5, 8.0))

        # When both work out the limits
        got = zone_limits(zones, vehicle, direction, path, 0.0, speed, "cruise", CFG,
                          ring_buffer_m=BUFFER_M, sigma_scale=SIGMAS)
        want = plain_limits(zones, vehicle, direction, path, 0.0, speed, "cruise", CFG)

        # Then they agree on every one
        assert (got.speed_m_s, got.why, got.nearest_m, got.in_caution_ring) == (
            pytest.approx(want[0]), want[1], pytest.approx(want[2]), want[3])
        assert got.inside_cap_m_s == pytest.approx(want[5])
        if got.ring_cap_m_s < speed or want[4] < speed:      # a far zone's cap is left out: it cuts nothing
            assert got.ring_cap_m_s == pytest.approx(want[4])
