"""The demo's map: a north-up picture of one demo report
(companion.reports.demo_report), read at a glance.

    draw_map(report, "out/demo_map.png")

What it draws, each with a legend entry:

* every animal the flight came near (inside its caution ring) or the
  companion tracked, from the judge's ground truth: a dot where the animal
  was at the drone's closest horizontal approach, its name and species
  beside it, its keep-out ring (the judge's horizontal radius) and its
  paler caution ring there, each ring once;
* the tracks the companion received (one line per track id, in the
  species' colour: a re-acquired animal has several), sampled plans, the
  flown trajectory (ground truth when the SITL gave one), waypoints, take-off;
* an X where the drone entered a keep-out each time the judge counted a
  disturbance, with its sim time;

and metre axes (local NED about the EKF origin), a scale bar and a north arrow.
`map_marks` gives the animals and disturbances as plain data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from companion.core.grid import GridSpec
from companion.reports import render

MAP_MAX_PX = 900
MAP_PAD_M = 40.0
MAP_FONT_PX = 14
CAUTION_LEGEND: tuple[int, int, int] = (190, 190, 190)
TRACK_LEGEND: tuple[int, int, int] = (110, 110, 110)
ANIMAL_DOT: tuple[int, int, int] = (40, 40, 40)
SPECIES_COLORS = [(200, 60, 40), (140, 80, 20), (120, 40, 160), (20, 130, 130), (200, 120, 0)]
DISTURBANCE_LABEL = "disturbance (judge): where the drone entered"


@dataclass(frozen=True)
class AnimalMark:
    animal_id: str
    species: str
    north_m: float            # where it was at the drone's closest horizontal approach
    east_m: float
    keepout_m: float
    caution_m: float


@dataclass(frozen=True)
class DisturbanceMark:
    animal_id: str
    t_s: float
    north_m: float            # where the drone entered the keep-out
    east_m: float


@dataclass(frozen=True)
class MapMarks:
    animals: tuple[AnimalMark, ...]
    disturbances: tuple[DisturbanceMark, ...]


def map_marks(report: dict) -> MapMarks:
    """The animals worth a ring (one each) and the judge's disturbances.
    An animal is worth it when the drone came inside its caution ring or the
    companion tracked its species; one the judge never placed is left out."""
    tracked = {t["species"] for t in ((report.get("companion") or {}).get("map") or {}).get("tracks", {}).values()}
    animals = []
    for a in report.get("animals") or []:
        at = a.get("animal_at_min_horizontal_ned")
        caution = a.get("caution_radius_m") or 2 * a["alert_radius_m"]
        near = a.get("min_horizontal_m") is not None and a["min_horizontal_m"] < caution
        if at is not None and (near or a["species"] in tracked):
            animals.append(AnimalMark(a["id"], a["species"], at[0], at[1], a["alert_radius_m"], caution))
    disturbances = tuple(DisturbanceMark(e["animal_id"], e["t_s"], e["drone_ned"][0], e["drone_ned"][1])
                         for e in (report.get("events") or {}).get("disturbances", ()) if e.get("drone_ned"))
    return MapMarks(tuple(animals), disturbances)


def map_canvas(report: dict, max_px: int = MAP_MAX_PX) -> render.Canvas:
    """The map as a Canvas (draw_map saves it)."""
    comp = report.get("companion") or {}
    m = comp.get("map") or {}
    truth = [[p[1], p[2]] for p in ((report.get("path") or {}).get("track") or [])]
    flown = truth or [[p[1], p[2]] for p in m.get("vehicle", [])]
    tracks = m.get("tracks", {})
    plans = m.get("plans", [])
    waypoints = [[w[0], w[1]] for w in m.get("waypoints", [])]
    marks = map_marks(report)
    canvas = render.Canvas(_grid(report, marks, flown, waypoints, max_px), cell_px=1, title=_title(report),
                           font_px=MAP_FONT_PX).axes()
    colors: dict[str, tuple[int, int, int]] = {}
    for name in [a.species for a in marks.animals] + [t["species"] for t in tracks.values()]:
        colors.setdefault(name, SPECIES_COLORS[len(colors) % len(SPECIES_COLORS)])
    for a in marks.animals:
        canvas.circle_m(a.north_m, a.east_m, a.caution_m, _light(colors[a.species]), width=1)
        canvas.circle_m(a.north_m, a.east_m, a.keepout_m, colors[a.species], width=2,
                        label=f"{a.species}: keep-out (judge)")
    if marks.animals:
        canvas.legend("caution ring (paler)", CAUTION_LEGEND, "ring")
    for k, plan in enumerate(plans):
        if len(plan) >= 2:
            canvas.path_m(plan, (150, 170, 230), width=1, label="planned paths" if k == 0 else None)
    for t in tracks.values():
        pts = [[p[1], p[2]] for p in t["points"]]
        if len(pts) >= 2:
            canvas.path_m(pts, colors[t["species"]], width=1)
        elif pts:
            canvas.point_m(pts[0][0], pts[0][1], colors[t["species"]], radius_px=2)
    if tracks:
        canvas.legend("tracks the companion received (species colour)", TRACK_LEGEND, "line")
    if len(flown) >= 2:
        canvas.path_m(flown, render.PATH, width=3, label="flown")
    for k, (n, e) in enumerate(waypoints):
        canvas.point_m(n, e, render.GOAL, radius_px=6, label="waypoints" if k == 0 else None)
    if flown:
        canvas.point_m(flown[0][0], flown[0][1], render.START, radius_px=6, label="take-off")
    for a in marks.animals:
        canvas.point_m(a.north_m, a.east_m, ANIMAL_DOT, radius_px=4, label="animal at closest approach")
    for d in marks.disturbances:
        canvas.cross_m(d.north_m, d.east_m, render.DISTURBANCE, label=DISTURBANCE_LABEL)
    canvas.scale_bar().north_arrow()      # in the emptiest corners of what is drawn so far
    for a in marks.animals:
        canvas.label_m(a.north_m, a.east_m, f"{a.animal_id} ({a.species})")
    for d in marks.disturbances:
        canvas.label_m(d.north_m, d.east_m, f"{d.animal_id} {d.t_s:.0f} s", render.DISTURBANCE)
    return canvas


def draw_map(report: dict, path: str | Path, max_px: int = MAP_MAX_PX) -> Path:
    """Write the map PNG of a demo report."""
    return map_canvas(report, max_px).save(path)


def _grid(report: dict, marks: MapMarks, flown: list, waypoints: list, max_px: int) -> GridSpec:
    """The map's extent: the flight, the companion's plans and tracks, and
    every marked animal's keep-out ring, with a margin; square pixels."""
    m = (report.get("companion") or {}).get("map") or {}
    points = list(flown) + waypoints + [q for plan in m.get("plans", []) for q in plan]
    for t in m.get("tracks", {}).values():
        points += [[p[1], p[2]] for p in t["points"]]
    for a in marks.animals:
        points += [[a.north_m - a.keepout_m, a.east_m - a.keepout_m], [a.north_m + a.keepout_m, a.east_m + a.keepout_m]]
    if not points:
        points = [[0.0, 0.0]]
    n_lo = min(p[0] for p in points) - MAP_PAD_M
    n_hi = max(p[0] for p in points) + MAP_PAD_M
    e_lo = min(p[1] for p in points) - MAP_PAD_M
    e_hi = max(p[1] for p in points) + MAP_PAD_M
    cell = max(n_hi - n_lo, e_hi - e_lo) / max_px
    return GridSpec(n_lo, e_lo, cell, max(1, math.ceil((n_hi - n_lo) / cell)), max(1, math.ceil((e_hi - e_lo) / cell)))


def _title(report: dict) -> str:
    demo = report.get("demo") or {}
    return (f"{report.get('scenario', '')} ({report.get('flavor', '')}"
            f"{', classic A*' if demo.get('classic') else ''}"
            f"{', config ' + demo['sweep_config'] if demo.get('sweep_config') else ''}): disturbances {report.get('disturbances')}, "
            f"mission {'complete' if report.get('mission_complete') else 'incomplete'}")


def _light(color: tuple[int, int, int]) -> tuple[int, int, int]:
    return (int(color[0] + (255 - color[0]) * 0.6), int(color[1] + (255 - color[1]) * 0.6),
            int(color[2] + (255 - color[2]) * 0.6))
