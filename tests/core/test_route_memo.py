"""The planner's memo of its last search (companion.core.route_memo): a replan on the
same grid, cost layers, start and goal reuses the route, and after any other
change the plan is the one a fresh planner makes."""

import numpy as np
import pytest

from companion.core import smoothing
from companion.core.config import StaticZone
from companion.core.errors import NoPath
from companion.core.planner import Planner
from companion.core.route_memo import LastRoute
from companion.core.search import astar
from tests.core.test_planner import ALT, EXACT, SPECIES, planner, vole


def same_plan(a, b) -> bool:
    return (np.array_equal(a.waypoints_ned, b.waypoints_ned) and np.array_equal(a.cells, b.cells)
            and np.array_equal(a.blocked, b.blocked)
            and (a.start_escaped, a.goal_substituted, a.goal_clipped, a.goal_unreachable, a.animal_approaching,
                 a.goal_ned, a.length_m, a.expanded, a.zones, a.discs)
            == (b.start_escaped, b.goal_substituted, b.goal_clipped, b.goal_unreachable, b.animal_approaching,
                b.goal_ned, b.length_m, b.expanded, b.zones, b.discs))


# (vehicle, goal, animals, static zones, now, hysteresis): one kind of change after another
WALL = StaticZone(north_min_m=-3.0, north_max_m=3.0, east_min_m=12.0, east_max_m=13.0)
STEPS = [
    ((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], (), 0.0, False),
    ((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], (), 0.1, False),        # nothing changed
    ((0, 0.2, ALT), (0, 40, ALT), [vole(0.5, 20)], (), 0.2, False),      # the vehicle, within its cell
    ((0.3, 0.2, ALT), (0, 40, ALT), [vole(0.5, 20)], (), 0.25, False),   # ... and the window grows
    ((0.3, 0.2, ALT), (0, 40, ALT), [vole(0.6, 20.1)], (), 0.3, False),  # the animal, within its cell
    ((0.3, 0.2, ALT), (0, 40, ALT), [vole(3.5, 21)], (), 0.4, False),    # the animal, to other cells
    ((2.0, 1.0, ALT), (0, 40, ALT), [vole(3.5, 21)], (), 0.5, False),    # the vehicle, to another cell
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(3.5, 21)], (), 0.6, False),    # the goal
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(3.5, 21)], (WALL,), 0.7, False),   # a static zone
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(3.5, 21)], (WALL,), 0.8, True),    # the hysteresis band
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(3.5, 21), vole(1, 3, key=2)], (), 0.9, False),  # start in a zone
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(3.5, 21), vole(1, 3, key=2)], (), 1.0, False),  # ... again
    ((2.0, 1.0, ALT), (5, 38, ALT), [vole(1, 3, key=2), vole(5, 37, key=3)], (), 1.1, False),  # goal too
    ((2.0, 1.0, ALT), (0, 40, ALT), [vole(0.2, 40, key=4)], (), 1.2, False),  # goal in a zone
    ((2.0, 1.0, ALT), (0, 40, ALT), [], (), 1.3, False),                  # no animals
    ((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], (), 1.4, False),         # back to the first
]


def test_every_plan_after_any_change_is_the_one_a_fresh_planner_makes():
    # Given a planner that keeps its last search, fed one kind of change after another
    kept = planner()

    # When it plans each step, and so does a planner that has never planned
    for vehicle, goal, animals, zones, now, hysteresis in STEPS:
        got = kept.plan(vehicle, goal, animals, zones, now=now, hysteresis=hysteresis)
        want = planner().plan(vehicle, goal, animals, zones, now=now, hysteresis=hysteresis)

        # Then the two plans are the same in every field
        assert same_plan(got, want), (vehicle, goal, animals, zones, now, hysteresis)


def test_a_replan_on_the_same_cells_reuses_the_route():
    # Given a plan past a vole
    p = planner()
    first = p.plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], now=0.0)

    # When the next one starts a little further on in the same cell
    second = p.plan((0, 0.2, ALT), (0, 40, ALT), [vole(0.5, 20)], now=0.1)

    # Then it follows the same cells without searching again, from where the vehicle is now
    assert second.cells is first.cells
    assert tuple(second.waypoints_ned[0]) == (0, 0.2, ALT)


def test_a_failed_search_leaves_the_last_route_as_it_was():
    # Given a planner that planned once, then found no path inside a closed box
    box = [StaticZone(north_min_m=n0, north_max_m=n1, east_min_m=e0, east_max_m=e1)
           for n0, n1, e0, e1 in ((-5, 5, 5, 6), (-5, 5, -6, -5), (5, 6, -6, 6), (-6, -5, -6, 6))]
    p = planner()
    first = p.plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], now=0.0)
    with pytest.raises(NoPath):
        p.plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], box, now=0.1)

    # When it plans the first plan again
    again = p.plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], now=0.2)

    # Then it is the first plan's route, as a fresh planner makes it
    assert again.cells is first.cells
    assert same_plan(again, planner().plan((0, 0, ALT), (0, 40, ALT), [vole(0.5, 20)], now=0.2))


def test_the_memo_answers_only_when_every_part_of_the_key_is_equal():
    # Given a route remembered on a grid, a cost layer, no escape layer, start, goal and mode
    blocked = np.zeros((6, 8), dtype=bool)
    blocked[1:5, 4] = True
    cost = np.zeros((6, 8), dtype=np.float32)
    cost[0, :] = 2.0
    searches = []

    def search(blocked, cost, escape_cost, start, goal, mode):
        searches.append(start)
        return astar(blocked, start, goal, mode=mode, cost=cost, guided=mode == "octile"), False

    memo = LastRoute()
    found = memo.route((blocked, cost, None, (2, 0), (2, 7), "octile"), search)
    corners = memo.corners()

    # Then equal copies of every part find it without a search, and the same corners
    assert memo.route((blocked.copy(), cost.copy(), None, (2, 0), (2, 7), "octile"), search) is found
    assert memo.corners() is corners and len(searches) == 1
    assert np.array_equal(corners, smoothing.prune(blocked, found[0].cells, cost))

    # And a change of any one part does not
    other_blocked = blocked.copy()
    other_blocked[0, 0] = True
    other_cost = cost.copy()
    other_cost[5, 5] = 0.5
    changed = [(other_blocked, cost, None, (2, 0), (2, 7), "octile"),
               (blocked, other_cost, None, (2, 0), (2, 7), "octile"),
               (blocked, None, None, (2, 0), (2, 7), "octile"),
               (blocked, cost.astype(np.float64), None, (2, 0), (2, 7), "octile"),
               (blocked, cost, cost, (2, 0), (2, 7), "octile"),
               (blocked, cost, None, (3, 0), (2, 7), "octile"),
               (blocked, cost, None, (2, 0), (3, 7), "octile"),
               (blocked, cost, None, (2, 0), (2, 7), "paper"),
               (blocked[:, :7], cost[:, :7], None, (2, 0), (2, 6), "octile")]
    for other in changed:
        assert not memo.same_key(other)


def test_a_search_that_raises_leaves_the_memo_as_it_was():
    # Given a memo holding a route
    blocked = np.zeros((3, 3), dtype=bool)
    key = (blocked, None, None, (0, 0), (2, 2), "octile")
    memo = LastRoute()
    found = memo.route(key, lambda *k: (astar(k[0], k[3], k[4]), False))

    # When a search on another key raises
    def no_path(*k):
        raise NoPath((0, 0), (2, 1))
    with pytest.raises(NoPath):
        memo.route((blocked, None, None, (0, 0), (2, 1), "octile"), no_path)

    # Then the memo still answers for the first key
    assert memo.same_key(key) and memo.route(key, no_path) is found


def test_a_new_planner_has_no_route_to_reuse():
    assert not Planner(EXACT, SPECIES)._last_route.same_key(
        (np.zeros((2, 2), dtype=bool), None, None, (0, 0), (1, 1), "octile"))
