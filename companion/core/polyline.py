"""Arc-length geometry on a 2-D polyline (N×2 north, east metres): guidance's carrot, where a route enters a circle."""

from __future__ import annotations

import math

import numpy as np


def project(pts: np.ndarray, cum: np.ndarray, p: np.ndarray) -> float:
    """Arc length of the point of the polyline nearest to p (the first
    segment's on a tie). In plain floats, segment by segment: a plan has a
    handful of corners, and numpy's per-call overhead made this most of a
    guidance step. The same IEEE operations in the same order as the array
    form (tests/core/test_polyline.py holds both), so the same result."""
    if len(pts) < 2:
        return 0.0
    pn, pe = float(p[0]), float(p[1])
    rows = pts.tolist()
    an, ae = rows[0]
    best_d2, best = math.inf, (0, 0.0, 0.0)
    for k in range(1, len(rows)):
        bn, be = rows[k]
        abn, abe = bn - an, be - ae
        length2 = abn * abn + abe * abe
        t = ((pn - an) * abn + (pe - ae) * abe) / length2 if length2 > 0 else 0.0
        t = t if t > 0.0 else 0.0             # np.clip's order: max with 0, then min with 1
        t = t if t < 1.0 else 1.0
        dn, de = an + t * abn - pn, ae + t * abe - pe
        d2 = dn * dn + de * de
        if d2 < best_d2:
            best_d2, best = d2, (k - 1, t, length2)
        an, ae = bn, be
    k, t, length2 = best
    return float(cum[k] + t * math.sqrt(length2))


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


def first_entry_m(route_ne: np.ndarray, circles: np.ndarray) -> np.ndarray:
    """Distance along the polyline to where it first comes within each
    circle (N×3 north, east, radius); inf where it never does."""
    pts = np.asarray(route_ne, dtype=float)
    out = np.full(len(circles), np.inf)
    centre, radius = circles[:, :2], circles[:, 2]
    inside = np.hypot(*(centre - pts[0]).T) <= radius
    out[inside] = 0.0
    along = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        seg = b - a
        length = float(math.hypot(*seg))
        if length <= 0.0:
            continue
        u = seg / length
        rel = centre - a
        proj = rel @ u                              # along the segment to the closest point
        perp2 = (rel * rel).sum(axis=1) - proj * proj
        half = np.sqrt(np.maximum(radius * radius - perp2, 0.0))
        enter = proj - half                          # where the segment's line enters the circle
        hits = (perp2 <= radius * radius) & (enter <= length) & (proj + half >= 0.0) & np.isinf(out)
        out[hits] = along + np.maximum(enter[hits], 0.0)
        along += length
    return out
