"""Keep-outs as the autopilot's fence and the rally points (companion.core.fence_plan).
Given animals, static zones and a vehicle / When the fence is worked out / Then ..."""

import math

import pytest

from companion.configfiles.reader import load_species
from companion.core.config import StaticZone
from companion.core.fence_plan import (
    FenceCircle,
    FenceZones,
    fence_items,
    fence_zones,
    rally_items,
    rally_points,
    zones_moved,
)
from companion.core.frames import GeoOrigin
from companion.core.guard_config import AutopilotGuardConfig
from companion.core.protocol import (
    MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
    MAV_CMD_NAV_RALLY_POINT,
)
from companion.core.tracks import PredictedAnimal

SPECIES = load_species()
ORIGIN = GeoOrigin(-19.2850, 23.4370, 945.0)
CONFIG = AutopilotGuardConfig(enabled=True)
FAR = (-2000.0, -2000.0)                     # a vehicle nowhere near


def animal(north, east, species="elephant", key=1, override=None):
    return PredictedAnimal(0.0, north, east, 0.0, 0.0, 0.0, 0.0, key=(100, key), species=species, confidence=0.9,
                           sigma_m=2.0, sigma_growth_m_s=0.5, age_s=0.1, alert_radius_override_m=override)


def zones(animals, vehicle=FAR, return_alt_m=60.0, static=(), **config):
    cfg = AutopilotGuardConfig(enabled=True, **config)
    return fence_zones(animals, SPECIES, static, vehicle, return_alt_m, 0.0, cfg, group_link_m=30.0)


def test_an_animal_becomes_an_exclusion_circle_of_its_keep_out_plus_the_margin():
    (c,) = zones([animal(150.0, 450.0)]).circles
    assert (c.north_m, c.east_m, c.radius_m) == (150.0, 450.0, 105.0)
    (c,) = zones([animal(0.0, 0.0, override=250.0)]).circles
    assert c.radius_m == 255.0


def test_a_herd_shares_one_circle_that_covers_every_member():
    herd = [animal(150.0, 450.0, key=1), animal(160.0, 458.0, key=2), animal(138.0, 444.0, key=3)]
    far = animal(-400.0, 200.0, "impala", key=4)
    result = zones(herd + [far])
    assert len(result.circles) == 2
    big = max(result.circles, key=lambda c: c.radius_m)
    assert all(math.hypot(a.north_m - big.north_m, a.east_m - big.east_m) + 105.0 <= big.radius_m + 1e-9 for a in herd)


def test_species_the_return_altitude_clears_are_left_to_it_and_the_others_stay():
    gulls, elephant = animal(0.0, 300.0, "laughing_gull", key=1), animal(0.0, 900.0, key=2)
    low = zones([gulls, elephant], return_alt_m=60.0)
    high = zones([gulls, elephant], return_alt_m=96.0)
    assert len(low.circles) == 2 and low.overflown == ()
    assert [c.east_m for c in high.circles] == [900.0] and high.overflown == ("colonial_waterbirds_gulls",)


@pytest.mark.parametrize("distance, radius", [(200.0, 105.0), (110.0, 95.0), (115.0, 100.0), (15.5, None), (0.0, None)])
def test_no_fence_edge_comes_nearer_the_vehicle_than_the_clearance(distance, radius):
    # Given an elephant `distance` m from the vehicle (clearance 15 m)
    result = zones([animal(0.0, distance)], vehicle=(0.0, 0.0), vehicle_clearance_m=15.0)
    # Then its circle is shrunk to stay 15 m off the vehicle, or left out
    if radius is None:
        assert result.circles == () and result.left_out_near_vehicle == 1
    else:
        assert result.circles[0].radius_m == pytest.approx(radius)


def test_static_zones_ride_along_as_drawn_and_a_box_is_a_4_vertex_polygon():
    static = (StaticZone("lake", 0.0, 0.0, 80.0),
              StaticZone("camp", north_min_m=100.0, north_max_m=200.0, east_min_m=-50.0, east_max_m=50.0))
    result = zones([], static=static)
    assert result.circles == (FenceCircle(0.0, 0.0, 80.0, "lake"),)
    assert result.boxes[0].vertices == ((100.0, -50.0), (100.0, 50.0), (200.0, 50.0), (200.0, -50.0))
    items = fence_items(result, ORIGIN)
    assert [i.command for i in items] == [MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION] + [MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION] * 4
    assert items[0].param1 == 80.0 and {i.param1 for i in items[1:]} == {4.0}
    north, east, _ = ORIGIN.to_ned(items[1].x * 1e-7, items[1].y * 1e-7)
    assert (round(float(north)), round(float(east))) == (100, -50)


def test_a_zone_is_uploaded_again_only_once_it_moved_or_grew_past_the_threshold():
    before = FenceZones((FenceCircle(0.0, 0.0, 105.0), FenceCircle(500.0, 0.0, 105.0)))
    nudged = FenceZones((FenceCircle(503.0, 0.0, 105.0), FenceCircle(0.0, 4.0, 107.0)))     # order does not matter
    walked = FenceZones((FenceCircle(0.0, 6.0, 105.0), FenceCircle(500.0, 0.0, 105.0)))
    assert not zones_moved(before, nudged, 5.0)
    assert zones_moved(before, walked, 5.0)
    assert zones_moved(before, FenceZones(before.circles[:1]), 5.0)           # one went
    assert zones_moved(None, FenceZones(), 5.0)                               # never uploaded


def test_rally_points_are_waypoints_beyond_every_caution_ring_and_the_stand_off_not_at_home():
    waypoints = [(0.0, 10.0), (0.0, 100.0), (0.0, 450.0), (0.0, 800.0), (0.0, 805.0), (300.0, 450.0)]
    elephant = animal(150.0, 450.0)                        # caution ring 200 m
    points = rally_points(waypoints, [elephant], SPECIES, (), home=(0.0, 0.0), standoff_m=100.0,
                          config=CONFIG, limit=4)
    assert points == ((0.0, 100.0), (0.0, 800.0))        # (0,10) is home, (0,450) and (300,450) in the ring, 805 ~ 800
    (item,) = rally_items(points[:1], ORIGIN, altitude_m=96.0)
    assert item.command == MAV_CMD_NAV_RALLY_POINT and item.z == 96.0
