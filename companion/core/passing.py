"""Passing behind walking animals: which of a walker's discs a route must avoid.

    always, passable = split(discs)
    found, used = route_behind(search, route_ne, always, passable, now=now, cruise_speed_m_s=5.0, pad_m=4.4)

A walking animal is swept for minutes (companion.core.prediction): a herd
crossing the survey line ahead blocks a band across it, and a drone that
keeps out of the whole band detours round its end or waits for it, although
it could cross where the herd will already have been. So a walker's disc
blocks only a route that could be inside it while the animal may still be
there:

* the drone is there no earlier than its distance along the route at
  cruise speed (guidance never flies faster), a hard lower bound;
* the animal has left disc k by its interval's end (Disc.until_s), with
  slack for an animal slower than predicted (LATE_FRACTION of the time
  ahead, plus LATE_S);
* a route reaching a disc before the animal has left it is not trusted to
  pass in front (the drone may be slowed, or wait there): that disc blocks.

Discs an animal may stay in (until_s = inf: standing animals, the end of a
sweep, roamed areas) always block. Each round blocks the discs the last
route reached too soon and searches again; after MAX_ROUNDS every disc
blocks (the plain sweep). So no route crosses a disc before the animal has
left it, whichever round found it; replanning at replan_hz keeps the
predictions fresh, and guidance still brakes for every zone as it is now.
Off as shipped (planner.pass_behind): README, "Passing behind walkers".
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

from companion.core.polyline import first_entry_m
from companion.core.prediction import Disc

MAX_ROUNDS = 4
LATE_FRACTION = 0.25       # an animal 20 % slower than its track says is still covered
LATE_S = 10.0

Found = TypeVar("Found")


def split(discs: Sequence[Disc]) -> tuple[tuple[Disc, ...], tuple[Disc, ...]]:
    """(discs that always block: the animal may stay in them; the discs a
    route may pass behind: the animal walks out of them by until_s)."""
    return tuple(d for d in discs if math.isinf(d.until_s)), tuple(d for d in discs if not math.isinf(d.until_s))


def reached_too_soon(route_ne: np.ndarray, discs: Sequence[Disc], *, now: float, cruise_speed_m_s: float,
                     pad_m: float) -> tuple[Disc, ...]:
    """The discs (radius + `pad_m`, as the grid stamps them) that the route
    (K×2 north, east; row 0 the vehicle) enters before the animal has left
    them, at cruise speed from `now` (module docstring)."""
    if not discs:
        return ()
    entry = first_entry_m(route_ne, np.array([[d.north_m, d.east_m, d.radius_m + pad_m] for d in discs]))
    arrival = now + entry / cruise_speed_m_s
    return tuple(d for d, t in zip(discs, arrival.tolist())
                 if t <= d.until_s + LATE_FRACTION * (d.until_s - now) + LATE_S)


def route_behind(search: Callable[[tuple[Disc, ...]], Found], route_ne: Callable[[Found], np.ndarray],
                 always: tuple[Disc, ...], passable: tuple[Disc, ...], *, now: float, cruise_speed_m_s: float,
                 pad_m: float) -> tuple[Found, tuple[Disc, ...]]:
    """The first route (`search` over the blocking discs; `route_ne` its
    polyline) that reaches no later disc too soon, and the discs it was
    searched with; every disc after MAX_ROUNDS (module docstring)."""
    chosen, left = always, passable
    for _ in range(MAX_ROUNDS):
        found = search(chosen)
        soon = reached_too_soon(route_ne(found), left, now=now, cruise_speed_m_s=cruise_speed_m_s, pad_m=pad_m)
        if not soon:
            return found, chosen
        chosen = chosen + soon
        gone = {id(d) for d in soon}
        left = tuple(d for d in left if id(d) not in gone)
    everything = always + passable
    return search(everything), everything
