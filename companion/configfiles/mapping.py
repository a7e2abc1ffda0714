"""Reading one mapping of a config file (a scenario, a replay overlay) with
errors that name the file and the key path, e.g. `animals[3].motion.speed_m_s`.

Parses already-loaded data (dicts, lists, numbers); the YAML itself is read
by the shells.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from companion.core.errors import ConfigError


class MappingReader:
    """Reads one mapping of a config file, naming `file` and the key path in
    every error; `done()` rejects keys nobody asked for (typos)."""

    _MISSING = object()

    def __init__(self, data: Any, file: str, key: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(file, key, f"must be a mapping, got {type(data).__name__}")
        self.data, self.file, self.key = data, file, key
        self._used: set[str] = set()

    def where(self, name: str) -> str:
        return f"{self.key}.{name}" if self.key else name

    def error(self, name: str, why: str) -> ConfigError:
        return ConfigError(self.file, self.where(name), why)

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        self._used.add(name)
        if name not in self.data:
            if default is MappingReader._MISSING:
                raise self.error(name, "missing (required)")
            return default
        return self.data[name]

    def number(self, name: str, default: Any = _MISSING, minimum: float | None = None,
               maximum: float | None = None, positive: bool = False, allow_none: bool = False) -> Any:
        value = self.raw(name, default)
        if value is None and allow_none:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(name, f"must be a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.error(name, f"must be > 0, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(name, f"must be >= {minimum:g}, got {value!r}")
        if maximum is not None and value > maximum:
            raise self.error(name, f"must be <= {maximum:g}, got {value!r}")
        return float(value)

    def integer(self, name: str, default: Any = _MISSING, minimum: int | None = None,
                maximum: int | None = None) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, f"must be an integer, got {value!r}")
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise self.error(name, f"must be in [{minimum}, {maximum}], got {value!r}")
        return value

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"must be true or false, got {value!r}")
        return value

    def string(self, name: str, default: Any = _MISSING, choices: Sequence[str] | None = None) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str) or not value.strip():
            raise self.error(name, f"must be a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(name, f"must be one of {list(choices)}, got {value!r}")
        return value

    def child(self, name: str, default: Any = _MISSING) -> MappingReader | None:
        value = self.raw(name, default)
        if value is None:
            return None
        return MappingReader(value, self.file, self.where(name))

    def items(self, name: str, default: Any = _MISSING) -> list[tuple[str, Any]]:
        """A list value as (key path, item) pairs."""
        value = self.raw(name, default)
        if not isinstance(value, list):
            raise self.error(name, f"must be a list, got {type(value).__name__}")
        return [(f"{self.where(name)}[{i}]", item) for i, item in enumerate(value)]

    def done(self) -> None:
        extra = [k for k in self.data if k not in self._used]
        if extra:
            raise self.error(str(extra[0]), f"unknown key (expected one of {sorted(self._used)})")
