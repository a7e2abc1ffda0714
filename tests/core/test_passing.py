"""Passing behind walking animals (companion.core.passing): a walker's disc
blocks only a route that could be in it before the animal has left it, and
the planner crosses a herd's track behind the herd instead of going round
the whole sweep."""

import math
from dataclasses import replace

import numpy as np
import pytest

from companion.core.passing import LATE_FRACTION, LATE_S, reached_too_soon, route_behind, split
from companion.core.polyline import first_entry_m
from companion.core.prediction import Disc
from tests.core.test_planner import ALT, EXACT, planner, vole


def disc(north, east, radius=5.0, until=math.inf, key=1) -> Disc:
    return Disc(north, east, radius, 0.0, (0, key), until)


def test_first_entry_is_where_the_route_first_comes_within_each_circle():
    # Given a route east 40 m, then north 40 m
    route = np.array([[0.0, 0.0], [0.0, 40.0], [40.0, 40.0]])
    circles = np.array([[0.0, 20.0, 5.0],      # on the first leg
                        [20.0, 40.0, 5.0],     # on the second
                        [20.0, 20.0, 5.0],     # beside both
                        [0.0, 1.0, 3.0]])      # round the start

    # When the entries are measured
    entry = first_entry_m(route, circles)

    # Then each is the distance flown to the circle's edge, inf where the route never enters
    assert entry.tolist() == pytest.approx([15.0, 55.0, math.inf, 0.0])


def test_a_disc_is_reached_too_soon_unless_the_drone_gets_there_after_the_animal_has_left():
    # Given discs the route enters 20 m out, at 1 m/s: the drone is there at t = 20 s at the earliest
    route = np.array([[0.0, 0.0], [0.0, 50.0]])
    left_early = disc(0.0, 25.0, until=5.0)                   # left at 5 s: 5 + 25 % of 5 + 10 < 20
    left_late = disc(0.0, 25.0, until=12.0, key=2)             # 12 + 3 + 10 = 25 s of slack > 20
    stays = disc(0.0, 25.0, key=3)
    beside = disc(30.0, 25.0, until=100.0, key=4)              # never entered

    # When the route is checked against them
    soon = reached_too_soon(route, [left_early, left_late, stays, beside], now=0.0, cruise_speed_m_s=1.0, pad_m=0.0)

    # Then only the discs the animal may still be in when the drone comes are returned
    assert soon == (left_late, stays)
    assert 5.0 + LATE_FRACTION * 5.0 + LATE_S < 20.0 < 12.0 + LATE_FRACTION * 12.0 + LATE_S


def test_split_keeps_the_discs_an_animal_may_stay_in_always_blocking():
    standing, walking = disc(0, 0), disc(0, 5, until=3.0)
    assert split([standing, walking]) == ((standing,), (walking,))


def test_route_behind_blocks_what_was_reached_too_soon_and_falls_back_to_every_disc():
    # Given a search that records the discs it was asked to block, and a route that always enters them
    asked: list[tuple[Disc, ...]] = []
    route = np.array([[0.0, 0.0], [0.0, 50.0]])
    passable = tuple(disc(0.0, 10.0 + 5 * k, until=100.0, key=k) for k in range(8))

    def search(chosen):
        asked.append(chosen)
        return len(asked)

    # When routes are sought (each round blocks what the last one reached too soon)
    found, used = route_behind(search, lambda _: route, (), passable, now=0.0, cruise_speed_m_s=1.0, pad_m=0.0)

    # Then the first round blocks nothing, the second every disc the route crossed, and the answer came
    # from the second round, which crossed nothing left
    assert asked[0] == () and set(asked[1]) == set(passable)
    assert found == len(asked) and used == asked[-1]


def walker_across(east: float, north: float = -2.0) -> object:
    """A vole walking north at 1 m/s across the line north 0 at `east` (it is 2 m south of it now)."""
    return vole(north, east, vn=1.0)


def drone_keeps_the_keep_out(plan, animal, speed_m_s: float, until_s: float) -> bool:
    """At every time, at this speed along the plan, the drone keeps 5 m from the animal's position then."""
    pts = plan.waypoints_ned[:, :2]
    cum = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))
    for t in np.arange(0.0, until_s, 0.25):
        s = min(speed_m_s * t, cum[-1])
        k = min(int(np.searchsorted(cum, s, side="right")) - 1, len(pts) - 2)
        frac = (s - cum[k]) / max(cum[k + 1] - cum[k], 1e-9)
        here = pts[k] + frac * (pts[k + 1] - pts[k])
        there = (animal.north_m + animal.v_north_m_s * t, animal.east_m + animal.v_east_m_s * t)
        if math.hypot(here[0] - there[0], here[1] - there[1]) < 5.0:
            return False
    return True


def test_a_walker_that_crosses_the_line_long_before_the_drone_gets_there_is_passed_behind():
    # Given a vole crossing the survey line 30 m ahead of a 1 m/s drone, swept for 20 s north of it:
    #
    #      S . . . . . . . . . . . . . . ^ . . . . . . . G      north 0
    #                                    |  (walking north at 1 m/s, 2 m south of the line)
    walker = walker_across(30.0)
    wide = replace(EXACT, window_margin_m=30.0, horizon_s=5.0, pass_behind=True)

    # When the line is planned with passing behind, and with the whole sweep blocking (as shipped)
    behind = planner(wide).plan((0, 0, ALT), (0, 45, ALT), [walker], now=0.0)
    round_it = planner(replace(wide, pass_behind=False)).plan((0, 0, ALT), (0, 45, ALT), [walker], now=0.0)

    # Then the drone flies the line straight behind the vole, where the sweep alone sent it round
    assert len(behind.waypoints_ned) == 2 and behind.length_m == pytest.approx(45.0)
    assert round_it.length_m > behind.length_m + 1.0
    # And however much slower than cruise it flies, it keeps the keep-out from where the vole really is
    for speed in (1.0, 0.5, 0.25):
        assert drone_keeps_the_keep_out(behind, walker, speed, until_s=200.0)


def test_a_walker_the_drone_would_meet_on_the_line_is_not_passed_in_front_of():
    # Given the same vole crossing only 12 m ahead: the drone at 1 m/s would be at its track while it is there
    walker = walker_across(12.0)
    wide = replace(EXACT, window_margin_m=30.0, horizon_s=5.0, pass_behind=True)

    # When the line is planned with passing behind
    plan = planner(wide).plan((0, 0, ALT), (0, 45, ALT), [walker], now=0.0)

    # Then the plan does not race it along the line: at cruise it keeps the keep-out from the vole all along
    assert plan.length_m > 45.0 + 1.0
    assert drone_keeps_the_keep_out(plan, walker, 1.0, until_s=100.0)
