"""The paper's planning: each animal an obstacle of n cells, no keep-outs.

The paper (§3.5, Figs. 5-6) takes the cell an animal stands in as an
obstacle and expands it by n cells to the top, bottom, left and right
(companion.core.inflation's `cross`: n = 1 adds 4 cells, n = 2 adds 8);
n = 0 is its classic A*. `planner.classic: true` is n = 0 and
`planner.paper_n: n` any n. n counts cells of `planner.cell_m`, whatever
the species' alert distance, and nothing is predicted: such a planner knows
where animals are, not how close the drone may come, so it has no keep-out
zones, guidance flies no approach protocol (companion.core.navigator) and
the autopilot guard writes no fence (companion.core.guard).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from companion.core import inflation
from companion.core.config import PlannerConfig
from companion.core.grid import GridSpec
from companion.core.prediction import AnimalZone


def paper_radius_cells(config: PlannerConfig) -> int | None:
    """The paper's n when animals block only their own cross of n cells
    (classic: 0); None for ours (swept keep-outs, protocol, fence)."""
    return 0 if config.classic else config.paper_n


def block_own_cells(grid: GridSpec, blocked: np.ndarray, zones: Sequence[AnimalZone], now: float,
                    radius_cells: int) -> None:
    """Block, in place, the cross of `radius_cells` about the cell each animal
    stands in at `now` (an animal off the grid blocks what of its cross is on it)."""
    if not zones:
        return
    where = np.array([(*z.position_at(now), 0.0) for z in zones], dtype=float)
    centers, _ = grid.disc_cells(where, pad_cells=0.0)
    inflation.stamp(grid.shape, centers, radius_cells, "cross", out=blocked)
