"""Anybody's flown trajectory through the companion's Navigator.

commands_along(trajectory, animals, species, config) -> CommandTrace
    Anybody's flown trajectory with an overlay of animals: what the
    companion would have commanded. The overlay's animals are stepped along
    the log's time (companion.animals.field.AnimalField, told where the drone is,
    as companion.replay.exposure does) and reported as perfect tracks; the goal is
    the flown position `lookahead_s` later along the flown track; the
    companion's `Navigator` plans and guides from the vehicle. Two vehicle
    models (`vehicle=`):

    * "companion" (default): the vehicle flies the companion's own commands
      (ideal tracking of its velocity feed-forward, integrated every
      `substep_s`), chasing the flown track's position `lookahead_s` ahead.
      This is the path the companion would have flown instead: where the
      flown track went through a keep-out, these positions go around it.
    * "flown": the vehicle is put at the flown position at every step and
      the setpoint's position is returned. Guidance places the position
      setpoint only `lead_time_s` (0.1 s) ahead of the vehicle and carries
      the motion in the velocity feed-forward, so these positions hug the
      flown track; useful to see the commanded velocity's intent only.

    Steps are decimated to `step_s` (0.5 s, i.e. 2 Hz of log time; every
    step replans), said so in the trace's `note`.

Pure: no files, no clock, no sockets.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np

from companion.animals.field import AnimalField
from companion.animals.specs import AnimalSpec
from companion.core.config import CompanionConfig
from companion.core.errors import InvalidInput
from companion.core.guidance import VehicleState
from companion.core.messages import AnimalObservation
from companion.core.mission import Goal
from companion.core.navigator import Navigator
from companion.core.species import SpeciesTable
from companion.core.state import NedState
from companion.core.tracks import TrackTable
from companion.logs.trajectory import Trajectory
from companion.replay.results import CommandTrace

log = logging.getLogger(__name__)


def species_for(config: CompanionConfig, species: SpeciesTable | None) -> SpeciesTable:
    """`species`, else the table `config.species_file` names (resolved by load_config)."""
    if species is not None:
        return species
    from companion.configfiles.reader import load_species  # reading a file: the shell's job
    return load_species(config.species_file)


def commands_along(trajectory: Trajectory, animals: Sequence[AnimalSpec], species: SpeciesTable | None,
                   config: CompanionConfig | None = None, *, seed: int = 0, lookahead_s: float = 10.0,
                   step_s: float = 0.5, substep_s: float = 0.1, vehicle: str = "companion",
                   progress: Callable[[float], None] | None = None) -> CommandTrace:
    """What the companion would have commanded along `trajectory` with
    `animals` around (see the module docstring). `seed` must be the
    overlay's seed for random-walking or jittering animals to move as in
    companion.replay.exposure. In "companion" mode the animals react (flee) to the
    companion's vehicle, in "flown" mode to the flown one."""
    config = config or CompanionConfig()
    species = species_for(config, species)
    for name, value in (("lookahead_s", lookahead_s), ("step_s", step_s), ("substep_s", substep_s)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InvalidInput(name, value, "must be a finite number > 0")
    if vehicle not in ("companion", "flown"):
        raise InvalidInput("vehicle", vehicle, "must be 'companion' or 'flown'")
    from companion.replay.exposure import step_times
    times = step_times(trajectory, step_s)
    t_end = float(trajectory.time_s[-1])
    flown = trajectory.at(times)
    flown_v = _velocities(trajectory, times)
    field_ = AnimalField(list(animals), seed=seed)
    tracks = TrackTable(config.tracks)
    navigator = Navigator(config, species)
    detector = config.link.detector_component_ids[0] if config.link.detector_component_ids else 0
    out = np.empty((times.size, 3))
    here = flown[0].copy()            # the companion's own vehicle ("companion" mode)
    v_here = np.zeros(3)
    last = None
    report_every = max(1, times.size // 100)
    for k, t in enumerate(times):
        t = float(t)
        if progress is not None and k % report_every == 0:
            progress(k / times.size)
        if vehicle == "flown":
            here, v_here = flown[k].copy(), flown_v[k].copy()
        field_.advance(t, here)
        _observe(tracks, field_, t, detector)
        tracks.expire(t)
        g = trajectory.at(min(t + lookahead_s, t_end))
        goal = Goal(float(g[0]), float(g[1]), float(g[2]), f"flown track +{lookahead_s:g} s")
        position = NedState(t, *(float(v) for v in here), *(float(v) for v in v_here))
        navigator.replan_if_due(t, position, None, tracks, goal)
        step = navigator.step(t, position, t, None, last)
        sp = step.setpoint
        if sp is not None:
            last = sp
        if vehicle == "flown" or sp is None:
            out[k] = (sp.north_m, sp.east_m, sp.down_m) if sp is not None else here
            continue
        out[k] = here
        here, v_here = _fly(navigator, step, here, v_here, t, min(step_s, t_end - t) if k + 1 < times.size else 0.0,
                            substep_s)
    if progress is not None:
        progress(1.0)
    mode = ("the companion flying its own commands (ideal tracking of the velocity feed-forward, "
            f"every {substep_s:g} s)" if vehicle == "companion" else
            "the vehicle at the flown position (setpoint positions hug the flown track)")
    note = (f"{times.size} steps decimated to {1.0 / step_s:g} Hz of log time (one plan per step); "
            f"goal = flown position {lookahead_s:g} s later; perfect tracks of {len(field_)} overlay animals; "
            f"vehicle: {mode}")
    return CommandTrace(np.asarray(times, dtype=float), out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy(), note)


def _velocities(trajectory: Trajectory, times: np.ndarray) -> np.ndarray:
    if trajectory.vn_m_s is not None and trajectory.ve_m_s is not None and trajectory.vd_m_s is not None:
        return np.stack([np.interp(times, trajectory.time_s, v) for v in
                         (trajectory.vn_m_s, trajectory.ve_m_s, trajectory.vd_m_s)], axis=-1)
    pos = trajectory.at(times)
    if times.size < 2:
        return np.zeros_like(pos)
    return np.gradient(pos, times, axis=0)


def _observe(tracks: TrackTable, animal_field: AnimalField, t: float, component: int) -> None:
    """One perfect ANIMAL_TRACK per animal into the table."""
    pos, vel = animal_field.positions(), animal_field.velocities()
    for i, name in enumerate(animal_field.species):
        result = tracks.update(AnimalObservation(
            time_s=t, track_id=i, species=name, north_m=float(pos[i, 0]), east_m=float(pos[i, 1]),
            down_m=float(pos[i, 2]), v_north_m_s=float(vel[i, 0]), v_east_m_s=float(vel[i, 1]),
            v_down_m_s=float(vel[i, 2]), source_component=component), t)
        if not hasattr(result, "key"):
            log.debug("overlay animal %s rejected as a track: %s", animal_field.ids[i], result)


def _fly(navigator: Navigator, step, here: np.ndarray, v_here: np.ndarray, t: float, duration_s: float,
         substep_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Move the companion's vehicle for `duration_s` along what it commanded:
    guidance along the step's plan every `substep_s` (no replanning between
    steps), ideal tracking of the velocity feed-forward."""
    plan = navigator.plan
    follows = step.decision.action.sends_path and plan is not None
    lead_s = navigator.guidance.config.lead_time_s
    elapsed = 0.0
    while elapsed < duration_s - 1e-9:
        dt = min(substep_s, duration_s - elapsed)
        now = t + elapsed
        state = VehicleState(now, float(here[0]), float(here[1]), float(here[2]),
                             float(v_here[0]), float(v_here[1]), float(v_here[2]))
        sp = navigator.guidance.follow(plan, state, now).setpoint if follows else navigator.guidance.hold(state, now)
        v = np.array([sp.v_north_m_s or 0.0, sp.v_east_m_s or 0.0, sp.v_down_m_s or 0.0])
        target = np.array([sp.north_m, sp.east_m, sp.down_m])
        # Ideal tracking: the position setpoint is the vehicle's projection on
        # the path led by lead_time_s at the commanded speed; the feed-forward
        # carries it on from there (companion.core.guidance). So: onto the path,
        # then dt of the commanded velocity.
        here = target + v * (dt - lead_s)
        v_here = v
        elapsed += dt
    return here, v_here

