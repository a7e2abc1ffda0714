"""Types of the compiled footprint rasteriser (_discs.c). Inputs are trusted:
companion.core.inflation validates them."""

import numpy as np

def paint(out: np.ndarray, rows: int, cols: int, centers: np.ndarray, radii: np.ndarray,
          footprint: int, value: float) -> None:
    """Set every cell of the union of the footprints: True in a bool `out`,
    `value` in a float32 one. centers int64 (N, 2), radii int64 (N,)."""
