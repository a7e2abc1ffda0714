"""A frozen dataclass built from a parsed YAML mapping, every problem named.

`build_dataclass(cls, data, file)` walks `cls`'s type hints (nested
dataclasses, Literal, tuple, Mapping, Optional, bool/int/float/str) and
raises ConfigError(file, dotted.key, why) for an unknown key (a typo), a
wrong type or a value the dataclass itself rejects (InvalidInput).
"""

from __future__ import annotations

import collections.abc
import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Literal, TypeVar

from companion.core.errors import ConfigError, InvalidInput

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

T = TypeVar("T", bound="DataclassInstance")


def build_dataclass(cls: type[T], data: Any, file: str, prefix: str = "") -> T:
    """`cls(**data)` with every value converted to its field's type."""
    return _build(cls, data, file, prefix)


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _build(cls: type[T], data: Any, file: str, prefix: str) -> T:
    if not isinstance(data, Mapping):
        raise ConfigError(file, prefix, f"must be a mapping, got {_kind(data)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in data.items():
        if not isinstance(key, str) or key not in fields:
            raise ConfigError(file, _join(prefix, str(key)),
                              f"unknown key (expected one of {', '.join(sorted(fields))})")
        kwargs[key] = _convert(hints[key], value, file, _join(prefix, key))
    try:
        return cls(**kwargs)
    except InvalidInput as exc:
        key = exc.name if exc.name in fields or "." in exc.name else ""
        raise ConfigError(file, _join(prefix, key) if key else prefix, f"{exc.why} (got {exc.value!r})") from None


def _kind(value: Any) -> str:
    return "null" if value is None else type(value).__name__


def _convert(hint: Any, value: Any, file: str, key: str) -> Any:
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _convert(inner, value, file, key)
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return _build(hint, value, file, key)
    if origin is Literal:
        if value not in args:
            raise ConfigError(file, key, f"must be one of {', '.join(map(str, args))}, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, list):
            raise ConfigError(file, key, f"must be a list, got {_kind(value)}")
        return tuple(_convert(args[0], item, file, f"{key}[{i}]") for i, item in enumerate(value))
    if origin in (Mapping, collections.abc.Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(file, key, f"must be a mapping, got {_kind(value)}")
        return {str(k): _convert(args[1], v, file, f"{key}.{k}") for k, v in value.items()}
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(file, key, f"must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(file, key, f"must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(file, key, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ConfigError(file, key, f"must be finite, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(file, key, f"must be a string, got {value!r}")
        return value
    raise TypeError(f"config field {key} has an unsupported type {hint!r}")  # a bug here, not in the file
