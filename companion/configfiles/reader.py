"""Reading YAML files (the shell side of configuration).

The pure modules (config, species, scenario validation) take parsed
mappings; this module is the one place that opens a YAML file and runs the
parser, turning every failure into a ConfigError that names the file.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import yaml

from companion.configfiles.paths import default_species_path, resolve_beside
from companion.core.errors import ConfigError
from companion.core.species import SpeciesTable

log = logging.getLogger(__name__)


def load_yaml(path: str | Path) -> Any:
    """Parse a YAML file; ConfigError(file, "", why) if unreadable or invalid."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(str(path), "", "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(str(path), "", f"cannot read: {exc}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(str(path), "", f"invalid YAML{where}: {problem}") from None


def load_species(path: str | Path | None = None) -> SpeciesTable:
    """The species table in `path` (None: the repository's configs/species.yaml);
    a bad row is a ConfigError naming this file's full path (absolute, not
    only its base name or the relative path typed) and the row's key."""
    path = (Path(path).expanduser() if path is not None else default_species_path()).resolve()
    table = SpeciesTable.from_mapping(load_yaml(path), file=str(path))
    log.debug("loaded %d species rows from %s", len(table.names()), path)
    return table


def species_named_by(ref: Any, named_by: str | Path, key: str = "species_file") -> tuple[SpeciesTable, Path]:
    """The species table that the file `named_by` names under `key` (a config,
    a scenario, an overlay), relative to `named_by`'s folder, and its
    absolute path. A `ref` that is no path, or a table that cannot be read,
    is a ConfigError naming `named_by` and `key` (the table's path in the
    reason); a bad row names the table's file and the row's key."""
    if not isinstance(ref, str) or not ref.strip():
        raise ConfigError(str(named_by), key, f"must be a path, got {ref!r}")
    path = resolve_beside(named_by, ref)
    try:
        data = load_yaml(path)
    except ConfigError as exc:
        raise ConfigError(str(named_by), key, f"{path}: {exc.why}") from None
    table = SpeciesTable.from_mapping(data, file=str(path))
    log.debug("loaded %d species rows from %s (named by %s)", len(table.names()), path, named_by)
    return table, path
