"""`load_config(path)`: a companion config file and everything it names, read
once. Every relative path in it (`species_file`, `link.signing_key_file`) is
resolved here against the config file's folder, whatever the working
directory; callers take the config, the species table, the signing secret and
the resolved paths from the returned bundle instead of resolving again.

Every problem is a ConfigError naming the config file and the dotted key (a
species row's problem names the species file and `species.<name>.<key>`),
including a mission waypoint outside the geofence (mission.waypoints[k]:
companion.core.mission_check). A config without waypoints loads (replay and
plan use its tables); `companion run` and `demo` refuse to fly it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from companion.configfiles.paths import default_species_path, resolve_beside
from companion.configfiles.reader import load_species, load_yaml, species_named_by
from companion.configfiles.signing_key import read_signing_key
from companion.core.config import CompanionConfig, config_from_mapping
from companion.core.mission_check import check_mission_bounds
from companion.core.species import SpeciesTable


@dataclass(frozen=True)
class ConfigPaths:
    """The absolute paths of the files a config was read from."""
    config_file: Path
    species_file: Path                   # the repository's table when the config names none
    signing_key_file: Path | None        # None: no signing


@dataclass(frozen=True)
class LoadedConfig:
    """A config file read once: the validated config (its `species_file` and
    `link.signing_key_file` rewritten as the absolute paths they name), the
    species table, the 32-byte signing secret (None: no signing) and the paths."""
    config: CompanionConfig
    species: SpeciesTable
    signing_key: bytes | None
    paths: ConfigPaths


def load_config(path: str | Path) -> LoadedConfig:
    """Read and validate the YAML config at `path` (an empty file is the default
    config) with its species table and signing key; ConfigError names file and key."""
    path = Path(path)
    file = str(path)
    config = config_from_mapping(load_yaml(path), file=file)
    check_mission_bounds(config, file)          # every waypoint inside the geofence, naming its key
    key, key_path = None, None
    if config.link.signing_key_file is not None:
        key_path = resolve_beside(path, config.link.signing_key_file)
        key = read_signing_key(key_path, file=file)
        config = dataclasses.replace(config, link=dataclasses.replace(config.link, signing_key_file=str(key_path)))
    if not config.species_file:          # null or empty: the repository's table
        species_path = default_species_path()
        species = load_species(species_path)
    else:
        species, species_path = species_named_by(config.species_file, path)
        config = dataclasses.replace(config, species_file=str(species_path))
    return LoadedConfig(config, species, key, ConfigPaths(path.resolve(), species_path, key_path))
