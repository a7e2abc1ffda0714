"""The demo's report, summary table and map, from the SITL's ground-truth
report plus the companion's part (companion.reports.flight_monitor).

    report = build_report(sim_report, monitor.companion_part(), mode="udp", ...)
    print(summary_table(report))
    draw_map(report, "out/demo_map.png")      # companion.reports.demo_map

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
`incidents` (every failsafe, hold and stop: when, where and why, from the
autopilot's STATUSTEXT and the companion's safety reason;
companion.reports.incidents),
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

from companion.reports.incidents import incident_lines, incidents

log = logging.getLogger(__name__)

REQUIRED_KEYS = ("mission_complete", "disturbances", "protocol_events", "flight_time_s", "animals",
                 "planning_latency_ms", "setpoint_rate_hz", "safety_events")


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
    report["incidents"] = incidents((sim_report.get("events") or {}).get("failsafes", []),
                                    list(companion.get("events", ())))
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
    kinds = [i["kind"] for i in report.get("incidents") or []]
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
        f"  failsafes          {report.get('failsafes')}, holds {kinds.count('hold')}, stops {kinds.count('stop')}"
        + ("  (when, what, where, why:)" if kinds else ""),
        *incident_lines(report.get("incidents") or []),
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
