"""What `companion replay` computes, without printing.

A flown log (any format companion.logs reads) becomes a trajectory in local
NED. Our own tlogs (a companion's HEARTBEAT in the log) are re-run through
the companion's core (`replay_own`, companion.replay.rerun); with an overlay
the animals are stepped along the flown track (companion.replay.exposure),
and what the companion would have commanded along it (`commands_along`) is
judged against the same animals. Pass None for `replay_own` and
`commands_along` to skip the core (`companion replay --no-core`, the fast
what-if). A failure inside the core that is not a CompanionError is
reported in `core_error` and the rest of the result is kept.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from companion.core.config import CompanionConfig
from companion.core.errors import CompanionError, InvalidInput
from companion.core.species import SpeciesTable
from companion.logs import read_trajectory
from companion.logs.trajectory import Trajectory
from companion.replay import rerun
from companion.replay.exposure import ExposureReport, compute_exposure
from companion.replay.overlay import Overlay, load_overlay
from companion.replay.results import CommandTrace, CoreReplay

log = logging.getLogger(__name__)


class Progress(Protocol):
    def stage(self, label: str, low: float, high: float) -> Callable[[float], None]:
        """A callback mapping a stage's 0..1 onto [low, high] of the whole."""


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
    core_error: str = ""                               # the core raised: what it said


def replay_log(log_path: Path, *, overlay_path: Path | None = None, config_path: Path | None = None,
               species_path: Path | None = None, dt_s: float | None = None, seed: int | None = None,
               progress: Progress | None = None,
               replay_own: Callable[..., CoreReplay] | None = rerun.replay_own,
               commands_along: Callable[..., CommandTrace] | None = rerun.commands_along,
               timer: Callable[[], float] = time.perf_counter) -> ReplayResult:
    """Read `log_path`, re-run the core over it and judge it against the overlay."""
    config, species, overlay = _inputs(config_path, species_path, overlay_path)
    if dt_s is not None and not (math.isfinite(dt_s) and dt_s > 0):
        raise InvalidInput("--dt", dt_s, "must be a step > 0 s")
    timing = {}
    has_overlay = overlay is not None and bool(overlay.animals)
    commanding = has_overlay and commands_along is not None
    # Bar shares: reading the log, then (when they run) the core replay, the
    # animals and the companion's commands (the slow part when it runs).
    read_share = 0.3 if (has_overlay or replay_own is not None) else 1.0
    animals_end = 0.4 if commanding else 1.0

    started = timer()
    trajectory = read_trajectory(log_path, _stage(progress, "reading log", 0.0, read_share))
    timing["read_s"] = timer() - started

    core, errors = None, []
    core_end = read_share
    if trajectory.stats.has_companion and replay_own is not None:
        core_end = 0.35 if commanding else 0.7 if has_overlay else 1.0
        started = timer()
        try:
            core = replay_own(log_path, config, _stage(progress, "companion core", read_share, core_end))
        except CompanionError:
            raise
        except Exception as exc:      # a bug in the core must not lose the rest of the report
            log.info("core replay of %s failed", log_path, exc_info=True)
            errors.append(f"core replay failed: {type(exc).__name__}: {exc}")
        timing["core_s"] = timer() - started

    note = ""
    exposure, commands, commands_exposure = None, None, None
    if overlay is not None and overlay.log and Path(overlay.log).name != log_path.name:
        note = (f"the overlay was written for {overlay.log}, "
                f"not {log_path.name}: its NED positions may not fit this log")
    if overlay is not None:
        seed = overlay.seed if seed is None else seed
        started = timer()
        exposure = compute_exposure(
            trajectory, overlay.animals, species, seed=seed,
            dt_s=dt_s if dt_s is not None else overlay.dt_s,
            progress=_stage(progress, "animals", core_end, animals_end))
        timing["exposure_s"] = timer() - started
        if commanding:
            started = timer()
            extra = {} if progress is None else {"progress": progress.stage("companion commands", animals_end, 1.0)}
            try:
                commands = commands_along(trajectory, list(overlay.animals), species, config, **extra)
            except CompanionError:
                raise
            except Exception as exc:      # as above: report it, keep the exposure
                log.info("commands_along on %s failed", log_path, exc_info=True)
                errors.append(f"companion commands failed: {type(exc).__name__}: {exc}")
            timing["commands_s"] = timer() - started
            if commands is not None:
                commands_exposure = _exposure_of(commands, trajectory, overlay, species, seed)
    return ReplayResult(trajectory, overlay, exposure, core, note, commands, timing, commands_exposure,
                        "; ".join(errors))


def _inputs(config_path: Path | None, species_path: Path | None,
            overlay_path: Path | None) -> tuple[CompanionConfig | None, SpeciesTable | None, Overlay | None]:
    """(companion config or None, species table or None, overlay or None).
    The species table: `species_path`, else the config's species_file, else
    the overlay's own (load_overlay)."""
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
    return config, species, overlay


def _stage(progress: Progress | None, label: str, low: float, high: float) -> Callable[[float], None] | None:
    return progress.stage(label, low, high) if progress is not None else None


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
