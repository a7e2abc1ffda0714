"""The `companion replay --png` map: the flown track, the overlay's animals
(named, with their species) and their alert radius (red when disturbed), the
closest approaches, an X where the drone entered a keep-out for each
disturbance and, when the core ran, the companion's setpoints along the
track; metre axes (the log's local NED), a scale bar and a north arrow."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from companion.core.grid import GridSpec
from companion.reports import render


def draw_replay(result, max_px: int = 800) -> render.Canvas:
    """North-up picture of a companion.replay.log_replay.ReplayResult: flown
    track, animals' tracks, alert circles, the companion's setpoints."""
    t = result.trajectory
    x = result.exposure
    north, east = [t.north_m], [t.east_m]
    rings = []
    if x is not None and x.animals:
        for i, a in enumerate(x.animals):
            n, e = x.animal_ned[:, i, 0], x.animal_ned[:, i, 1]
            north.append(n)
            east.append(e)
            rings.append((a, a.animal_at_closest_ned[0], a.animal_at_closest_ned[1]))
    n_all, e_all = np.concatenate(north), np.concatenate(east)
    pad = max([10.0] + [a.alert_radius_m * 1.1 for a, _, _ in rings])
    n_lo, n_hi = float(n_all.min()) - pad, float(n_all.max()) + pad
    e_lo, e_hi = float(e_all.min()) - pad, float(e_all.max()) + pad
    span = max(n_hi - n_lo, e_hi - e_lo)
    cell_px = 2
    cell_m = span / (max_px / cell_px)
    grid = GridSpec(n_lo, e_lo, cell_m, max(1, math.ceil((n_hi - n_lo) / cell_m)),
                    max(1, math.ceil((e_hi - e_lo) / cell_m)))
    disturbed = len(x.disturbed) if x is not None else 0
    title = f"{Path(t.file).name}: {t.source}"
    if x is not None:
        title += f"; {disturbed} of {len(x.animals)} animals disturbed"
    canvas = render.Canvas(grid, cell_px, title=title, grid_lines=False).axes()
    canvas.path_m(np.column_stack((t.north_m, t.east_m)), render.PATH, width=2, label="flown track")
    canvas.point_m(float(t.north_m[0]), float(t.east_m[0]), render.START, radius_px=5, label="start")
    canvas.point_m(float(t.north_m[-1]), float(t.east_m[-1]), render.GOAL, radius_px=5, label="end")
    if result.commands is not None:
        c = result.commands
        canvas.path_m(np.column_stack((c.north_m, c.east_m)), render.PATH_ALT, width=2,
                      label="companion setpoints")
    for i, (a, n, e) in enumerate(rings):
        track = x.animal_ned[:, i, :2]
        if np.ptp(track, axis=0).max() > 0.5:
            canvas.path_m(track, render.ANIMAL, width=1, label="animal track")
        color = render.CIRCLE if a.disturbed else (40, 150, 60)
        canvas.circle_m(n, e, a.alert_radius_m, color, width=2,
                        label="alert radius (disturbed)" if a.disturbed else "alert radius (not disturbed)")
        canvas.point_m(n, e, render.ANIMAL, radius_px=4, label="animal")
        dn, de, _dd = a.drone_at_closest_ned
        canvas.point_m(dn, de, render.WAYPOINT, radius_px=3, label="closest approach")
        for event in a.events:
            # the first step inside: the exposure's own sample of the drone
            k = min(int(np.searchsorted(x.time_s, event.start_s)), len(x.time_s) - 1)
            canvas.cross_m(float(x.drone_ned[k, 0]), float(x.drone_ned[k, 1]), render.DISTURBANCE,
                           label="disturbance: where the drone entered")
    canvas.scale_bar().north_arrow()
    for a, n, e in rings:
        canvas.label_m(n, e, f"{a.animal_id} ({a.species})")
    return canvas
