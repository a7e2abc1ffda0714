"""The demo's report, summary table and map, from the SITL's ground-truth
report plus the companion's part (companion.reports.flight_monitor).

    report = build_report(sim_report, monitor.companion_part(), mode="udp", ...)
    print(summary_table(report))
    draw_map(report, "out/demo_map.png")

Top-level keys (the SITL's report keys stay as they are): `mission_complete`
(bool), `interrupted` (bool: Ctrl-C ended the flight early; report, map and
tlog then hold the flight up to that moment), `disturbances` and `protocol_events` (counts, ground truth),
`flight_time_s`, `animals` (per animal: minimum horizontal and 3-D distance
vs its keep-out, ground truth; the summary table leads with the horizontal
one, which the judge decides on), `planning_latency_ms` (p50 / p99 / max / count of the
companion's replans, wall clock), `setpoint_rate_hz` (achieved during the
mission), `safety_events` (the companion's safety decisions as announced),
`realtime` (UDP: the pace the SITL achieved vs asked, and its waits for the
companion: sim.server),
and `companion` (everything else the companion knows, including the map
data: its own position track, the animal tracks it received, sampled plans).

The demo's tlog replays only with the config it was flown with (the
scenario's mission replaces the config's; --classic sets n = 0), so the demo
writes that config beside the tlog (`write_flown_config`) and prints the
`companion replay` command that checks it (`replay_command`).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import shlex
from pathlib import Path
from typing import Any

import yaml

from companion.core.grid import GridSpec
from companion.reports import render

log = logging.getLogger(__name__)

REQUIRED_KEYS = ("mission_complete", "disturbances", "protocol_events", "flight_time_s", "animals",
                 "planning_latency_ms", "setpoint_rate_hz", "safety_events")
MAP_MAX_PX = 900
MAP_PAD_M = 40.0
MAP_FONT_PX = 14
CAUTION_LEGEND: tuple[int, int, int] = (190, 190, 190)
SPECIES_COLORS = [(200, 60, 40), (140, 80, 20), (120, 40, 160), (20, 130, 130), (200, 120, 0)]


def build_report(sim_report: dict, companion: dict, *, interrupted: bool | None = None, **extra: Any) -> dict:
    """The SITL's report with the companion's part merged in; `extra` (mode,
    scenario file, speed, ...) goes under `demo`. `interrupted` (Ctrl-C
    ended the flight early; default: what the SITL's report says)."""
    report = dict(sim_report)
    report.pop("companion", None)
    report["mission_complete"] = bool(companion.get("mission_complete"))
    report["interrupted"] = bool(sim_report.get("interrupted") if interrupted is None else interrupted)
    report["planning_latency_ms"] = companion.get("planning_latency_ms")
    report["setpoint_rate_hz"] = companion.get("setpoint_rate_hz")
    report["safety_events"] = list(companion.get("safety_events", ()))
    report["companion"] = companion
    report["demo"] = dict(extra)
    for key in ("disturbances", "protocol_events", "flight_time_s", "animals"):
        report.setdefault(key, None)
    return report


def write_report(report: dict, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1, allow_nan=False, default=str) + "\n", encoding="utf-8")
    return path


def summary_table(report: dict) -> str:
    """A short human summary: outcome, then one row per animal."""
    comp = report.get("companion") or {}
    lat = report.get("planning_latency_ms") or {}
    demo = report.get("demo") or {}
    mode = demo.get("mode", "")
    classic = " (classic A*, n = 0)" if demo.get("classic") else ""
    lines = [
        f"demo {report.get('scenario', '')} / {report.get('flavor', '')} / {mode}{classic}",
        *(["  INTERRUPTED        Ctrl-C ended the flight early: this is the partial flight"]
          if report.get("interrupted") else []),
        f"  mission complete   {'yes' if report.get('mission_complete') else 'NO'}"
        f"  ({comp.get('waypoints_reached', 0)}/{comp.get('waypoints_total', 0)} waypoints,"
        f" phase {comp.get('phase', '?')})",
        f"  disturbances       {report.get('disturbances')}",
        f"  protocol events    {report.get('protocol_events')}",
        f"  flight time        {_fmt(report.get('flight_time_s'), '.1f')} s",
        f"  planning latency   p50 {_fmt(lat.get('p50'), '.2f')} ms, p99 {_fmt(lat.get('p99'), '.2f')} ms"
        f" over {lat.get('count', 0)} plans",
        f"  setpoint rate      {_fmt(report.get('setpoint_rate_hz'), '.1f')} Hz",
        *_pace(report.get("realtime")),
        f"  safety events      {len(report.get('safety_events') or [])}"
        + _reasons(report.get("safety_events") or []),
        f"  failsafes          {report.get('failsafes')}",
    ]
    animals = report.get("animals") or []
    if animals:
        lines.append("")
        lines.append(f"  {'animal':<14} {'species':<18} {'horizontal m':>12} {'keep-out m':>10} {'margin m':>9}"
                     f" {'3-D m':>7}  disturbed")
        for a in animals:
            lines.append(f"  {str(a.get('id')):<14} {str(a.get('species')):<18} "
                         f"{_fmt(a.get('min_horizontal_m'), '12.1f')} {_fmt(a.get('alert_radius_m'), '10.1f')} "
                         f"{_fmt(_horizontal_margin_m(a), '9.1f')} {_fmt(a.get('min_distance_m'), '7.1f')}"
                         f"  {a.get('disturbances', 0)}")
    return "\n".join(lines)


def _pace(realtime: dict | None) -> list[str]:
    """The UDP demo's pace: what the SITL achieved, and how often it waited
    for the companion (sim.server's pacing)."""
    if not realtime:
        return []
    waits = realtime.get("waits_for_companion", 0)
    return [f"  pace               {_fmt(realtime.get('speed_achieved_x'), '.1f')}x real time"
            f" (asked {_fmt(realtime.get('speed_asked_x'), 'g')}x); the SITL waited for the companion"
            f" {waits} time{'s' if waits != 1 else ''}, {_fmt(realtime.get('waited_wall_s'), '.1f')} s"]


def flown_config_path(tlog: str | Path) -> Path:
    """Where the config of a recorded demo flight goes: out/demo.tlog ->
    out/demo.config.yaml."""
    tlog = Path(tlog)
    return tlog.with_name(tlog.stem + ".config.yaml")


def config_mapping(config) -> dict:
    """A CompanionConfig as the plain mapping companion.configfiles.loader.load_config
    reads back to an equal config (None fields whose default is None are
    left out, so waypoints read as in a hand-written file)."""
    return _plain(config)


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value):
        out = {}
        for f in dataclasses.fields(value):
            v = getattr(value, f.name)
            if v is None and f.default is None:
                continue
            out[f.name] = _plain(v)
        return out
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def write_flown_config(config, path: str | Path, *, tlog: str | Path, scenario: str | Path) -> Path:
    """Write the config a demo flight was flown with, for `companion replay`.
    Its paths are the absolute ones companion.configfiles.loader resolved, so
    the file reads back the same from any folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = (f"# The companion config flown by the demo recorded in {tlog}\n"
              f"# (scenario {scenario}: its mission replaced the base config's). Replay it with\n"
              f"#   {replay_command(tlog, path)}\n")
    path.write_text(header + yaml.safe_dump(config_mapping(config), sort_keys=False), encoding="utf-8")
    return path


def demo_exit_code(report: dict, *, classic: bool) -> int:
    """0 when the mission completed without disturbing an animal; 1 when it
    did not complete, or (unless `classic`: the n = 0 baseline is expected to
    disturb) any animal was disturbed."""
    if not report["mission_complete"]:
        return 1
    return 1 if report["disturbances"] and not classic else 0


def replay_command(tlog: str | Path, config: str | Path) -> str:
    """The command that re-runs a recorded flight and checks every setpoint
    (paths under the working directory shown relative to it)."""
    return f"companion replay {shlex.quote(_shown(tlog))} --config {shlex.quote(_shown(config))}"


def _shown(path: str | Path) -> str:
    path = Path(path)
    if path.is_absolute():
        try:
            return str(path.relative_to(Path.cwd()))
        except ValueError:
            pass
    return str(path)


def _reasons(events: list[dict]) -> str:
    counts: dict[str, int] = {}
    for e in events:
        counts[e.get("reason", "?")] = counts.get(e.get("reason", "?"), 0) + 1
    return ("  (" + ", ".join(f"{k} x{v}" for k, v in sorted(counts.items())) + ")") if counts else ""


def _horizontal_margin_m(animal: dict) -> float | None:
    """Closest horizontal distance minus the keep-out: the judge's test
    (sim.judge: a disturbance is inside the horizontal alert radius, below
    the species' minimum altitude), so a negative margin with 0 disturbed
    means an allowed overflight, never a slant distance that looked safe."""
    h, radius = animal.get("min_horizontal_m"), animal.get("alert_radius_m")
    return None if h is None or radius is None else h - radius


def _fmt(value, spec: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def draw_map(report: dict, path: str | Path, max_px: int = MAP_MAX_PX) -> Path:
    """North-up map: the flown trajectory (ground truth when the SITL gave
    one), the animal tracks the companion received, keep-out circles at each
    track's position of closest approach (and its 2x caution ring), sampled
    planned paths and the survey waypoints; metre axes (local NED about the
    EKF origin), a scale bar and a north arrow."""
    comp = report.get("companion") or {}
    m = comp.get("map") or {}
    truth = [[p[1], p[2]] for p in ((report.get("path") or {}).get("track") or [])]
    flown = truth or [[p[1], p[2]] for p in m.get("vehicle", [])]
    tracks = m.get("tracks", {})
    plans = m.get("plans", [])
    waypoints = [[w[0], w[1]] for w in m.get("waypoints", [])]
    points = list(flown) + waypoints + [q for plan in plans for q in plan]
    for t in tracks.values():
        points += [[p[1], p[2]] for p in t["points"]]
        if t.get("at_closest_ne"):
            n, e = t["at_closest_ne"]
            r = t["alert_radius_m"]
            points += [[n - r, e - r], [n + r, e + r]]
    if not points:
        points = [[0.0, 0.0]]
    n_lo = min(p[0] for p in points) - MAP_PAD_M
    n_hi = max(p[0] for p in points) + MAP_PAD_M
    e_lo = min(p[1] for p in points) - MAP_PAD_M
    e_hi = max(p[1] for p in points) + MAP_PAD_M
    cell = max(n_hi - n_lo, e_hi - e_lo) / max_px
    grid = GridSpec(n_lo, e_lo, cell, max(1, math.ceil((n_hi - n_lo) / cell)),
                    max(1, math.ceil((e_hi - e_lo) / cell)))
    demo = report.get("demo") or {}
    title = (f"{report.get('scenario', '')} ({report.get('flavor', '')}"
             f"{', classic A*' if demo.get('classic') else ''}): disturbances {report.get('disturbances')}, "
             f"mission {'complete' if report.get('mission_complete') else 'incomplete'}")
    canvas = render.Canvas(grid, cell_px=1, title=title, font_px=MAP_FONT_PX).axes()
    species_color: dict[str, tuple[int, int, int]] = {}
    for t in tracks.values():
        color = species_color.setdefault(t["species"], SPECIES_COLORS[len(species_color) % len(SPECIES_COLORS)])
        if t.get("at_closest_ne"):
            n, e = t["at_closest_ne"]
            canvas.circle_m(n, e, 2 * t["alert_radius_m"], _light(color), width=1)
            canvas.circle_m(n, e, t["alert_radius_m"], color, width=2)
    for k, plan in enumerate(plans):
        if len(plan) >= 2:
            canvas.path_m(plan, (150, 170, 230), width=1, label="planned paths" if k == 0 else None)
    for t in tracks.values():
        color = species_color[t["species"]]
        pts = [[p[1], p[2]] for p in t["points"]]
        if len(pts) >= 2:
            canvas.path_m(pts, color, width=2)
        elif pts:
            canvas.point_m(pts[0][0], pts[0][1], color, radius_px=3)
    for name, color in species_color.items():
        canvas.legend(f"{name}: track, keep-out", color, "line")
    if species_color:
        canvas.legend("caution ring (2x keep-out, paler)", CAUTION_LEGEND, "line")
    if len(flown) >= 2:
        canvas.path_m(flown, render.PATH, width=3, label="flown")
    for k, (n, e) in enumerate(waypoints):
        canvas.point_m(n, e, render.GOAL, radius_px=6, label="waypoints" if k == 0 else None)
    if flown:
        canvas.point_m(flown[0][0], flown[0][1], render.START, radius_px=6, label="take-off")
    canvas.scale_bar().north_arrow()      # drawn last, in the emptiest corners
    return canvas.save(path)


def _light(color: tuple[int, int, int]) -> tuple[int, int, int]:
    return tuple(int(c + (255 - c) * 0.6) for c in color)
