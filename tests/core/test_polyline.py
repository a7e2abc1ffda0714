"""Arc-length geometry on a polyline: the projection guidance follows the plan by."""

import math

import numpy as np
import pytest

from companion.core.polyline import point_at, project


def cumulative(pts: np.ndarray) -> np.ndarray:
    return np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))


def project_arrays(pts: np.ndarray, cum: np.ndarray, p: np.ndarray) -> float:
    """The array form project() replaced, kept as its reference."""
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


def test_a_point_beside_a_corner_path_projects_to_its_foot():
    # Given an L-shaped path: 10 m east, then 10 m north
    pts = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 10.0]])

    # Then a point beside each leg projects to the arc length of its foot, and one beyond the end to the end
    assert project(pts, cumulative(pts), np.array([-3.0, 4.0])) == 4.0
    assert project(pts, cumulative(pts), np.array([6.0, 13.0])) == 16.0
    assert project(pts, cumulative(pts), np.array([30.0, 10.0])) == 20.0
    assert project(pts[:1], cumulative(pts[:1]), np.array([3.0, 3.0])) == 0.0


@pytest.mark.parametrize("seed", range(200))
def test_projection_is_the_array_forms_bit_for_bit(seed):
    # Given a random polyline (repeated points, collinear runs and integer grids included) and points near it
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 12))
    pts = rng.normal(0, 100, (n, 2))
    if seed % 3 == 0:
        pts = np.round(pts / 10) * 10                      # ties between segments, zero-length legs
    if seed % 5 == 0 and n > 2:
        pts[2] = pts[1]
    cum = cumulative(pts) if n > 1 else np.zeros(1)
    for p in np.vstack((rng.normal(0, 150, (20, 2)), pts, pts[:1] - 0.0)):
        # Then project() returns exactly the array form's arc length
        assert project(pts, cum, p) == project_arrays(pts, cum, p)
        assert math.copysign(1.0, project(pts, cum, p)) == math.copysign(1.0, project_arrays(pts, cum, p))


def test_point_at_walks_the_arc_length_and_clamps_at_the_ends():
    pts = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 10.0]])
    cum = cumulative(pts)
    assert point_at(pts, cum, 15.0).tolist() == [5.0, 10.0]
    assert point_at(pts, cum, -1.0).tolist() == [0.0, 0.0]
    assert point_at(pts, cum, 99.0).tolist() == [10.0, 10.0]
