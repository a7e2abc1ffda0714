"""Where files are: the repository's shipped configs, and the one rule for a
path that a file names (relative to the folder of the file that names it,
never to the working directory)."""

from __future__ import annotations

from pathlib import Path

REPO_CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def default_config_path() -> Path:
    """The repository's companion config, configs/default.yaml."""
    return REPO_CONFIGS / "default.yaml"


def default_species_path() -> Path:
    """The repository's species table, configs/species.yaml: the table used
    wherever a config, scenario or overlay names none."""
    return REPO_CONFIGS / "species.yaml"


def resolve_beside(named_by: str | Path, ref: str | Path) -> Path:
    """`ref` as named inside the file `named_by`: `~` expanded, a relative
    path taken from `named_by`'s folder, and made absolute (resolved) so
    that a later change of working directory cannot change what it names."""
    path = Path(ref).expanduser()
    if not path.is_absolute():
        path = Path(named_by).parent / path
    return path.resolve()
