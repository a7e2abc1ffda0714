"""The scenario schema of the `animals:` list: validated into AnimalSpecs
(companion.animals.specs), every problem a ConfigError naming file and key."""

from __future__ import annotations

import math
from typing import Any

from companion.animals.specs import AnimalSpec, Bounds, CentreMotion, Flee, Herd, RandomWalk, Static, WaypointWalk
from companion.configfiles.mapping import MappingReader
from companion.core.errors import ConfigError
from companion.core.species import normalize_name

# ANIMAL_TRACK.species is char[24] (companion/mavlink/wildlife.xml): the name a
# detector sends must fit, so a scenario names long table rows by an alias.
SPECIES_NAME_MAX_CHARS = 24


_MOTION_KEYS = {
    "static": (),
    "waypoints": ("waypoints", "speed_m_s", "loop", "start_time_s"),
    "random_walk": ("speed_m_s", "bounds", "turn_rate_deg_s", "segment_s"),
}


def _point(value: Any, file: str, key: str) -> tuple[float, float]:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in value)):
        raise ConfigError(file, key, f"must be [north_m, east_m], got {value!r}")
    return float(value[0]), float(value[1])


def _motion(reader: MappingReader | None) -> CentreMotion:
    if reader is None:
        return Static()
    model = reader.string("model", choices=sorted(_MOTION_KEYS))
    if model == "static":
        reader.done()
        return Static()
    if model == "waypoints":
        points = tuple(_point(p, reader.file, key) for key, p in reader.items("waypoints"))
        if not points:
            raise reader.error("waypoints", "needs at least one waypoint")
        motion = WaypointWalk(points, reader.number("speed_m_s", minimum=0.0),
                              reader.boolean("loop", False), reader.number("start_time_s", 0.0, minimum=0.0))
        reader.done()
        return motion
    speed = reader.number("speed_m_s", minimum=0.0)
    box = reader.child("bounds")
    n_min, n_max = box.number("north_min_m"), box.number("north_max_m")
    e_min, e_max = box.number("east_min_m"), box.number("east_max_m")
    box.done()
    if n_max <= n_min:
        raise box.error("north_max_m", f"must be > north_min_m ({n_min:g})")
    if e_max <= e_min:
        raise box.error("east_max_m", f"must be > east_min_m ({e_min:g})")
    motion = RandomWalk(speed, Bounds(n_min, n_max, e_min, e_max),
                        reader.number("turn_rate_deg_s", 30.0, minimum=0.0),
                        reader.number("segment_s", 2.0, positive=True))
    reader.done()
    return motion


def _species_name(reader: MappingReader, species_table) -> str:
    name = normalize_name(reader.string("species"))
    if species_table is not None and name not in species_table:
        known = ", ".join(species_table.names())
        raise reader.error("species", f"unknown species {name!r} (known: {known})")
    if len(name) > SPECIES_NAME_MAX_CHARS:
        aliases = species_table.get(name).aliases if species_table is not None else ()
        raise reader.error("species", f"{name!r} is longer than ANIMAL_TRACK's {SPECIES_NAME_MAX_CHARS}"
                                      f" characters; use an alias ({', '.join(aliases) or 'none'})")
    return name


def _flee(reader: MappingReader | None, species: str, species_table) -> Flee | None:
    if reader is None:
        return None
    row = species_table.get(species) if species_table is not None else None
    speed = reader.number("speed_m_s", minimum=0.0)
    duration = reader.number("duration_s", positive=True)
    radius = reader.number("radius_m", row.alert_radius_m if row else MappingReader._MISSING, minimum=0.0)
    lid = reader.number("min_altitude_m", row.min_altitude_m if row else None, minimum=0.0, allow_none=True)
    reader.done()
    return Flee(speed, duration, radius, lid)


def _check_start(motion: CentreMotion, start: tuple[float, float], reader: MappingReader) -> None:
    if isinstance(motion, RandomWalk) and not motion.bounds.contains(*start):
        raise ConfigError(reader.file, reader.where("motion.bounds"),
                          f"the start (north_m, east_m) = {start} is outside the bounds")


def animals_from_mapping(data: Any, file: str, species_table=None, key: str = "animals") -> list[AnimalSpec]:
    """Validate a scenario's `animals:` list into AnimalSpecs.

    An entry is one animal (`id`, `species`, `north_m`, `east_m`, optional
    `down_m`, `motion`, `flee`) or a herd (`herd`, centre `north_m`/`east_m`,
    `motion` of the centre, `jitter_m`, `jitter_period_s`, `flee`, and
    `members`: each `id`, `species`, `offset_north_m`, `offset_east_m`).
    `motion.model` is `static`, `waypoints` or `random_walk`. Species names are
    checked against `species_table` (a companion.core.species.SpeciesTable), which
    also gives each flee trigger its alert radius and minimum altitude.
    Every problem is a ConfigError naming `file` and the key, e.g.
    `animals[3].motion.speed_m_s`."""
    if data is None:
        return []
    if not isinstance(data, list):
        raise ConfigError(file, key, f"must be a list of animals, got {type(data).__name__}")
    specs: list[AnimalSpec] = []
    seen: dict[str, str] = {}
    for i, entry in enumerate(data):
        where = f"{key}[{i}]"
        reader = MappingReader(entry, file, where)
        new = _herd(reader, species_table) if reader.has("herd") else [_single(reader, species_table)]
        for spec, spec_key in new:
            if spec.id in seen:
                raise ConfigError(file, f"{spec_key}.id", f"duplicate animal id {spec.id!r} (first at {seen[spec.id]})")
            seen[spec.id] = spec_key
            specs.append(spec)
    return specs


def _single(reader: MappingReader, species_table) -> tuple[AnimalSpec, str]:
    animal_id = reader.string("id")
    species = _species_name(reader, species_table)
    start = (reader.number("north_m"), reader.number("east_m"))
    down = reader.number("down_m", 0.0)
    motion = _motion(reader.child("motion", None))
    _check_start(motion, start, reader)
    flee = _flee(reader.child("flee", None), species, species_table)
    reader.done()
    return AnimalSpec(animal_id, species, start[0], start[1], down, motion, flee), reader.key


def _herd(reader: MappingReader, species_table) -> list[tuple[AnimalSpec, str]]:
    herd_id = reader.string("herd")
    centre = (reader.number("north_m"), reader.number("east_m"))
    down = reader.number("down_m", 0.0)
    motion = _motion(reader.child("motion", None))
    _check_start(motion, centre, reader)
    jitter = reader.number("jitter_m", 1.0, minimum=0.0)
    period = reader.number("jitter_period_s", 5.0, positive=True)
    flee_data = reader.raw("flee", None)
    members = reader.items("members")
    if not members:
        raise reader.error("members", "a herd needs at least one member")
    out = []
    for member_key, item in members:
        m = MappingReader(item, reader.file, member_key)
        animal_id = m.string("id")
        species = _species_name(m, species_table)
        offset = (m.number("offset_north_m", 0.0), m.number("offset_east_m", 0.0))
        m.done()
        flee = (_flee(MappingReader(flee_data, reader.file, reader.where("flee")), species, species_table)
                if flee_data is not None else None)
        herd = Herd(herd_id, centre[0], centre[1], motion, offset[0], offset[1], jitter, period)
        out.append((AnimalSpec(animal_id, species, centre[0] + offset[0], centre[1] + offset[1],
                               down, herd, flee), member_key))
    reader.done()
    return out
