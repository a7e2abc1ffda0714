"""Reading YAML files (the shell side of configuration).

The pure modules (species, scenario validation) take parsed mappings; this
module is the one place that opens a file and runs the YAML parser, turning
every failure into a ConfigError that names the file.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import yaml

from companion.core.errors import ConfigError
from companion.core.species import SpeciesTable, default_species_path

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
    """The species table from `path` (default: the repository's configs/species.yaml)."""
    path = Path(path) if path is not None else default_species_path()
    table = SpeciesTable.from_mapping(load_yaml(path), file=path.name)
    log.debug("loaded %d species rows from %s", len(table.names()), path)
    return table
