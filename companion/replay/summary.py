"""The plain-text summary `companion replay` prints: what the log is, the
flown trajectory, the core replay's verdict, and a table of the animals of
the overlay (minimum distance against alert radius, disturbances)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from companion.replay.log_replay import ReplayResult


def describe_log(path: Path, stats, vehicle: str, warnings: Sequence[str]) -> str:
    lines = [f"log: {path}",
             f"  format {stats.format}, {stats.packets} records, {len(stats.message_counts)} message types, "
             f"{stats.log_duration_s:.1f} s",
             f"  vehicle {vehicle}"]
    lines += [f"  warning: {w}" for w in warnings]     # corrupt chunks and truncation are among them
    return "\n".join(lines)


def describe(result: ReplayResult) -> str:
    t = result.trajectory
    e = t.extent()
    lines = [describe_log(Path(t.file), t.stats, t.vehicle + {True: " (multicopter)", False: " (NOT a multicopter)",
                                                              None: ""}[t.is_multicopter], t.warnings)]
    lines.append(f"trajectory: {t.source}, {len(t)} samples, t = {t.time_s[0]:.1f} .. {t.time_s[-1]:.1f} s "
                 f"({t.duration_s:.1f} s), path {t.path_length_m():.0f} m")
    lines.append(f"  north {e.north_min_m:.1f} .. {e.north_max_m:.1f} m, east {e.east_min_m:.1f} .. "
                 f"{e.east_max_m:.1f} m, height {-e.down_max_m:.1f} .. {-e.down_min_m:.1f} m above the origin")
    if t.origin is not None:
        lines.append(f"  origin lat {t.origin.lat_deg:.7f} lon {t.origin.lon_deg:.7f} alt {t.origin.alt_m:.1f} m")
    if result.core is not None:
        c = result.core
        lines.append(f"core replay: {c.regenerated_setpoints} setpoints regenerated vs {c.recorded_setpoints} "
                     f"recorded: {'identical' if c.identical else 'DIFFERENT'}")
        lines += [f"  {d}" for d in c.differences[:10]]
    if result.core_note:
        lines.append(f"note: {result.core_note}")
    if result.core_error:
        lines.append(f"FAILED: {result.core_error} (run with -v for the traceback)")
    if result.exposure is None:
        lines.append("no overlay: give --scenario OVERLAY.yaml to check the track against animals")
        return "\n".join(lines)
    x = result.exposure
    step = "the log's samples" if x.dt_s is None else f"dt {x.dt_s:g} s"
    lines.append(f"overlay: {result.overlay.name} ({result.overlay.file}), {len(x.animals)} animals, "
                 f"{x.time_s.size} steps ({step})")
    if not x.animals:
        return "\n".join(lines)
    header = ("animal", "species", "radius m", "lid m", "min 3-D m", "min horiz m", "at t s", "margin m", "disturbed")
    ours = result.commands_exposure
    if ours is not None:
        header = header[:-1] + ("companion min m", "disturbed")
    rows = [header]
    for i, a in enumerate(x.animals):
        species = a.species if a.profile == a.species else f"{a.species}->{a.profile}"
        rows.append((a.animal_id, species, f"{a.alert_radius_m:g}",
                     "-" if a.min_altitude_m is None else f"{a.min_altitude_m:g}",
                     f"{a.min_distance_3d_m:.1f}", f"{a.min_horizontal_m:.1f}", f"{a.time_of_closest_s:.1f}",
                     f"{a.margin_m:+.1f}",
                     *([f"{ours.animals[i].min_distance_3d_m:.1f}" + (" (in)" if ours.animals[i].disturbed else "")]
                       if ours is not None else []),
                     f"YES: {len(a.events)} event(s), {a.time_inside_s:.1f} s inside" if a.disturbed else "no"))
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    for r in rows:
        lines.append("  " + "  ".join(cell.ljust(w) if i < 2 or i == len(r) - 1 else cell.rjust(w)
                                      for i, (cell, w) in enumerate(zip(r, widths))).rstrip())
    for a in x.disturbed:
        for ev in a.events[:5]:
            lines.append(f"  {a.animal_id}: inside t = {ev.start_s:.1f} .. {ev.end_s:.1f} s, "
                         f"closest {ev.min_distance_3d_m:.1f} m (horizontal {ev.min_horizontal_m:.1f} m)")
    if result.commands is not None:
        c = result.commands
        lines.append(f"companion commands: {len(c.time_s)} setpoints" + (f" ({c.note})" if c.note else "")
                     + (f"; along them {len(ours.disturbed)} of {len(ours.animals)} animals disturbed"
                        if ours is not None else ""))
    n = len(x.disturbed)
    lines.append(f"result: {n} of {len(x.animals)} animals disturbed" if n else
                 f"result: no animal disturbed (closest margin {min(a.margin_m for a in x.animals):+.1f} m)")
    return "\n".join(lines)
