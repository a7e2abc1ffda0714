"""`companion replay`: a flown log against an overlay of animals.

    companion replay LOG [--scenario OVERLAY.yaml] [--config C.yaml] [--dt S]
                         [--report out.json] [--png out.png] [--json]

LOG is any flight log `companion.logs` reads (MAVLink .tlog, ArduPilot
DataFlash .bin / text .log, PX4 .ulg; the format is sniffed from the content).
The flown trajectory is extracted in local NED; with an overlay the animals
are stepped along it (companion.replay.exposure) and the summary gives, per animal,
the minimum 3-D distance against its alert radius and every disturbance.
`--json` prints the same report as one JSON object (machine use), `--report`
writes it to a file, `--png` draws the track, the animals and their keep-outs.
A progress bar goes to stderr (a terminal only) once the work has taken more
than a couple of seconds.

Overlay schema (anything else is an error naming the file and key)::

    name: "free text"               # optional
    description: "free text"        # optional
    log: arducopter_quad_flight_dronekit.tlog   # optional: the log it was made for
    seed: 1                         # animals' random walks and jitter (default 0)
    dt_s: 0.1                       # optional fixed step (default: the log's samples)
    species_file: ../species.yaml   # optional, relative to this file
    animals: [...]                  # the SITL scenario's animals: list
                                    # (companion.animals.schema.animals_from_mapping),
                                    # north_m / east_m in the LOG's local NED,
                                    # times in seconds since the log's first record

Re-running the companion's pure core (issue 5 item 1) plugs in here: when
the module `companion.replay.rerun` exists, `replay` calls its
`replay_own(log_path, config, progress) -> CoreReplay` for our own tlogs (a
companion's HEARTBEAT in the log) and its `commands_along(trajectory, animals,
species, config[, progress]) -> CommandTrace` for any log with an overlay
(what the companion would have commanded at each step, judged against the
same animals and drawn in the PNG; given `progress(fraction)` when it takes
that keyword). Both are optional; without them the report says the core
replay is not available. `--no-core` skips them (the fast what-if).
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import logging
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, TextIO

import numpy as np

from companion.animals.schema import animals_from_mapping
from companion.animals.specs import AnimalSpec
from companion.core.errors import CompanionError, InvalidInput
from companion.replay.exposure import ExposureReport, compute_exposure
from companion.replay.results import CommandTrace, CoreReplay
from companion.logs import NoPosition, read_trajectory
from companion.configfiles.mapping import MappingReader
from companion.core.species import SpeciesTable
from companion.logs.trajectory import Trajectory

log = logging.getLogger(__name__)

HELP = "replay a flight log (tlog, DataFlash, ULog) against an overlay of animals"
CORE_REPLAY_MODULE = "companion.replay.rerun"
PROGRESS_DELAY_S = 2.0
EXIT_FAILED = 1                 # as companion.cli.main: ran, but the result is a failure
OVERLAY_KEYS = ("name", "description", "log", "seed", "dt_s", "species_file", "animals")


# ---- the plug-in point for the companion node (issue 5 item 1) -----------------
# (what the plug-ins return, CoreReplay and CommandTrace: companion.replay.results)

@dataclass(frozen=True)
class CoreHooks:
    replay_own: Callable[..., CoreReplay] | None = None
    commands_along: Callable[..., CommandTrace] | None = None


def load_core_hooks(module_name: str = CORE_REPLAY_MODULE) -> CoreHooks:
    """The node's replay functions, if that module has been written."""
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name != module_name:
            raise
        return CoreHooks()
    return CoreHooks(getattr(module, "replay_own", None), getattr(module, "commands_along", None))


# ---- overlay -------------------------------------------------------------------

@dataclass(frozen=True)
class Overlay:
    file: str
    name: str
    animals: tuple[AnimalSpec, ...]
    seed: int = 0
    dt_s: float | None = None
    log: str | None = None
    description: str = ""


def parse_overlay(data: Any, file: str, species: SpeciesTable) -> Overlay:
    reader = MappingReader(data if data is not None else {}, file, "")
    name = reader.raw("name", Path(file).stem)
    description = reader.raw("description", "")
    for key, value in (("name", name), ("description", description)):
        if not isinstance(value, str):
            raise reader.error(key, f"must be text, got {value!r}")
    log_name = reader.raw("log", None)
    if log_name is not None and not isinstance(log_name, str):
        raise reader.error("log", f"must be a file name, got {log_name!r}")
    seed = reader.raw("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise reader.error("seed", f"must be an integer, got {seed!r}")
    dt_s = reader.raw("dt_s", None)
    if dt_s is not None and (isinstance(dt_s, bool) or not isinstance(dt_s, (int, float))
                             or not math.isfinite(dt_s) or dt_s <= 0):
        raise reader.error("dt_s", f"must be a step > 0 s, got {dt_s!r}")
    reader.raw("species_file", None)      # resolved by load_overlay before parsing
    animals = animals_from_mapping(reader.raw("animals", []), file, species)
    reader.done()
    return Overlay(file, name, tuple(animals), seed, None if dt_s is None else float(dt_s),
                   log_name, description)


def load_overlay(path: Path, species: SpeciesTable | None) -> tuple[Overlay, SpeciesTable]:
    from companion.configfiles.reader import load_species, load_yaml, species_named_by
    data = load_yaml(path)
    if isinstance(data, Mapping) and data.get("species_file") is not None:
        species, _ = species_named_by(str(data["species_file"]), path)
    elif species is None:
        species = load_species()
    return parse_overlay(data, str(path), species), species


# ---- progress ------------------------------------------------------------------

class ProgressBar:
    """A plain-text bar on a terminal, drawn only once the work has taken longer
    than `delay_s` (fast replays print nothing). Stages share the bar by weight."""

    def __init__(self, stream: TextIO | None = None, delay_s: float = PROGRESS_DELAY_S,
                 enabled: bool | None = None, clock: Callable[[], float] = time.monotonic,
                 width: int = 30) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled if enabled is not None else bool(getattr(self.stream, "isatty", lambda: False)())
        self.delay_s, self.clock, self.width = delay_s, clock, width
        self.started = clock()
        self.drawn = False
        self.label, self.low, self.high = "", 0.0, 1.0

    def stage(self, label: str, low: float, high: float) -> Callable[[float], None]:
        """A callback mapping a stage's 0..1 onto [low, high] of the bar."""
        def update(fraction: float) -> None:
            self.label, self.low, self.high = label, low, high
            self.update(low + (high - low) * min(max(fraction, 0.0), 1.0))
        return update

    def update(self, fraction: float) -> None:
        if not self.enabled or self.clock() - self.started < self.delay_s:
            return
        filled = int(round(fraction * self.width))
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] {fraction * 100:3.0f}% {self.label:<24}")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            self.stream.write("\r" + " " * (self.width + 32) + "\r")
            self.stream.flush()


# ---- the command ----------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("log", type=Path, help="flight log: .tlog, DataFlash .bin/.log or PX4 .ulg")
    parser.add_argument("--scenario", type=Path, metavar="OVERLAY.yaml",
                        help="animals to place along the flown track (configs/scenarios/overlay_*.yaml)")
    parser.add_argument("--config", type=Path, metavar="C.yaml",
                        help="companion config (its species table; the core replay uses all of it)")
    parser.add_argument("--species", type=Path, metavar="FILE", help="species table (default configs/species.yaml)")
    parser.add_argument("--dt", type=float, metavar="S", help="fixed step in seconds (default: the log's samples)")
    parser.add_argument("--seed", type=int, help="override the overlay's seed")
    parser.add_argument("--report", type=Path, metavar="out.json", help="write the JSON report to a file")
    parser.add_argument("--png", type=Path, metavar="out.png", help="draw the track, animals and keep-outs")
    parser.add_argument("--json", action="store_true", help="print the report as JSON instead of a table")
    parser.add_argument("--no-core", action="store_true",
                        help="skip the companion core (its replay and commanded path): track and animals only")
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="progress bar on stderr (default: on a terminal, after 2 s)")


@dataclass
class ReplayResult:
    trajectory: Trajectory
    overlay: Overlay | None
    exposure: ExposureReport | None
    core: CoreReplay | None
    core_note: str
    commands: CommandTrace | None
    timing_s: dict
    commands_exposure: ExposureReport | None = None    # the companion's path against the same animals
    core_error: str = ""                               # the core plug-in raised: what it said


def replay(log_path: Path, *, overlay_path: Path | None = None, config_path: Path | None = None,
           species_path: Path | None = None, dt_s: float | None = None, seed: int | None = None,
           progress: ProgressBar | None = None, hooks: CoreHooks | None = None) -> ReplayResult:
    """Everything `companion replay` computes, without printing."""
    timing = {}
    config = None
    species = None
    if config_path is not None:
        from companion.configfiles.loader import load_config
        loaded = load_config(config_path)
        config, species = loaded.config, loaded.species
    if species_path is not None:
        from companion.configfiles.reader import load_species
        species = load_species(species_path)
    overlay = None
    if overlay_path is not None:
        overlay, species = load_overlay(overlay_path, species)
    if dt_s is not None and not (math.isfinite(dt_s) and dt_s > 0):
        raise InvalidInput("--dt", dt_s, "must be a step > 0 s")
    hooks = hooks if hooks is not None else load_core_hooks()
    has_overlay = overlay is not None and bool(overlay.animals)
    commanding = has_overlay and hooks.commands_along is not None
    # Bar shares: reading the log, then (when they run) the core replay, the
    # animals and the companion's commands (the slow part when it runs).
    read_share = 0.3 if (has_overlay or hooks.replay_own is not None) else 1.0
    animals_end = 0.4 if commanding else 1.0

    started = time.perf_counter()
    trajectory = read_trajectory(log_path, progress.stage("reading log", 0.0, read_share) if progress else None)
    timing["read_s"] = time.perf_counter() - started

    core, note, core_error = None, "", ""
    core_end = read_share
    if trajectory.stats.has_companion:
        if hooks.replay_own is None:
            note = (f"this log holds a companion's traffic, but the core replay is not available "
                    f"({CORE_REPLAY_MODULE}.replay_own is not written yet)")
        else:
            core_end = 0.35 if commanding else 0.7 if has_overlay else 1.0
            started = time.perf_counter()
            try:
                core = hooks.replay_own(log_path, config,
                                        progress.stage("companion core", read_share, core_end) if progress else None)
            except CompanionError:
                raise
            except Exception as exc:      # a bug in the plug-in must not lose the rest of the report
                log.info("core replay of %s failed", log_path, exc_info=True)
                core_error = f"core replay failed: {type(exc).__name__}: {exc}"
            timing["core_s"] = time.perf_counter() - started

    exposure, commands, commands_exposure = None, None, None
    if overlay is not None and overlay.log and Path(overlay.log).name != log_path.name:
        note = (note + "; " if note else "") + (f"the overlay was written for {overlay.log}, "
                                                f"not {log_path.name}: its NED positions may not fit this log")
    if overlay is not None:
        started = time.perf_counter()
        exposure = compute_exposure(
            trajectory, overlay.animals, species, seed=overlay.seed if seed is None else seed,
            dt_s=dt_s if dt_s is not None else overlay.dt_s,
            progress=progress.stage("animals", core_end, animals_end) if progress else None)
        timing["exposure_s"] = time.perf_counter() - started
        if hooks.commands_along is not None and overlay.animals:
            started = time.perf_counter()
            extra = {}
            if progress is not None and _accepts(hooks.commands_along, "progress"):
                extra["progress"] = progress.stage("companion commands", animals_end, 1.0)
            try:
                commands = hooks.commands_along(trajectory, list(overlay.animals), species, config, **extra)
            except CompanionError:
                raise
            except Exception as exc:      # as above: report it, keep the exposure
                log.info("commands_along on %s failed", log_path, exc_info=True)
                core_error = (core_error + "; " if core_error else "") + (
                    f"companion commands failed: {type(exc).__name__}: {exc}")
            timing["commands_s"] = time.perf_counter() - started
            if commands is not None:
                commands_exposure = _exposure_of(commands, trajectory, overlay, species,
                                                 overlay.seed if seed is None else seed)
        elif hooks.commands_along is None:
            note = (note + "; " if note else "") + (f"what the companion would have commanded needs "
                                                    f"{CORE_REPLAY_MODULE}.commands_along (not written yet)")
    return ReplayResult(trajectory, overlay, exposure, core, note, commands, timing, commands_exposure,
                        core_error)


def _accepts(function: Callable, name: str) -> bool:
    try:
        return name in inspect.signature(function).parameters
    except (TypeError, ValueError):
        return False


def _exposure_of(commands: CommandTrace, flown: Trajectory, overlay: Overlay, species: SpeciesTable,
                 seed: int) -> ExposureReport | None:
    """The same overlay judged along the companion's commanded positions."""
    try:
        path = Trajectory(time_s=commands.time_s, north_m=commands.north_m, east_m=commands.east_m,
                          down_m=commands.down_m, source="companion setpoints", stats=flown.stats,
                          file=flown.file)
    except InvalidInput as exc:
        log.warning("companion commands are not a usable track: %s", exc)
        return None
    return compute_exposure(path, overlay.animals, species, seed=seed)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = out or sys.stdout
    progress = ProgressBar(enabled=args.progress)
    try:
        result = replay(args.log, overlay_path=args.scenario, config_path=args.config,
                        species_path=args.species, dt_s=args.dt, seed=args.seed, progress=progress,
                        hooks=CoreHooks() if args.no_core else None)
    except NoPosition as exc:
        progress.close()
        # Say what the file is before the one-line error (the CLI prints that).
        if exc.stats is not None and not args.json:
            print(describe_log(args.log, exc.stats, exc.vehicle, exc.warnings), file=out)
        raise
    progress.close()
    report = to_report(result)
    if args.report is not None:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(report, indent=2) + "\n")
    if args.png is not None:
        draw(result).save(args.png)
    if args.json:
        print(json.dumps(report), file=out)
    else:
        print(describe(result), file=out)
        for path in (args.report, args.png):
            if path is not None:
                print(f"wrote {path}", file=out)
    # The track and the animals were reported; a failing core replay still fails the run.
    return EXIT_FAILED if result.core_error else 0


# ---- output ----------------------------------------------------------------------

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


def draw(result: ReplayResult, max_px: int = 800):
    """North-up picture: flown track, animals' tracks, alert and caution circles."""
    from companion.reports import render
    from companion.core.grid import GridSpec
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
    canvas = render.Canvas(grid, cell_px, title=title, grid_lines=False)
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
        # Canvas.text places by (fractional) cell: centre of cell (r, c) is r + 0.5.
        row = (n - grid.origin_north_m) / grid.cell_m - 0.5 + 12 / cell_px   # 12 px above the dot
        col = (e - grid.origin_east_m) / grid.cell_m - 0.5
        canvas.text((row, col), a.animal_id, render.TEXT)
        dn, de, _dd = a.drone_at_closest_ned
        canvas.point_m(dn, de, render.WAYPOINT, radius_px=3, label="closest approach")
    return canvas


__all__ = ["HELP", "add_arguments", "run", "replay", "to_report", "describe", "draw", "parse_overlay",
           "load_overlay", "Overlay", "CoreReplay", "CommandTrace", "CoreHooks", "load_core_hooks",
           "ProgressBar"]
