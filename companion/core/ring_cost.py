"""Speed is part of the plan: caution rings as regions of slow flight, in the search's cost.

    cost = ring_time_cost(grid, discs, zones, cruise_speed_m_s=5.0, speed_fraction=0.7)

Inside an animal's caution ring the drone flies at most `speed_fraction` ×
the species' approach speed (companion.core.guidance, research
§6(b)3); elsewhere at cruise. The search's cost layer
(companion.core.search: a move into cell c costs its length × (1 + cost[c]))
then measures time: a cell inside a ring costs cruise / ring speed times
its length, so the route trades a detour outside the ring against a slow
crossing explicitly — hugging a standing herd's keep-out at 1.4 m/s for
300 m loses to going round its ring at cruise. Every cost is >= 0, so the
octile heuristic stays admissible and the search optimal in time.

Each swept keep-out disc (companion.core.prediction) carries its ring: the
disc's radius with the keep-out replaced by the caution radius (the margin
and the sigmas as they are now stay: guidance's own ring is caution + margin
+ sigmas now, so the uncertainty a keep-out grows over the horizon, 20 m on
a standing animal by default, would only keep routes off a ring guidance
does not fly). The keep-out's stopping distance at cruise is swapped for the
ring's braking gap (`radius_change_m`, the planner's): guidance brakes for
where the path enters a ring, not for how near it passes
(companion.core.zone_limits), so a route round a ring may pass just
outside it at cruise. Overlapping rings take the slowest speed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from companion.core import inflation
from companion.core.grid import GridSpec
from companion.core.prediction import AnimalZone, Disc


def ring_time_cost(grid: GridSpec, discs: Sequence[Disc], zones: Sequence[AnimalZone], *,
                   cruise_speed_m_s: float, speed_fraction: float, pad_cells: float,
                   radius_change_m: float = 0.0) -> np.ndarray | None:
    """The cost layer of the rings slower than cruise (None: no ring is);
    `radius_change_m` is added to every ring's radius (module docstring)."""
    by_key = {z.key: z for z in zones}
    rings = []                                   # (extra cost, north, east, ring radius) per disc
    for d in discs:
        z = by_key.get(d.key)
        if z is None:
            continue
        speed = z.max_approach_speed_m_s * speed_fraction
        if 0 < speed < cruise_speed_m_s:
            ring_m = d.radius_m - d.grown_m - z.keepout_m + z.caution_m + radius_change_m
            rings.append((cruise_speed_m_s / speed - 1.0, d.north_m, d.east_m, ring_m))
    if not rings:
        return None
    table = np.array(rings, dtype=float)
    cost = np.zeros(grid.shape, dtype=np.float32)
    for value in sorted({r[0] for r in rings}):             # slowest last: it wins where rings overlap
        centers, radii = grid.disc_cells(table[table[:, 0] == value, 1:], pad_cells)
        inflation.paint(cost, centers, radii, value)
    return cost
