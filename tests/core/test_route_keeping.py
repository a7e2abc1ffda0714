"""Commitment (companion.core.route_keeping): a replan keeps the route being
flown while it stays free and about as quick, so two near-equal ways round
an obstacle do not take turns with every replan; a blocked or clearly worse
route is given up at once."""

from dataclasses import replace

import numpy as np
import pytest

from companion.core.config import StaticZone
from companion.core.grid import GridSpec
from companion.core.route_keeping import (
    KEEP_FRACTION,
    KEEP_M,
    OFF_ROUTE_M,
    kept_route,
    remaining_route,
    route_is_free,
    route_time_m,
    same_way_round,
    worth_keeping,
)
from tests.core.test_planner import ALT, EXACT, planner

ROUTE = np.array([[0.0, 0.0], [0.0, 50.0], [50.0, 50.0]])


def test_the_rest_of_a_route_starts_at_the_vehicle_and_keeps_the_corners_ahead():
    # When the vehicle is 2 m beside the first leg, 30 m along
    rest = remaining_route(ROUTE, (2.0, 30.0))

    # Then it flies on from where it is, through the corners still ahead
    assert rest.tolist() == [[2.0, 30.0], [0.0, 50.0], [50.0, 50.0]]
    # And off the route, or at its end, there is nothing to keep
    assert remaining_route(ROUTE, (OFF_ROUTE_M + 1.0, 30.0)) is None
    assert remaining_route(ROUTE, (50.0, 50.0)) is None


def test_a_route_is_free_only_if_every_leg_misses_every_blocked_cell_on_the_grid():
    grid = GridSpec(-10.0, -10.0, 1.0, 80, 80)
    blocked = grid.empty()
    assert route_is_free(grid, blocked, ROUTE)
    blocked[grid.world_to_cell(25.0, 50.0)] = True           # on the second leg
    assert not route_is_free(grid, blocked, ROUTE)
    assert not route_is_free(grid, grid.empty(), ROUTE + 100.0)  # off the grid


def test_a_routes_time_counts_the_cost_layer_under_it():
    grid = GridSpec(-10.0, -10.0, 1.0, 80, 80)
    cost = np.zeros(grid.shape, dtype=np.float32)
    assert route_time_m(grid, None, ROUTE) == pytest.approx(100.0)
    cost[:, :35] = 1.0                    # the first 45 m of the first leg (east -10 .. 25) costs double
    assert route_time_m(grid, cost, ROUTE) == pytest.approx(125.0, abs=0.3)


def test_the_hysteresis_keeps_a_route_up_to_3_percent_and_10_metres_slower():
    assert worth_keeping(100.0 * (1 + KEEP_FRACTION) + KEEP_M, 100.0)
    assert not worth_keeping(100.0 * (1 + KEEP_FRACTION) + KEEP_M + 0.1, 100.0)


def test_two_routes_go_the_same_way_round_unless_their_loop_winds_round_an_obstacle():
    start, goal, rock = [0.0, 0.0], [0.0, 200.0], np.array([[0.0, 100.0]])
    north = np.array([start, [40.0, 100.0], goal])
    wide_north = np.array([start, [60.0, 60.0], [60.0, 140.0], goal])
    south = np.array([start, [-40.0, 100.0], goal])
    weaving = np.array([start, [20.0, 50.0], [70.0, 100.0], [10.0, 150.0], goal])   # crosses `north` twice
    assert same_way_round(north, wide_north, rock) and same_way_round(north, weaving, rock)
    assert not same_way_round(north, south, rock) and not same_way_round(south, wide_north, rock)
    assert same_way_round(north, south, np.empty((0, 2)))          # nothing to go round
    assert same_way_round(north, south, np.array([[0.0, 300.0]]))  # beyond the goal: not between them


def test_a_quicker_route_the_same_way_round_is_taken_at_once_another_way_round_must_beat_the_hysteresis():
    # Given the route being flown round a rock by the north, 48 m out, and an empty grid
    grid = GridSpec(-100.0, -10.0, 2.0, 110, 120)
    flying = np.array([[0.0, 0.0], [48.0, 100.0], [0.0, 200.0]])
    rock = np.array([[0.0, 100.0]])
    keep = dict(grid=grid, blocked=grid.empty(), cost=None, passes=lambda route: True, obstacles_ne=rock)

    # When a replan finds a route 3 % quicker by the north (40 m out), or by the south
    north, south = np.array([[0.0, 0.0], [40.0, 100.0], [0.0, 200.0]]), np.array([[0.0, 0.0], [-40.0, 100.0], [0.0, 200.0]])
    assert route_time_m(grid, None, flying) <= route_time_m(grid, None, north) * (1 + KEEP_FRACTION) + KEEP_M

    # Then the refinement is taken, and the other way round is not (the route in hand is kept)
    assert kept_route(flying, (0.0, 0.0), new_ne=north, **keep) is None
    assert kept_route(flying, (0.0, 0.0), new_ne=south, **keep).tolist() == flying.tolist()


ROCK = StaticZone(name="rock", north_m=0.0, east_m=200.0, radius_m=40.0)
WIDE = replace(EXACT, cell_m=2.0, window_margin_m=80.0, max_window_cells=400, keep_route=True)
GOAL = (0.0, 400.0, ALT)


def side(plan) -> int:
    """+1: the plan goes round the rock by the north, -1: by the south."""
    far = plan.waypoints_ned[np.argmax(np.abs(plan.waypoints_ned[:, 0])), 0]
    return 1 if far > 0 else -1


def test_a_replan_keeps_the_way_round_it_is_flying_when_the_other_way_became_a_little_quicker():
    # Given a drone that planned round a rock on the line, one way (the tie-break's), and then drifted
    # 6 m to the other side of its route (2 m past the line), so that the other way is now a little quicker
    p = planner(WIDE, fence=None)
    first = p.plan((0.0, 0.0, ALT), GOAL, static_zones=(ROCK,))
    drifted = (-2.0 * side(first), 20.0, ALT)
    fresh = planner(WIDE, fence=None).plan(drifted, GOAL, static_zones=(ROCK,))
    assert side(fresh) == -side(first)

    # When it replans with the plan it is flying
    kept = p.plan(drifted, GOAL, static_zones=(ROCK,), keep=first)

    # Then it keeps going round the way it was, from where it is, to the goal itself (and without
    # planner.keep_route, off as shipped, it takes the new best)
    assert side(kept) == side(first)
    assert kept.waypoints_ned[0, :2].tolist() == list(drifted[:2]) and kept.waypoints_ned[-1].tolist() == list(GOAL)
    assert kept.length_m <= fresh.length_m * (1 + KEEP_FRACTION) + KEEP_M
    off = planner(replace(WIDE, keep_route=False), fence=None)
    assert side(off.plan(drifted, GOAL, static_zones=(ROCK,), keep=off.plan((0.0, 0.0, ALT), GOAL, static_zones=(ROCK,)))) == side(fresh)


def test_a_kept_route_is_given_up_once_it_is_blocked():
    # Given the same drone, and a wall that now closes the way it was going round
    p = planner(WIDE, fence=None)
    first = p.plan((0.0, 0.0, ALT), GOAL, static_zones=(ROCK,))
    near, far = sorted((30.0 * side(first), 120.0 * side(first)))
    wall = StaticZone(name="wall", north_min_m=near, north_max_m=far, east_min_m=198.0, east_max_m=202.0)

    # When it replans with the plan it is flying
    replanned = p.plan((0.0, 20.0, ALT), GOAL, static_zones=(ROCK, wall), keep=first)

    # Then it goes round the other way
    assert side(replanned) == -side(first)
