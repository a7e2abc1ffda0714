"""What re-running the companion's core over a log produces
(companion.replay.rerun), as `companion replay` reports it."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class CoreReplay:
    """What `rerun.replay_own` returns: our own tlog re-run through the core."""
    recorded_setpoints: int
    regenerated_setpoints: int
    identical: bool
    differences: tuple[str, ...] = ()          # "t=12.30 s: x 10.00 -> 12.00", first few
    details: Mapping[str, Any] = field(default_factory=dict)   # JSON-able extras


@dataclass(frozen=True)
class CommandTrace:
    """What `rerun.commands_along` returns: setpoints along a flown track."""
    time_s: np.ndarray
    north_m: np.ndarray
    east_m: np.ndarray
    down_m: np.ndarray
    note: str = ""
