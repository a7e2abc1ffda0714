"""The planner: every path keeps every animal's keep-out (the continuous
path, not just its cells), moving animals' predicted sweeps are avoided, a
start inside a zone escapes the shortest way out, a goal inside one is
replaced by the nearest safe point, and classic mode (n = 0) is the paper's
comparison."""

import math
from dataclasses import replace

import numpy as np
import pytest

from companion.core.config import CompanionConfig, GeofenceConfig, PlannerConfig, StaticZone
from companion.core.errors import InvalidInput, NoPath
from companion.core.inflation import polyline_clearance
from companion.core.planner import Planner
from companion.core.species import Species, SpeciesTable
from companion.core.tracks import PredictedAnimal

VOLE = Species("vole", alert_radius_m=5.0, min_altitude_m=60.0, provenance="test", confidence="high")
TERN = Species("tern", alert_radius_m=5.0, min_altitude_m=10.0, overflight_allowed=True,
               provenance="test", confidence="high")
SPECIES = SpeciesTable({"vole": VOLE, "tern": TERN})

# Exact radii: no uncertainty, margin or (practically) stopping distance, so a
# vole's planned radius is its 5 m keep-out.
EXACT = PlannerConfig(cell_m=1.0, window_margin_m=15.0, max_window_cells=200, horizon_s=20.0,
                      margin_m=0.0, sigma_scale=0.0, max_decel_m_s2=1000.0, group_link_m=0.0)
FENCE = GeofenceConfig(north_min_m=-100, north_max_m=100, east_min_m=-100, east_max_m=100)
ALT = -20.0   # fly 20 m above the origin; animals on the ground (down 0)


def planner(config: PlannerConfig = EXACT, fence: GeofenceConfig | None = FENCE, speed_m_s: float = 1.0,
            **kw) -> Planner:
    return Planner(config, SPECIES, geofence=fence, cruise_speed_m_s=speed_m_s, **kw)


def vole(north, east, vn=0.0, ve=0.0, key=1, species="vole", sigma=0.0) -> PredictedAnimal:
    return PredictedAnimal(0.0, north, east, 0.0, vn, ve, key=(0, key), species=species, confidence=1.0,
                           sigma_m=sigma, sigma_growth_m_s=0.0, age_s=0.0)


def clearance(plan, north, east) -> float:
    """Smallest distance from a point to the plan's straight legs (metres)."""
    return float(polyline_clearance(plan.waypoints_ned[:, :2], np.array([[north, east]]))[0])


def ascii_zones(picture: str, cell_m: float = 1.0) -> tuple[list[StaticZone], dict[str, tuple[float, float]]]:
    """'#' cells become 1-cell static boxes; letters mark points (cell centres).
    North is up; the bottom-left character is the cell at north 0, east 0."""
    rows = [line.strip() for line in picture.strip().splitlines()]
    zones, marks = [], {}
    for i, line in enumerate(reversed(rows)):
        for j, ch in enumerate(line):
            n, e = i * cell_m, j * cell_m
            if ch == "#":
                zones.append(StaticZone(north_min_m=n, north_max_m=n + cell_m, east_min_m=e, east_max_m=e + cell_m))
            elif ch != ".":
                marks[ch] = (n + cell_m / 2, e + cell_m / 2)
    return zones, marks


def test_path_goes_around_an_animal_and_its_straight_legs_keep_the_keep_out():
    # When a path is planned past a vole on the line
    plan = planner().plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)])

    # Then its straight legs keep the vole's 5 m keep-out, by a short detour, with nothing escaped or replaced
    assert clearance(plan, 0.5, 20) >= 5.0
    assert plan.length_m < 45.0                      # a detour, not a tour
    assert not (plan.start_escaped or plan.goal_substituted or plan.goal_clipped)


def test_random_herds_never_see_a_path_inside_their_keep_out():
    # Given 40 random herds of six voles between start and goal
    rng = np.random.default_rng(7)
    p = planner(replace(EXACT, window_margin_m=25.0))
    checked = 0

    # When a path is planned through each
    for _ in range(40):
        animals = [vole(float(n), float(e), key=k)
                   for k, (n, e) in enumerate(rng.uniform([-20, 5], [20, 55], size=(6, 2)))]
        start, goal = (0.0, 0.0, ALT), (0.0, 60.0, ALT)
        if any(math.hypot(a.north_m - s[0], a.east_m - s[1]) < 8 for a in animals for s in (start, goal)):
            continue
        try:
            plan = p.plan(start, goal, animals)
        except NoPath:
            continue
        checked += 1

        # Then no leg of any path enters a vole's keep-out, and most herds leave a way through
        for a in animals:
            assert clearance(plan, a.north_m, a.east_m) >= 5.0, (a, plan.waypoints_ned)
    assert checked >= 20


def test_plan_starts_at_the_vehicle_and_ends_exactly_at_the_goal_at_the_goal_altitude():
    # When a path is planned across an open field
    plan = planner().plan((0.3, 0.7, -5.0), (10.2, 30.9, ALT), [])

    # Then it starts at the vehicle, ends exactly at the goal at the goal's altitude, in one straight leg
    assert plan.waypoints_ned[0].tolist() == [0.3, 0.7, -5.0]
    assert plan.waypoints_ned[-1].tolist() == [10.2, 30.9, ALT]
    assert plan.goal_ned == (10.2, 30.9, ALT) and plan.reaches_goal
    assert len(plan.waypoints_ned) == 2                    # open field: one straight leg
    assert plan.length_m == pytest.approx(math.hypot(9.9, 30.2))


def test_moving_animal_sweep_blocks_its_future_path():
    # Given a vole 25 m south of the line walking north at 2 m/s: within the horizon it crosses the line
    #
    #      S . . . . . . . . . ^ . . . . . . . . . G      north 0
    #                          |
    #                          V   (north -25, walking north)
    # and a fast drone (10 m/s) that could meet the vole anywhere along its track
    walker = vole(-25.0, 20.0, vn=2.0)
    wide = replace(EXACT, window_margin_m=40.0)

    # When a path is planned along the line
    plan = planner(wide, speed_m_s=10.0).plan((0, 0, ALT), (0, 40, ALT), [walker], now=0.0)

    # Then every point the vole will occupy over the horizon keeps its keep-out
    for t in np.linspace(0.0, 20.0, 41):
        assert clearance(plan, -25.0 + 2.0 * t, 20.0) >= 5.0

    # And standing still at the same spot the vole would not be in the way at all
    still = planner(wide, speed_m_s=10.0).plan((0, 0, ALT), (0, 40, ALT), [vole(-25.0, 20.0)], now=0.0)
    assert len(still.waypoints_ned) == 2 and plan.length_m > still.length_m


def test_animal_walking_at_the_drone_makes_the_plan_escape_the_shortest_way_out():
    # Given a vole 2 m north of the drone, inside its 5 m keep-out
    # When a path is planned
    plan = planner().plan((0.5, 0.5, ALT), (0.5, 40.5, ALT), [vole(2.5, 0.5)])

    # Then it starts by escaping
    assert plan.start_escaped
    first_free = next(c for c in plan.cells if not plan.blocked[tuple(c)])
    n, e = plan.grid.cell_to_world(*first_free)

    # And the escape heads away from the vole (south), is about as short as possible, and keeps the keep-out after
    assert n < 0.5
    assert math.hypot(n - 0.5, e - 0.5) <= 5.0 - 2.0 + 2 * 2.2 + 1.0
    assert clearance_after_escape(plan, 2.5, 0.5) >= 5.0


def test_an_animal_is_approaching_only_when_inside_its_keep_out_or_walking_at_the_drone():
    # Given a drone 6 m from a vole: outside its 5 m keep-out, inside the planner's disc (keep-out + grid pad)
    drone = (0.5, 0.5, ALT)

    # When the vole stands there, walks at the drone, or stands 4 m away
    standing = planner().plan(drone, drone, [vole(6.5, 0.5)])
    walking = planner().plan(drone, drone, [vole(6.5, 0.5, vn=-0.5)])
    close = planner().plan(drone, drone, [vole(4.5, 0.5)])

    # Then every plan leads out, but only the walker and the vole within its keep-out approach the drone
    assert standing.start_escaped and walking.start_escaped and close.start_escaped
    assert not standing.animal_approaching
    assert walking.animal_approaching and close.animal_approaching


def test_an_escape_turns_away_from_another_animals_caution_ring_and_waits_at_the_way_out():
    # Given a drone in the path of a vole walking south at it, equally near the way out west and east,
    # and a second vole standing 16 m to the west (its 10 m caution ring reaches the west way out)
    drone = (0.5, 0.5, ALT)
    walker = vole(4.5, 0.5, vn=-0.5, key=1)
    bystander = vole(0.5, -15.5, key=2)
    alone = planner().plan(drone, drone, [walker])
    assert alone.goal_ned[1] < 0.5                        # alone, the tie goes west

    # When it plans with both
    plan = planner().plan(drone, drone, [walker, bystander])

    # Then it escapes east, away from the bystander, and the plan ends at the way out
    assert plan.start_escaped and plan.goal_substituted
    assert plan.goal_ned[1] > 0.5
    assert not plan.blocked[plan.grid.world_to_cell(*plan.goal_ned[:2])]
    assert np.all(np.diff(plan.waypoints_ned[:, 1]) > 0)  # straight out east, no detour back toward the goal


def test_with_hysteresis_a_drone_just_outside_a_zone_is_led_further_out_not_escaping():
    # Given a standing vole whose 5 m keep-out (+ the grid's pad) the drone is just outside
    still = vole(0.5, 0.5)
    cfg = replace(EXACT, escape_margin_m=6.0)

    # When it plans with the post-escape hysteresis on
    plan = planner(cfg).plan((0.5, 10.0, ALT), (0.5, 10.0, ALT), [still], hysteresis=True)

    # Then it is not escaping (it is outside the zone), but it waits escape_margin_m farther out
    assert not plan.start_escaped
    assert plan.goal_substituted
    end = plan.waypoints_ned[-1]
    assert math.hypot(end[0] - 0.5, end[1] - 0.5) >= 5.0 + 6.0


def test_a_slow_caution_ring_is_flown_round_when_that_is_quicker_than_crawling_through_it():
    # Given a standing vole on the straight line (keep-out 5 m, caution ring 10 m at its 2 m/s approach
    # speed) and a drone cruising at 10 m/s: hugging the keep-out means ~25 m at 2 m/s inside the ring
    still = vole(0.5, 20.5)
    route = dict(vehicle_ned=(0.5, 0.5, ALT), goal_ned=(0.5, 40.5, ALT), predicted_animals=[still])

    # When planned with the rings' slow flight in the cost, and without it
    timed = planner(replace(EXACT, window_margin_m=30.0), speed_m_s=10.0).plan(**route)
    shortest = planner(replace(EXACT, window_margin_m=30.0, ring_speed_cost=False), speed_m_s=10.0).plan(**route)

    # Then the timed path keeps outside the caution ring, where the shortest one cuts through it
    assert clearance(timed, 0.5, 20.5) >= VOLE.caution_radius_m
    assert clearance(shortest, 0.5, 20.5) < VOLE.caution_radius_m
    assert timed.length_m > shortest.length_m


def test_a_route_round_a_ring_passes_it_by_guidances_braking_gap_not_a_stopping_distance():
    # Given a standing vole (caution ring 10 m) and a drone cruising at 4 m/s that brakes at 1 m/s^2:
    # 8 m to stop from cruise, kept off the keep-out; guidance brakes only where a path enters a
    # ring, so a ring needs the 4 m an animal closing at 1 m/s walks while the drone stops
    still = vole(0.5, 30.5)
    p = planner(replace(EXACT, window_margin_m=40.0, max_decel_m_s2=1.0), speed_m_s=4.0)

    # When a route is planned past it
    plan = p.plan((0.5, 0.5, ALT), (0.5, 60.5, ALT), [still])

    # Then it keeps the keep-out with its stopping distance and the ring, but not the ring + 8 m
    assert 5.0 + 8.0 <= clearance(plan, 0.5, 30.5) < VOLE.caution_radius_m + 8.0


def test_a_ring_is_priced_with_the_uncertainty_its_animal_has_now_not_the_one_grown_over_the_horizon():
    # Given a lark standing on the line (keep-out 5 m, caution ring 40 m), tracked to within 0 m now
    # but 10 m in 20 s (it may start walking at 0.5 m/s): its keep-out is planned 5 + 2 x 10 = 25 m
    lark = Species("lark", alert_radius_m=5.0, min_altitude_m=60.0, caution_radius_m=40.0,
                   provenance="test", confidence="high")
    p = Planner(replace(EXACT, window_margin_m=80.0, max_window_cells=400, sigma_scale=2.0), SpeciesTable({"lark": lark}),
                geofence=None, cruise_speed_m_s=5.0)
    standing = PredictedAnimal(0.0, 0.5, 80.5, 0.0, key=(0, 1), species="lark", confidence=1.0,
                               sigma_m=0.0, sigma_growth_m_s=0.5, age_s=0.0)

    # When a route is planned past it
    plan = p.plan((0.5, 0.5, ALT), (0.5, 160.5, ALT), [standing])

    # Then it goes round the ring guidance will fly (40 m, nothing grown), not 20 m farther out
    assert 40.0 <= clearance(plan, 0.5, 80.5) < 40.0 + 2 * 10.0


def clearance_after_escape(plan, north, east) -> float:
    """Clearance of the plan's legs after it has left the blocked cells."""
    k = next(i for i, c in enumerate(plan.cells) if not plan.blocked[tuple(c)])
    cell = plan.cells[k]
    first = np.array(plan.grid.cell_to_world(*cell))
    pts = plan.waypoints_ned[:, :2]
    # Drop the waypoints that lie in the escape leg (inside blocked cells).
    rest = [p for p in pts if not plan.blocked[plan.grid.world_to_cell(*p)]]
    pts = np.vstack([first, *rest])
    return float(polyline_clearance(pts, np.array([[north, east]]))[0])


def test_goal_inside_a_zone_is_replaced_by_the_nearest_safe_point():
    # When the goal is 2 m from a vole, inside its keep-out
    plan = planner().plan((0.5, 0.5, ALT), (0.5, 40.5, ALT), [vole(0.5, 42.5)])

    # Then it is replaced by the nearest safe point, at the goal's altitude, and the path keeps the keep-out
    assert plan.goal_substituted and not plan.reaches_goal
    end_n, end_e, end_d = plan.goal_ned
    assert end_d == ALT
    assert math.hypot(end_n - 0.5, end_e - 42.5) >= 5.0                   # safe
    assert math.hypot(end_n - 0.5, end_e - 40.5) <= 5.0 - 2.0 + 2 * 2.2 + 1.0  # and nearest
    assert clearance(plan, 0.5, 42.5) >= 5.0


def test_classic_mode_blocks_only_each_animals_own_cell():
    # Given the classic planner (n = 0)
    classic = planner(replace(EXACT, classic=True))

    # When it plans past a vole on the line
    plan = classic.plan((0.5, 0.5, ALT), (0.5, 40.5, ALT), [vole(0.5, 20.5)])

    # Then the path brushes past the animal, whose cell alone is blocked besides the fence
    assert clearance(plan, 0.5, 20.5) < 2.0                   # brushes past the animal
    assert plan.blocked[plan.grid.world_to_cell(0.5, 20.5)]
    animal_cells = plan.blocked.copy()
    animal_cells[plan.grid.world_to_cell(0.5, 20.5)] = False
    fence_only = planner(replace(EXACT, classic=True)).plan((0.5, 0.5, ALT), (0.5, 40.5, ALT), []).blocked
    assert np.array_equal(animal_cells, fence_only)


def test_overflight_above_min_altitude_is_not_blocked_where_the_species_allows_it():
    # Given a tern, which the drone may overfly above 10 m
    # When the drone plans at 20 m
    high = planner().plan((0, 0, -20.0), (0, 40, -20.0), [vole(0.5, 20, species="tern")])

    # Then it flies straight over it
    assert len(high.waypoints_ned) == 2                       # straight over the tern

    # And at 5 m it goes round
    low = planner().plan((0, 0, -5.0), (0, 40, -5.0), [vole(0.5, 20, species="tern")])
    assert clearance(low, 0.5, 20) >= 5.0


def test_the_lower_of_vehicle_and_goal_altitude_decides_overflight():
    # When the vehicle is above the tern's floor but the goal below it
    plan = planner().plan((0, 0, -20.0), (0, 40, -5.0), [vole(0.5, 20, species="tern")])

    # Then the path goes round the tern
    assert clearance(plan, 0.5, 20) >= 5.0


def test_position_uncertainty_grows_the_zone():
    # When a vole's position is uncertain by 3 m, scaled by 2
    wide = planner(replace(EXACT, sigma_scale=2.0)).plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20, sigma=3.0)])

    # Then the path keeps 6 m more than the keep-out
    assert clearance(wide, 0.5, 20) >= 5.0 + 2.0 * 3.0


def test_static_zones_drawn_as_ascii_are_avoided_and_a_closed_wall_means_no_path():
    # Given a wall with a gap, drawn as ASCII, between start and goal
    zones, marks = ascii_zones("""
        ..........
        ....#.....
        .S..#...G.
        ....#.....
        ..........
    """)
    p = planner(replace(EXACT, window_margin_m=2.0), fence=GeofenceConfig(
        north_min_m=0, north_max_m=5, east_min_m=0, east_max_m=10))
    s, g = marks["S"], marks["G"]

    # When a path is planned
    plan = p.plan((*s, ALT), (*g, ALT), [], static_zones=zones)

    # Then it never enters a blocked cell, and goes round the wall
    for c in plan.cells:
        assert not plan.blocked[tuple(c)]
    assert plan.length_m > 7.0                               # goes round the wall

    # And a wall closed from fence to fence leaves no path
    wall, _ = ascii_zones("""
        ....#.....
        ....#.....
        .S..#...G.
        ....#.....
        ....#.....
    """)
    with pytest.raises(NoPath):
        p.plan((*s, ALT), (*g, ALT), [], static_zones=wall)


def test_a_wall_longer_than_the_window_margin_is_gone_round_through_a_wider_window():
    # Given a wall across the line to the goal, 60 m long, where the window's margin is 15 m
    wall = [StaticZone(north_min_m=-30.0, north_max_m=30.0, east_min_m=19.0, east_max_m=21.0)]
    p = planner()

    # When a path is planned from one side to the other
    plan = p.plan((0, 0, ALT), (0, 40, ALT), [], static_zones=wall)

    # Then it reaches the goal round an end of the wall, on a window wider than the margin
    assert plan.reaches_goal and plan.length_m > 2 * math.hypot(30.0, 20.0)
    assert max(abs(n) for n, _, _ in plan.waypoints_ned) > 30.0
    for c in plan.cells:
        assert not plan.blocked[tuple(c)]

    # And a wall from fence to fence still leaves no path (the drone holds)
    with pytest.raises(NoPath):
        p.plan((0, 0, ALT), (0, 40, ALT), [], static_zones=[replace(wall[0], north_min_m=-150, north_max_m=150)])


def test_an_animal_at_the_drone_is_escaped_even_when_the_goal_is_cut_off():
    # Given a wall closed from fence to fence between start and goal
    zones, marks = ascii_zones("""
        ..............#.......
        ..............#.......
        ..............#.......
        ..S...........#....G..
        ..............#.......
        ..............#.......
        ..............#.......
    """)
    p = planner(replace(EXACT, window_margin_m=2.0), fence=GeofenceConfig(
        north_min_m=0, north_max_m=7, east_min_m=0, east_max_m=22))
    s, g = marks["S"], marks["G"]

    # Then a free drone has no path, and holds
    with pytest.raises(NoPath):                                  # free drone, no route: hold
        p.plan((*s, ALT), (*g, ALT), [], static_zones=zones)

    # When a vole comes within 2 m of the drone
    plan = p.plan((*s, ALT), (*g, ALT), [vole(s[0], s[1] - 2.0)], static_zones=zones)

    # Then the plan escapes to the nearest safe point on the drone's side of the wall, out of the keep-out
    assert plan.start_escaped and plan.goal_substituted and plan.goal_unreachable
    end_n, end_e, _ = plan.goal_ned
    assert not plan.blocked[plan.grid.world_to_cell(end_n, end_e)]
    assert math.hypot(end_n - s[0], end_e - (s[1] - 2.0)) >= 5.0   # out of the vole's keep-out
    assert end_e < 14.0                                            # on the drone's side of the wall


def test_circle_static_zone_from_config_is_avoided():
    # Given a circular camp zone in the config
    cfg = replace(EXACT, static_zones=(StaticZone(name="camp", north_m=0.0, east_m=20.0, radius_m=6.0),))

    # When a path is planned past it
    plan = planner(cfg).plan((0, 0, ALT), (0, 40, ALT), [])

    # Then it keeps out of the camp
    assert clearance(plan, 0.0, 20.0) >= 6.0


def test_the_path_never_leaves_the_geofence():
    # Given a fence 3 m south of the line, and a vole straddling the line:
    # going round the north side is the only way inside the fence
    fence = GeofenceConfig(north_min_m=-3, north_max_m=30, east_min_m=-3, east_max_m=60)

    # When a path is planned
    plan = planner(fence=fence).plan((0, 0, ALT), (0, 40, ALT), [vole(-2.0, 20)])

    # Then it stays inside the fence and keeps the vole's keep-out
    pts = plan.waypoints_ned
    assert (pts[:, 0] >= -3).all() and (pts[:, 0] <= 30).all()
    assert (pts[:, 1] >= -3).all() and (pts[:, 1] <= 60).all()
    assert clearance(plan, -2.0, 20) >= 5.0


def test_a_goal_beyond_the_window_is_approached_through_its_edge():
    # Given a planning window 50 cells wide and no fence
    p = planner(replace(EXACT, max_window_cells=50), fence=None)

    # When the goal is 500 m away
    plan = p.plan((0, 0, ALT), (0, 500, ALT), [])

    # Then the plan ends at the window's edge, towards the goal, and does not reach it
    assert plan.goal_clipped and not plan.reaches_goal
    assert plan.grid.cols <= 50
    east_edge = plan.grid.origin_east_m + plan.grid.cols * plan.grid.cell_m
    assert plan.goal_ned[1] == pytest.approx(east_edge - 0.5) and abs(plan.goal_ned[0]) < 1.0
    assert plan.goal_ned[1] > 30.0          # the window reaches ahead, towards the goal


def test_cost_band_buys_extra_clearance_when_it_is_cheap():
    # Given a vole 3 m off the line
    cfg = replace(EXACT, window_margin_m=30.0)
    animals = [vole(3.0, 20)]

    # When paths are planned with and without a cost band around the keep-outs
    plain = planner(cfg).plan((0, 0, ALT), (0, 40, ALT), animals)
    banded = planner(replace(cfg, cost_band=True, cost_band_m=8.0, cost_band_weight=5.0)).plan(
        (0, 0, ALT), (0, 40, ALT), animals)

    # Then the banded path keeps more than a metre further away
    assert clearance(banded, 3.0, 20) > clearance(plain, 3.0, 20) + 1.0


def test_plan_records_zones_discs_grid_and_timings_from_an_injected_clock():
    # Given a planner with an injected clock
    ticks = iter(range(100))

    # When it plans past a vole at t = 3 s
    plan = planner(clock=lambda: next(ticks) / 1000.0).plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], now=3.0)

    # Then the plan records its time, the zones, the discs, a read-only grid and the step timings by that clock
    assert plan.time_s == 3.0 and [z.track_id for z in plan.zones] == [1]
    assert plan.discs and plan.blocked.shape == plan.grid.shape
    assert not plan.blocked.flags.writeable
    assert set(plan.timings_ms) == {"predict", "inflate", "search", "smooth", "total"}
    steps = [ms for name, ms in plan.timings_ms.items() if name != "total"]
    assert plan.timings_ms["total"] == pytest.approx(sum(steps)) and min(steps) > 0

    # And a planner without a clock records no timings
    assert planner().plan((0, 0, ALT), (0, 40, ALT), []).timings_ms == {}


def test_from_config_uses_the_mission_cruise_speed_for_the_stopping_distance():
    # Given a config whose mission cruises at 6 m/s
    cfg = CompanionConfig()

    # When the planner is built from it
    p = Planner.from_config(replace(cfg, mission=replace(cfg.mission, cruise_speed_m_s=6.0)), SPECIES)

    # Then the stopping distance is from that speed, at the gentler of the two braking limits
    decel = min(cfg.planner.max_decel_m_s2, cfg.guidance.max_accel_m_s2)   # guidance brakes gentler
    assert p.sweep_params.stopping_m == pytest.approx(36.0 / (2 * decel))


@pytest.mark.parametrize("vehicle,goal,name", [
    ((math.nan, 0, 0), (0, 40, 0), "vehicle_ned"),
    ((0, 0, 0), (0, math.inf, 0), "goal_ned"),
    ((0, 0), (0, 40, 0), "vehicle_ned"),
])
def test_bad_points_are_a_typed_error_naming_the_argument(vehicle, goal, name):
    with pytest.raises(InvalidInput) as err:
        planner().plan(vehicle, goal, [])
    assert err.value.name == name
