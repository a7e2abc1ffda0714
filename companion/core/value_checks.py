"""The checks config values share: each raises InvalidInput naming the value."""

from __future__ import annotations

import math

from companion.core.errors import InvalidInput


def positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0):
        raise InvalidInput(name, value, "must be a finite number > 0")


def non_negative(name: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise InvalidInput(name, value, "must be a finite number >= 0")


def component_id(name: str, value: int) -> None:
    if not 1 <= value <= 255:
        raise InvalidInput(name, value, "must be a MAVLink component id in 1..255")
