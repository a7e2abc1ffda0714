"""companion.core.smoothing: exact line of sight and waypoint pruning."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.core.errors import InvalidInput, NoPath
from companion.core.search import astar
from companion.core.smoothing import line_is_free, prune

FAST = settings(max_examples=120, deadline=None)


def grid(picture: str) -> np.ndarray:
    lines = [line.strip() for line in picture.strip().splitlines()]
    return np.array([[ch == "#" for ch in line] for line in lines], dtype=bool)


def clip(a, b, cell) -> tuple[Fraction, Fraction] | None:
    """Exact geometry: the parameter interval [t0, t1] of the segment between
    the centres of cells a and b inside the closed unit square of `cell`
    (Liang-Barsky with fractions), or None when it misses the square."""
    t0, t1 = Fraction(0), Fraction(1)
    for axis in (0, 1):
        p = Fraction(2 * a[axis] + 1, 2)
        d = Fraction(b[axis] - a[axis])
        lo, hi = cell[axis], cell[axis] + 1
        if d == 0:
            if not lo <= p <= hi:
                return None
            continue
        ta, tb = (lo - p) / d, (hi - p) / d
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    return (t0, t1) if t0 <= t1 else None


def touches(a, b, cell) -> bool:
    """Does the segment meet the closed square of `cell` (a corner counts)?"""
    return clip(a, b, cell) is not None


def crossing(a, b, cell) -> Fraction:
    """The share of the segment a-b inside the unit square of `cell`."""
    interval = clip(a, b, cell)
    return Fraction(0) if interval is None else interval[1] - interval[0]


def reference_leg_cost(cost, a, b) -> float:
    """The straight leg's price: its length in every cell times 1 + the cell's cost."""
    if tuple(a) == tuple(b):
        return 0.0
    length = float(np.hypot(b[0] - a[0], b[1] - a[1]))
    share = {(r, c): crossing(a, b, (r, c))
             for r in range(min(a[0], b[0]), max(a[0], b[0]) + 1)
             for c in range(min(a[1], b[1]), max(a[1], b[1]) + 1)}
    return length * sum(float(f) * (1.0 + float(cost[cell])) for cell, f in share.items() if f)


def reference_path_cost(cost, cells) -> float:
    return sum(reference_leg_cost(cost, tuple(a), tuple(b)) for a, b in zip(cells[:-1], cells[1:]))


def reference_line_is_free(blocked, a, b) -> bool:
    rows, cols = blocked.shape
    for r in range(min(a[0], b[0]) - 1, max(a[0], b[0]) + 2):
        for c in range(min(a[1], b[1]) - 1, max(a[1], b[1]) + 2):
            if 0 <= r < rows and 0 <= c < cols and blocked[r, c] and touches(a, b, (r, c)):
                return False
    return True


@st.composite
def grids(draw, max_side=9):
    rows, cols = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < draw(st.sampled_from([0.05, 0.15, 0.3]))
    a = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    b = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    return blocked, a, b


@FAST
@given(grids())
def test_line_is_free_matches_exact_segment_square_geometry(case):
    blocked, a, b = case
    assert line_is_free(blocked, a, b) == reference_line_is_free(blocked, a, b)
    assert line_is_free(blocked, b, a) == line_is_free(blocked, a, b)


def test_every_cell_of_a_blocked_grid_a_line_touches_is_found_exhaustively():
    # One blocked cell in the middle of a 7x7 grid, every pair of cells.
    blocked = np.zeros((7, 7), dtype=bool)
    blocked[3, 3] = True
    cells = [(r, c) for r in range(7) for c in range(7)]
    for a in cells:
        for b in cells:
            assert line_is_free(blocked, a, b) == (not touches(a, b, (3, 3))), (a, b)


def test_a_line_through_a_corner_counts_both_side_cells():
    blocked = grid("""
        .#
        ..
    """)
    assert not line_is_free(blocked, (0, 0), (1, 1))
    assert not line_is_free(blocked, (1, 1), (0, 0))
    assert line_is_free(blocked, (1, 0), (1, 1))


def test_a_shallow_line_is_traversed_exactly_not_sampled():
    # The segment from (0, 0) to (1, 9) crosses into row 1 between columns 4
    # and 5 (at t = 1/2); a blocked cell just beside that crossing is missed
    # by the segment, one on it is not.
    blocked = np.zeros((2, 10), dtype=bool)
    blocked[1, 3] = True
    assert line_is_free(blocked, (0, 0), (1, 9))
    blocked[1, 3] = False
    blocked[0, 5] = True  # the corner crossing at column boundary 5
    assert not line_is_free(blocked, (0, 0), (1, 9))


def test_a_line_from_or_to_a_blocked_cell_is_not_free():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[2, 2] = True
    assert not line_is_free(blocked, (0, 0), (2, 2))
    assert not line_is_free(blocked, (2, 2), (2, 2))
    assert line_is_free(blocked, (1, 1), (1, 1))


def path_case(draw_blocked):
    blocked, a, b = draw_blocked
    blocked = blocked.copy()
    blocked[a] = blocked[b] = False
    try:
        return blocked, astar(blocked, a, b)
    except NoPath:
        return blocked, None


@FAST
@given(grids(max_side=16))
def test_pruned_waypoints_keep_endpoints_and_every_leg_is_free(case):
    blocked, path = path_case(case)
    if path is None:
        return
    waypoints = prune(blocked, path.cells)
    assert waypoints.tolist()[0] == path.cells.tolist()[0]
    assert waypoints.tolist()[-1] == path.cells.tolist()[-1]
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        assert reference_line_is_free(blocked, tuple(a), tuple(b))
    # waypoints are path cells, in path order
    index = {tuple(c): i for i, c in enumerate(path.cells.tolist())}
    order = [index[tuple(w)] for w in waypoints.tolist()]
    assert order == sorted(order) and len(set(order)) == len(order)


@FAST
@given(grids(max_side=16), st.integers(0, 2**32 - 1))
def test_with_a_cost_layer_no_pruned_leg_costs_more_than_the_path_it_replaces(case, seed):
    blocked, _ = path_case(case)
    rng = np.random.default_rng(seed)
    cost = np.where(rng.random(blocked.shape) < 0.3, rng.choice([0.5, 2.0, 4.0], blocked.shape), 0.0)
    try:
        path = astar(blocked, *case[1:], cost=cost)
    except NoPath:
        return
    waypoints = prune(blocked, path.cells, cost)
    index = {tuple(c): i for i, c in enumerate(path.cells.tolist())}
    for a, b in zip(waypoints[:-1].tolist(), waypoints[1:].tolist()):
        assert reference_line_is_free(blocked, tuple(a), tuple(b))
        stretch = path.cells[index[tuple(a)]:index[tuple(b)] + 1].tolist()
        assert reference_leg_cost(cost, a, b) <= reference_path_cost(cost, stretch) + 1e-6


@FAST
@given(grids(max_side=16))
def test_a_zero_cost_layer_prunes_exactly_as_no_cost_layer(case):
    blocked, path = path_case(case)
    if path is None:
        return
    zeros = np.zeros(blocked.shape, dtype=np.float32)
    assert prune(blocked, path.cells, zeros).tolist() == prune(blocked, path.cells).tolist()


def test_a_path_starting_just_inside_a_slow_ring_is_not_cut_through_it():
    # Given a caution ring (cost 4: a fifth of cruise speed) and a drone just inside its edge,
    # whose cheapest path leaves the ring at once and goes round it
    rows = cols = 61
    r, c = np.mgrid[0:rows, 0:cols]
    cost = np.where(np.hypot(r - 30, c - 30) <= 20, 4.0, 0.0).astype(np.float32)
    blocked = np.zeros((rows, cols), dtype=bool)
    start, goal = (18, 15), (18, 45)
    assert cost[start] > 0 and cost[goal] > 0
    path = astar(blocked, start, goal, cost=cost)
    # When it is pruned with the cost layer
    waypoints = prune(blocked, path.cells, cost)
    # Then the legs cost no more than the path (no straight chord through the ring)
    assert reference_path_cost(cost, waypoints.tolist()) <= reference_path_cost(cost, path.cells.tolist()) + 1e-6
    assert reference_leg_cost(cost, start, goal) > reference_path_cost(cost, waypoints.tolist())
    assert len(waypoints) > 2


def test_an_open_field_path_prunes_to_its_two_ends():
    blocked = np.zeros((20, 30), dtype=bool)
    path = astar(blocked, (0, 0), (19, 29))
    assert prune(blocked, path.cells).tolist() == [[0, 0], [19, 29]]


def test_a_path_around_a_wall_keeps_a_waypoint_at_the_corner():
    blocked = grid("""
        ........
        ...#....
        ...#....
        ...#....
        ........
    """)
    path = astar(blocked, (2, 0), (2, 7))
    waypoints = prune(blocked, path.cells)
    assert len(waypoints) == 3
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        assert line_is_free(blocked, tuple(a), tuple(b))


def test_the_escape_part_of_a_path_is_kept_cell_by_cell():
    blocked = grid("""
        ###.......
        ###.......
        ###.......
        ..........
    """)
    path = astar(blocked, (0, 0), (0, 9))
    assert path.start_escaped
    waypoints = prune(blocked, path.cells).tolist()
    first_free = next(i for i, (r, c) in enumerate(path.cells) if not blocked[r, c])
    assert waypoints[: first_free + 1] == path.cells[: first_free + 1].tolist()
    assert waypoints[-1] == [0, 9]
    for a, b in zip(waypoints[first_free:-1], waypoints[first_free + 1:]):
        assert line_is_free(blocked, tuple(a), tuple(b))


def test_single_cell_and_empty_paths_are_returned_as_they_are():
    blocked = np.zeros((3, 3), dtype=bool)
    assert prune(blocked, np.array([[1, 1]])).tolist() == [[1, 1]]
    assert prune(blocked, np.empty((0, 2), dtype=np.int64)).shape == (0, 2)


@pytest.mark.parametrize("cells", [
    np.array([[0, 0], [0, 3]]),
    np.array([0, 1, 2]),
    np.array([[0.0, 0.0], [1.0, 1.0]]),
])
def test_bad_cell_paths_raise_invalid_input(cells):
    with pytest.raises(InvalidInput) as err:
        prune(np.zeros((3, 3), dtype=bool), cells)
    assert err.value.name == "cells"


def test_line_endpoints_outside_the_grid_raise_invalid_input():
    with pytest.raises(InvalidInput) as err:
        line_is_free(np.zeros((3, 3), dtype=bool), (0, 0), (3, 0))
    assert err.value.name == "b"
