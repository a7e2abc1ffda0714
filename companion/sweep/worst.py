"""The worst flight of each (family, config), where its map goes, and the
summary's section linking them.

    worst_flights(records)        # {(family, config): record}
    map_path(out_dir, record)     # OUT/worst/FAMILY-SEED-CONFIG.png

Worst is: disturbed (the most disturbances), else not completed, else the
slowest to complete; the lower seed wins a tie. A record holds no track, so
the map comes from flying the flight again (companion.sweep.engine): the
draw is seeded and the lockstep flight deterministic, so it is the same
flight.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

WORST_DIR = "worst"


def badness(record: dict[str, Any]) -> tuple[int, bool, float, int]:
    """Larger is worse: disturbances, then not completed, then time, then the lower seed."""
    time_s = record.get("mission_time_s") or record["flight_time_s"]
    return (record["disturbances"], not record["completed"], float(time_s), -int(record["seed"]))


def worst_flights(records: Iterable[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    """The worst record of each (family, config), sorted by key."""
    worst: dict[tuple[str, str], dict[str, Any]] = {}
    for r in records:
        key = (r["family"], r["config"])
        if key not in worst or badness(r) > badness(worst[key]):
            worst[key] = r
    return dict(sorted(worst.items()))


def why_worst(record: dict[str, Any]) -> str:
    if record["disturbances"]:
        return f"{record['disturbances']} disturbance(s)"
    if not record["completed"]:
        return "not completed"
    return f"slowest: {record['mission_time_s']:.0f} s to complete"


def map_name(record: dict[str, Any]) -> str:
    return f"{record['family']}-{record['seed']}-{record['config']}.png"


def map_path(out_dir: str | Path, record: dict[str, Any]) -> Path:
    return Path(out_dir) / WORST_DIR / map_name(record)


def worst_markdown(records: Iterable[dict[str, Any]], out_dir: str | Path) -> str:
    """The summary's section: one row per (family, config), its map linked when drawn."""
    worst = worst_flights(records)
    if not worst:
        return ""
    lines = ["## Worst flights", "",
             "Per family and config: disturbed (most disturbances), else not completed, else slowest.", "",
             "| family | config | seed | why | min margin (m) | map |", "|---|---|---:|---|---:|---|"]
    for (family, config), r in worst.items():
        drawn = map_path(out_dir, r).exists()
        link = f"[{map_name(r)}]({WORST_DIR}/{map_name(r)})" if drawn else "not drawn"
        margin = "-" if r.get("min_margin_m") is None else f"{r['min_margin_m']:.1f}"
        lines.append(f"| {family} | {config} | {r['seed']} | {why_worst(r)} | {margin} | {link} |")
    return "\n".join(lines) + "\n"
