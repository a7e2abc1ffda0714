"""Arc-length geometry on a 2-D polyline (N×2 north, east metres): guidance's carrot."""

from __future__ import annotations

import math

import numpy as np


def project(pts: np.ndarray, cum: np.ndarray, p: np.ndarray) -> float:
    """Arc length of the point of the polyline nearest to p."""
    if len(pts) < 2:
        return 0.0
    a, b = pts[:-1], pts[1:]
    ab = b - a
    length2 = (ab ** 2).sum(axis=1)
    t = np.where(length2 > 0, ((p - a) * ab).sum(axis=1) / np.where(length2 > 0, length2, 1.0), 0.0)
    t = np.clip(t, 0.0, 1.0)
    d2 = ((a + t[:, None] * ab - p) ** 2).sum(axis=1)
    k = int(np.argmin(d2))
    return float(cum[k] + t[k] * math.sqrt(length2[k]))


def point_at(pts: np.ndarray, cum: np.ndarray, s: float) -> np.ndarray:
    """The polyline's point at arc length s (clamped to its ends)."""
    point: np.ndarray
    if len(pts) < 2 or s <= 0:
        point = pts[0].copy()
    elif s >= cum[-1]:
        point = pts[-1].copy()
    else:
        k = int(np.searchsorted(cum, s, side="right")) - 1
        seg = cum[k + 1] - cum[k]
        t = (s - cum[k]) / seg if seg > 0 else 0.0
        point = pts[k] + t * (pts[k + 1] - pts[k])
    return point
