"""The JSON report of `companion replay` (what --json prints and --report
writes): the log, the trajectory, the core replay, the overlay's animals and
the companion's commands, all plain JSON-able values."""

from __future__ import annotations

from typing import Any

import numpy as np

from companion.replay.log_replay import ReplayResult


def _stats_dict(stats) -> dict:
    return {"format": stats.format, "packets": stats.packets, "corrupt_chunks": stats.corrupt_chunks,
            "corrupt_bytes": stats.corrupt_bytes, "unknown_packets": stats.unknown_packets,
            "truncated": stats.truncated, "log_start_s": stats.log_start_s,
            "log_duration_s": stats.log_duration_s, "components": list(stats.components),
            "message_counts": dict(sorted(stats.message_counts.items()))}


def to_report(result: ReplayResult) -> dict:
    """The JSON report (also what --json prints)."""
    t = result.trajectory
    e = t.extent()
    report: dict[str, Any] = {
        "log": t.file, "vehicle": t.vehicle, "mav_type": t.mav_type, "is_multicopter": t.is_multicopter,
        "warnings": list(t.warnings), "stats": _stats_dict(t.stats),
        "trajectory": {
            "source": t.source, "samples": len(t), "start_s": float(t.time_s[0]), "end_s": float(t.time_s[-1]),
            "duration_s": t.duration_s, "path_length_m": t.path_length_m(),
            "extent_m": {"north": [e.north_min_m, e.north_max_m], "east": [e.east_min_m, e.east_max_m],
                         "down": [e.down_min_m, e.down_max_m]},
            "origin": None if t.origin is None else
            {"lat_deg": t.origin.lat_deg, "lon_deg": t.origin.lon_deg, "alt_m": t.origin.alt_m}},
        "core_replay": None if result.core is None else {
            "recorded_setpoints": result.core.recorded_setpoints,
            "regenerated_setpoints": result.core.regenerated_setpoints,
            "identical": result.core.identical, "differences": list(result.core.differences),
            "details": dict(result.core.details)},
        "note": result.core_note or None,
        "core_error": result.core_error or None,
        "overlay": None, "animals": [], "disturbed": None, "commands": None,
        "timing_s": result.timing_s,
    }
    if result.exposure is not None:
        x = result.exposure
        report["overlay"] = {"file": result.overlay.file, "name": result.overlay.name,
                             "seed": result.overlay.seed, "dt_s": x.dt_s, "steps": int(x.time_s.size)}
        report["animals"] = [{
            "id": a.animal_id, "species": a.species, "profile": a.profile,
            "alert_radius_m": a.alert_radius_m, "min_altitude_m": a.min_altitude_m,
            "min_distance_3d_m": a.min_distance_3d_m, "min_horizontal_m": a.min_horizontal_m,
            "margin_m": a.margin_m, "time_of_closest_s": a.time_of_closest_s,
            "drone_at_closest_ned": list(a.drone_at_closest_ned),
            "animal_at_closest_ned": list(a.animal_at_closest_ned),
            "height_above_at_closest_m": a.height_above_at_closest_m,
            "disturbed": a.disturbed, "time_inside_s": a.time_inside_s,
            "events": [{"start_s": ev.start_s, "end_s": ev.end_s, "steps": ev.steps,
                        "min_distance_3d_m": ev.min_distance_3d_m, "min_horizontal_m": ev.min_horizontal_m}
                       for ev in a.events]} for a in x.animals]
        report["disturbed"] = bool(x.disturbed)
    if result.commands is not None:
        c = result.commands
        report["commands"] = {
            "samples": int(len(c.time_s)), "note": c.note,
            "time_s": np.asarray(c.time_s, dtype=float).tolist(),
            "ned_m": np.column_stack((c.north_m, c.east_m, c.down_m)).astype(float).tolist()}
        ours = result.commands_exposure
        if ours is not None:
            for entry, a in zip(report["animals"], ours.animals):
                entry["companion"] = {"min_distance_3d_m": a.min_distance_3d_m,
                                      "min_horizontal_m": a.min_horizontal_m, "disturbed": a.disturbed,
                                      "time_inside_s": a.time_inside_s}
    return report
