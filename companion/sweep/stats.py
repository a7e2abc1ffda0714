"""What a sweep's records say: Wilson 95 % intervals and one summary row per
(family, config), written as OUT/summary.md with charts of the rates (OUT/rates.png) and flight times (OUT/times.png),
the paper's Table 1 trend paired on seeds (companion.sweep.paired) and the
worst flight of each (family, config) with its map (companion.sweep.worst).

The Wilson score interval is used because sweeps are small and rates sit
near 0 or 1, where the normal approximation gives nonsense (0 of n: [0, 0]).
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from companion.reports.rates_chart import Panel, Rate, rates_chart
from companion.reports.times_chart import FlightTime, times_chart
from companion.sweep.paired import trend_markdown
from companion.sweep.worst import worst_markdown

Z_95 = 1.959963984540054
SUMMARY_FILE = "summary.md"
CHART_FILE = "rates.png"
TIMES_FILE = "times.png"


@dataclass(frozen=True)
class Interval:
    low: float
    high: float


def wilson(k: int, n: int, z: float = Z_95) -> Interval:
    """The Wilson score interval for k successes of n (n = 0: [0, 1])."""
    if n <= 0:
        return Interval(0.0, 1.0)
    if not 0 <= k <= n:
        raise ValueError(f"k={k} outside 0..{n}")
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if k == 0 else max(0.0, centre - half)      # exact ends: no rounding residue
    high = 1.0 if k == n else min(1.0, centre + half)
    return Interval(low, high)


@dataclass(frozen=True)
class Summary:
    family: str
    config: str
    flights: int
    completed: int
    completion: Interval
    disturbances_per_flight: float
    disturbed_flights: int
    disturbed: Interval
    protocol_events_per_flight_hour: float
    median_flight_time_s: float
    median_mission_time_s: float | None     # of the completed flights
    breaches_per_10_flight_hours: float = 0.0   # too_fast + descending outside keep-out emergencies
    keepout_emergencies: int = 0
    decision_changes_per_minute: float = 0.0
    time_vs_classic: float | None = None    # median over seeds both completed of ours / classic mission time


def summarize(records: Iterable[dict[str, Any]]) -> list[Summary]:
    """One Summary per (family, config), sorted."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        groups[(r["family"], r["config"])].append(r)
    rows = []
    for (family, config), rs in sorted(groups.items()):
        n = len(rs)
        completed = sum(1 for r in rs if r["completed"])
        disturbed = sum(1 for r in rs if r["disturbances"] > 0)
        hours = sum(r["flight_time_s"] for r in rs) / 3600.0
        events = sum(r["protocol_events"] for r in rs)
        breaches = sum(r.get("protocol_too_fast", 0) + r.get("protocol_descending", 0)
                       - r.get("protocol_emergency", 0) for r in rs)
        rows.append(Summary(
            breaches_per_10_flight_hours=10.0 * breaches / hours if hours > 0 else 0.0,
            keepout_emergencies=sum(r.get("keepout_emergencies", 0) for r in rs),
            decision_changes_per_minute=sum(r.get("decision_changes", 0) for r in rs) / (60.0 * hours)
            if hours > 0 else 0.0,
            time_vs_classic=_paired_time_ratio(rs, groups.get((family, "classic"), [])) if config != "classic"
            else None,
            family=family, config=config, flights=n, completed=completed, completion=wilson(completed, n),
            disturbances_per_flight=sum(r["disturbances"] for r in rs) / n,
            disturbed_flights=disturbed, disturbed=wilson(disturbed, n),
            protocol_events_per_flight_hour=events / hours if hours > 0 else 0.0,
            median_flight_time_s=statistics.median(r["flight_time_s"] for r in rs),
            median_mission_time_s=_median_or_none(r.get("mission_time_s") for r in rs if r["completed"])))
    return rows


def _paired_time_ratio(ours: list[dict[str, Any]], classic: list[dict[str, Any]]) -> float | None:
    """Median of mission-time ratios over the seeds both configs completed."""
    theirs = {r["seed"]: r.get("mission_time_s") for r in classic if r["completed"]}
    ratios = [r["mission_time_s"] / theirs[r["seed"]] for r in ours
              if r["completed"] and r.get("mission_time_s") and theirs.get(r["seed"])]
    return statistics.median(ratios) if ratios else None


def _median_or_none(values: Iterable[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return statistics.median(known) if known else None


def _opt(value: float | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def _pct(i: Interval) -> str:
    return f"{100 * i.low:.1f}–{100 * i.high:.1f} %"


def summary_markdown(rows: list[Summary]) -> str:
    lines = [
        "# Sweep summary", "",
        "Intervals are Wilson 95 %. Protocol events per hour of flight time (sim), every animal in a "
        "herd counted; breaches = too_fast + descending outside counted keep-out emergencies; "
        "time vs classic = median over seeds both completed of the ratio of times to complete.", "",
        "| family | config | flights | completed | completion 95 % | disturbances / flight "
        "| flights disturbed | disturbed 95 % | protocol events / flight-h | breaches / 10 flight-h "
        "| keep-out emergencies | decision changes / min | median time to complete (s) | time vs classic |",
        "|---|---|---:|---:|---|---:|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for s in rows:
        lines.append(
            f"| {s.family} | {s.config} | {s.flights} | {s.completed} | {_pct(s.completion)} "
            f"| {s.disturbances_per_flight:.3f} | {s.disturbed_flights} | {_pct(s.disturbed)} "
            f"| {s.protocol_events_per_flight_hour:.2f} | {s.breaches_per_10_flight_hours:.1f} "
            f"| {s.keepout_emergencies} | {s.decision_changes_per_minute:.2f} "
            f"| {_opt(s.median_mission_time_s, '.1f')} | {_opt(s.time_vs_classic, '.2f')} |")
    return "\n".join(lines) + "\n"


def write_summary(records: Iterable[dict[str, Any]], out_dir: str | Path) -> Path:
    """OUT/summary.md, and OUT/rates.png (completion and disturbed-flight
    rates with their intervals) and OUT/times.png (every flight's time to
    complete, per family and config) linked from it; then the paper's trend and
    the worst flights, their maps linked where OUT/worst/ has them."""
    records = list(records)
    rows = summarize(records)
    path = Path(out_dir) / SUMMARY_FILE
    chart = ""
    if rows:
        rates_chart([Panel("completion", [Rate(s.family, s.config, s.completed / s.flights, s.completion.low,
                                                s.completion.high) for s in rows]),
                     Panel("flights disturbing an animal",
                           [Rate(s.family, s.config, s.disturbed_flights / s.flights, s.disturbed.low,
                                 s.disturbed.high) for s in rows])],
                    Path(out_dir) / CHART_FILE, title=f"{sum(s.flights for s in rows)} flights")
        times_chart([FlightTime(r["family"], r["config"], r.get("mission_time_s") or r["flight_time_s"],
                                bool(r["completed"] and r.get("mission_time_s"))) for r in records],
                    Path(out_dir) / TIMES_FILE, title="time to complete the survey, every flight")
        chart = (f"\n![completion and disturbed-flight rates]({CHART_FILE})\n"
                 f"\n![flight-time distributions]({TIMES_FILE})\n")
    sections = [s for s in (trend_markdown(records), worst_markdown(records, out_dir)) if s]
    path.write_text("\n".join([summary_markdown(rows) + chart, *sections]))
    return path
