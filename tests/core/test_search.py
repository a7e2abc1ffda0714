"""companion.core.search.astar: optimal, legal, deterministic paths and typed failures."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path as FsPath

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.core import search
from companion.core.errors import GoalBlocked, InvalidInput, NoPath, StartBlocked
from companion.core.search import astar, escape
from tests.core import reference_search as ref
from tests.shared_data import MOVINGAI

ARENA = MOVINGAI

FAST = settings(max_examples=120, deadline=None)


def grid(picture: str) -> np.ndarray:
    """ASCII art to a blocked array: '#' blocked, anything else free; the
    first line is row 0."""
    lines = [line.strip() for line in picture.strip().splitlines()]
    return np.array([[ch == "#" for ch in line] for line in lines], dtype=bool)


@st.composite
def maps(draw, max_side=12, with_cost=False):
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((rows, cols)) < density
    start = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    goal = (draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1)))
    blocked[start] = blocked[goal] = False
    cost = None
    if with_cost:
        cost = np.where(rng.random((rows, cols)) < 0.3, rng.random((rows, cols)) * 3.0, 0.0)
    return blocked, start, goal, cost


def assert_legal(blocked: np.ndarray, cells: np.ndarray) -> None:
    """Every step is one 8-neighbour move into a free cell and cuts no corner."""
    for (r0, c0), (r1, c1) in zip(cells[:-1], cells[1:]):
        dr, dc = r1 - r0, c1 - c0
        assert max(abs(dr), abs(dc)) == 1, f"not a neighbour move: {(r0, c0)} -> {(r1, c1)}"
        assert not blocked[r1, c1], f"steps into blocked cell {(r1, c1)}"
        if dr and dc:
            assert not blocked[r0 + dr, c0] and not blocked[r0, c0 + dc], \
                f"cuts a corner: {(r0, c0)} -> {(r1, c1)}"


def path_length(cells: np.ndarray, diag: float, cost=None) -> float:
    total = 0.0
    for (r0, c0), (r1, c1) in zip(cells[:-1], cells[1:]):
        step = diag if (r1 != r0 and c1 != c0) else 1.0
        total += ref.step_cost(step, cost, r1, c1)
    return total


# --- optimality and legality -------------------------------------------------

@FAST
@given(maps())
def test_octile_cost_is_the_optimal_cost_on_random_maps(case):
    # Given a random map and the cheapest cost Dijkstra finds on it
    blocked, start, goal, _ = case
    best = ref.dijkstra(blocked.tolist(), start).get(goal)

    # When there is none, A* says there is no path
    if best is None:
        with pytest.raises(NoPath):
            astar(blocked, start, goal)
        return

    # When there is one, A* finds a legal path from start to goal of exactly that cost, nothing escaped or replaced
    path = astar(blocked, start, goal)
    assert path.cost == pytest.approx(best, rel=1e-12)
    assert_legal(blocked, path.cells)
    assert path_length(path.cells, math.sqrt(2)) == pytest.approx(path.cost, rel=1e-12)
    assert tuple(path.cells[0]) == start and tuple(path.cells[-1]) == goal == path.goal
    assert not path.start_escaped and not path.goal_substituted


@FAST
@given(maps(), st.sampled_from(["octile", "paper"]))
def test_path_is_exactly_the_reference_astar_including_tie_breaks(case, mode):
    # Given a random map and the path the reference A* finds on it, in either mode
    blocked, start, goal, _ = case
    diag, kind = ref.MODES[mode]
    want = ref.astar(blocked.tolist(), start, goal, diag, kind)

    # When the reference finds none, neither does this A*
    if want is None:
        with pytest.raises(NoPath):
            astar(blocked, start, goal, mode=mode)
        return

    # When it finds one, this A* finds the same cells at the same cost, expanding the same nodes
    got = astar(blocked, start, goal, mode=mode)
    assert [tuple(c) for c in got.cells.tolist()] == want.cells
    assert got.cost == want.cost
    assert got.expanded == want.expanded


@FAST
@given(maps(with_cost=True))
def test_cost_layer_paths_are_optimal_under_the_layer_and_match_the_reference(case):
    # Given a random map with a cost layer, and the reference A* and Dijkstra on it
    blocked, start, goal, cost = case
    want = ref.astar(blocked.tolist(), start, goal, cost=cost)
    best = ref.dijkstra(blocked.tolist(), start, cost=cost).get(goal)

    # When there is no path, A* says so
    if want is None:
        assert best is None
        with pytest.raises(NoPath):
            astar(blocked, start, goal, cost=cost)
        return

    # When there is one, A* finds the reference's path, optimal under the layer
    got = astar(blocked, start, goal, cost=cost)
    assert got.cost == pytest.approx(best, rel=1e-12)
    assert got.cost == want.cost
    assert [tuple(c) for c in got.cells.tolist()] == want.cells
    assert path_length(got.cells, math.sqrt(2), cost) == pytest.approx(got.cost, rel=1e-12)


def test_cost_layer_keeps_extra_distance_when_the_detour_is_cheap():
    # Given an animal's hard keep-out and an expensive band around it
    blocked = np.zeros((9, 15), dtype=bool)
    blocked[4, 7] = True  # an animal's hard keep-out
    band = np.zeros(blocked.shape)
    band[2:7, 5:10] = 5.0  # expensive decay band around it

    # When paths are planned with and without the band
    plain = astar(blocked, (4, 0), (4, 14))
    banded = astar(blocked, (4, 0), (4, 14), cost=band)

    # Then the plain path crosses the band, and the banded path goes round it at the price it says
    assert any(band[r, c] > 0 for r, c in plain.cells)
    assert not any(band[r, c] > 0 for r, c in banded.cells)
    assert banded.cost == pytest.approx(path_length(banded.cells, math.sqrt(2), band))


def test_no_inflation_is_classic_astar_on_the_papers_grid():
    # Given the paper's grid with n = 0: the animals are single blocked cells, nothing else changes
    blocked = grid("""
        ..............
        ..............
        ......#.......
        ......#...#...
        ......#..#....
        ......#.......
        ..............
        .........#....
        ..............
        ..............
    """)

    # When A* searches it in either mode
    for mode in ("octile", "paper"):
        diag, kind = ref.MODES[mode]
        want = ref.astar(blocked.tolist(), (4, 3), (5, 10), diag, kind)
        got = astar(blocked, (4, 3), (5, 10), mode=mode)

        # Then it finds the reference A*'s path at the same cost
        assert [tuple(c) for c in got.cells.tolist()] == want.cells
        assert got.cost == want.cost


def test_paper_mode_uses_diagonal_cost_1_4():
    # Given an open grid
    blocked = np.zeros((5, 5), dtype=bool)

    # Then paper mode pays 1.4 for a diagonal step, octile sqrt(2)
    assert astar(blocked, (0, 0), (4, 4), mode="paper").cost == pytest.approx(4 * 1.4)
    assert astar(blocked, (0, 0), (4, 4)).cost == pytest.approx(4 * math.sqrt(2))


def test_paper_mode_manhattan_heuristic_can_miss_the_optimum():
    # Given 200 random maps. The Manhattan heuristic overestimates diagonal distances, so paper mode
    # may return a longer path than the optimum; octile never does
    rng = np.random.default_rng(7)
    worse = 0

    # When paper mode searches each
    for _ in range(200):
        blocked = rng.random((12, 12)) < 0.3
        blocked[0, 0] = blocked[11, 11] = False
        best = ref.dijkstra(blocked.tolist(), (0, 0), diag=1.4).get((11, 11))
        if best is None:
            continue
        paper = astar(blocked, (0, 0), (11, 11), mode="paper")

        # Then it is never better than the optimum, and on some maps worse
        assert paper.cost >= best - 1e-9
        worse += paper.cost > best + 1e-9
    assert worse > 0


def test_a_diagonal_gap_between_two_corner_touching_cells_is_not_taken():
    # Given two blocked cells touching only at their corners
    blocked = grid("""
        ....
        .#..
        ..#.
        ....
    """)

    # When A* searches between the cells beside them
    path = astar(blocked, (2, 1), (1, 2))

    # Then it goes around, not through the diagonal gap
    assert_legal(blocked, path.cells)
    assert path.cost == pytest.approx(6.0)  # around, not sqrt(2) through the gap


def test_start_equal_to_goal_is_a_one_cell_path():
    # When start and goal are the same cell
    path = astar(np.zeros((3, 3), dtype=bool), (1, 1), (1, 1))

    # Then the path is that one cell, at no cost
    assert path.cells.tolist() == [[1, 1]]
    assert path.cost == 0.0 and path.goal == (1, 1)


def test_same_input_gives_the_same_path_and_the_cells_are_read_only():
    # Given a random 40 x 40 map
    rng = np.random.default_rng(3)
    blocked = rng.random((40, 40)) < 0.15
    blocked[0, 0] = blocked[39, 39] = False

    # When A* searches it twice
    a = astar(blocked, (0, 0), (39, 39))
    b = astar(blocked, (0, 0), (39, 39))

    # Then both paths are the same, and their cells cannot be changed
    assert np.array_equal(a.cells, b.cells) and a.cost == b.cost and a.expanded == b.expanded
    with pytest.raises(ValueError):
        a.cells[0, 0] = 5


def test_non_contiguous_grid_views_are_accepted():
    # Given a strided view of a random map
    rng = np.random.default_rng(4)
    big = rng.random((30, 30)) < 0.2
    view = big[::2, ::2]
    view[0, 0] = view[-1, -1] = False

    # When A* searches the view, or its transpose
    want = astar(np.ascontiguousarray(view), (0, 0), (14, 14))

    # Then it finds what it finds on a copy laid out in order
    assert astar(view, (0, 0), (14, 14)).cost == want.cost
    assert astar(view.T, (0, 0), (14, 14)).cost == pytest.approx(want.cost)


def test_numpy_integers_are_accepted_as_cells():
    # When cells are given as numpy integers
    blocked = np.zeros((4, 4), dtype=bool)
    path = astar(blocked, np.array([0, 0]), (np.int64(3), np.int32(3)))

    # Then they are taken as cells
    assert path.goal == (3, 3)


# --- awkward cases -------------------------------------------------------------

def test_start_inside_a_zone_leads_out_along_the_shortest_way_then_to_the_goal():
    # Given a start inside a zone
    blocked = grid("""
        ..........
        .#####....
        .#####....
        .#####....
        ..........
    """)

    # When A* plans to a free goal
    path = astar(blocked, (2, 2), (2, 9))

    # Then the path starts in the zone and ends at the goal, having escaped
    assert path.start_escaped and not path.goal_substituted
    assert tuple(path.cells[0]) == (2, 2) and tuple(path.cells[-1]) == (2, 9)

    # And it leads out through blocked cells to the nearest free cell ...
    first_free = next(i for i, (r, c) in enumerate(path.cells) if not blocked[r, c])
    exit_cell, exit_cost = ref.escape_cell(blocked.tolist(), (2, 2))
    assert tuple(path.cells[first_free]) == exit_cell
    assert path_length(path.cells[: first_free + 1], math.sqrt(2)) == pytest.approx(exit_cost)

    # ... and from there takes the optimal legal path
    assert_legal(blocked, path.cells[first_free:])
    rest = ref.dijkstra(blocked.tolist(), exit_cell)[(2, 9)]
    assert path.cost == pytest.approx(exit_cost + rest)
    assert all(blocked[r, c] for r, c in path.cells[:first_free])


def test_an_escape_cost_turns_the_way_out_and_escape_alone_stops_at_the_exit():
    # Given a start in the middle of a zone with two equally near ways out, west and east
    blocked = grid("""
        .#######.
        .#######.
        .#######.
        .#######.
        .#######.
    """)
    start = (2, 4)
    assert escape(blocked, start).goal in ((2, 0), (2, 8))

    # When the way out is priced higher in the west (another animal's caution ring there)
    priced = np.zeros(blocked.shape)
    priced[:, :3] = 5.0
    out = escape(blocked, start, cost=priced)
    via = astar(blocked, start, (0, 8), escape_cost=priced)

    # Then the way out goes east, ends at its exit cell, and A* takes the same way out
    assert out.goal == (2, 8) and out.start_escaped and out.goal_substituted
    assert tuple(out.cells[0]) == start and tuple(out.cells[-1]) == (2, 8)
    assert all(blocked[r, c] for r, c in out.cells[:-1])
    assert (2, 8) in [tuple(c) for c in via.cells]

    # And a free start is its own way out
    assert escape(blocked, (0, 0)).cells.tolist() == [[0, 0]]


@FAST
@given(maps(max_side=10))
def test_escape_reaches_the_reference_exit_cell_on_random_maps(case):
    # Given a random map whose start is blocked
    blocked, start, goal, _ = case
    blocked = blocked.copy()
    blocked[start] = True

    # When there is no free cell to escape to, A* says the start is blocked
    exit_ = ref.escape_cell(blocked.tolist(), start)
    if exit_ is None:
        with pytest.raises(StartBlocked):
            astar(blocked, start, goal)
        return

    # When the goal cannot be reached from the exit, there is no path
    try:
        path = astar(blocked, start, goal)
    except NoPath:
        assert goal not in ref.dijkstra(blocked.tolist(), exit_[0])
        return

    # When it can, the path escapes through the exit the reference finds
    first_free = next(i for i, (r, c) in enumerate(path.cells) if not blocked[r, c])
    assert tuple(path.cells[first_free]) == exit_[0]
    assert path.start_escaped


def test_goal_inside_alert_zone_stops_at_nearest_safe_cell():
    # Given a goal inside an alert zone
    blocked = grid("""
        ..........
        ......###.
        ......###.
        ......###.
        ..........
    """)

    # When A* plans to it
    path = astar(blocked, (2, 0), (2, 7))

    # Then it stops at the nearest free cell, along a legal path
    assert path.goal_substituted and not path.start_escaped
    assert path.goal == (2, 5)  # distance 2, the only free cell that close
    assert tuple(path.cells[-1]) == path.goal
    assert_legal(blocked, path.cells)
    assert path.cost == pytest.approx(5.0)


def test_goal_substitute_ties_break_on_path_cost_then_row_major():
    # Given a blocked goal (2, 2), whose four free cells at distance sqrt(2) tie
    blocked = grid("""
        .....
        ..#..
        .###.
        ..#..
        .....
    """)

    # When A* plans to it from (0, 0)
    # Then the substitute is the nearest by path cost, (1, 1)
    assert astar(blocked, (0, 0), (2, 2)).goal == (1, 1)

    # And from the middle of the bottom edge, (3, 1) and (3, 3) tie on cost: row-major wins
    assert astar(blocked, (4, 2), (2, 2)).goal == (3, 1)


@FAST
@given(maps(max_side=10))
def test_goal_substitute_is_the_reference_nearest_reachable_cell(case):
    # Given a random map whose goal is blocked
    blocked, start, goal, _ = case
    blocked = blocked.copy()
    blocked[goal] = True
    if start == goal:
        return

    # When A* plans to it
    path = astar(blocked, start, goal)

    # Then it stops at the reachable cell the reference finds nearest, along a legal path
    assert path.goal == ref.nearest_reachable(blocked.tolist(), start, goal)
    assert path.goal_substituted
    assert_legal(blocked, path.cells)


@FAST
@given(maps(max_side=10, with_cost=True), st.booleans())
def test_goal_substitute_kernel_matches_the_reference_flood_with_a_cost_layer(case, priced):
    # Given a random map whose goal is blocked, with a cost layer or none; four blocked cells
    # around the goal make ties in distance common
    blocked, start, goal, cost = case
    blocked = blocked.copy()
    for dr, dc in ((0, 0), (0, 1), (1, 0), (-1, 0), (0, -1)):
        r, c = goal[0] + dr, goal[1] + dc
        if 0 <= r < blocked.shape[0] and 0 <= c < blocked.shape[1] and (r, c) != start:
            blocked[r, c] = True
    if start == goal or blocked[start]:
        return
    cost = cost if priced else None
    rows, cols = blocked.shape

    # When the kernel looks for the substitute
    cell, counted = search._astar.nearest(blocked, cost, rows, cols, start[0] * cols + start[1],
                                          goal[0] * cols + goal[1], math.sqrt(2))

    # Then it is the reference's nearest reachable cell (ties: path cost, then row-major), and
    # it counts every cell reachable from the start
    reachable = ref.dijkstra(blocked.tolist(), start, cost=None if cost is None else cost.tolist())
    assert divmod(cell, cols) == ref.nearest_reachable(blocked.tolist(), start, goal,
                                                       cost=None if cost is None else cost.tolist())
    assert counted == len(reachable)


def test_goal_free_but_walled_off_raises_no_path():
    # Given a free goal behind a wall
    blocked = grid("""
        ..#...
        ..#...
        ..#...
    """)

    # When A* plans to it
    # Then there is no path, and the error names start and goal
    with pytest.raises(NoPath) as err:
        astar(blocked, (0, 0), (1, 5))
    assert err.value.start == (0, 0) and err.value.goal == (1, 5)


def test_blocked_start_or_goal_raise_typed_errors_when_escape_is_off():
    # Given a blocked start and a blocked goal, with escape off
    blocked = grid("""
        #...
        ...#
    """)

    # Then planning from the start or to the goal fails, naming which
    with pytest.raises(StartBlocked):
        astar(blocked, (0, 0), (1, 0), escape=False)
    with pytest.raises(GoalBlocked):
        astar(blocked, (1, 0), (1, 3), escape=False)


def test_a_grid_without_free_cells_raises_start_blocked():
    with pytest.raises(StartBlocked):
        astar(np.ones((3, 3), dtype=bool), (1, 1), (0, 0))


def test_start_and_goal_both_blocked_escape_then_substitute():
    # Given a start and a goal both in zones
    blocked = grid("""
        ##.....##
        ##.....##
    """)

    # When A* plans between them
    path = astar(blocked, (0, 0), (1, 8))

    # Then the path escapes the one and stops short of the other
    assert path.start_escaped and path.goal_substituted
    assert tuple(path.cells[0]) == (0, 0) and path.goal == (1, 6)


# --- bad input -----------------------------------------------------------------

@pytest.mark.parametrize("start, goal, name", [
    ((5, 0), (0, 0), "start"),
    ((0, -1), (0, 0), "start"),
    ((0, 0), (0, 4), "goal"),
    ((float("nan"), 0), (0, 0), "start"),
    ((0.5, 0), (0, 0), "start"),
    ((0, 0), (1.0, 1), "goal"),
    ((True, 0), (0, 0), "start"),
    ((0, 0, 0), (0, 0), "start"),
    (None, (0, 0), "start"),
    ((0, 0), "ab", "goal"),
])
def test_bad_cells_raise_invalid_input_naming_the_argument(start, goal, name):
    with pytest.raises(InvalidInput) as err:
        astar(np.zeros((3, 4), dtype=bool), start, goal)
    assert err.value.name == name
    assert repr(err.value.value) in str(err.value) or err.value.value is None


@pytest.mark.parametrize("blocked", [
    np.zeros((3, 3), dtype=np.int64),
    np.zeros((3, 3), dtype=float),
    np.zeros((3, 3, 1), dtype=bool),
    np.zeros(9, dtype=bool),
    np.zeros((0, 3), dtype=bool),
    [[False, False], [False, False]],
])
def test_bad_grids_raise_invalid_input_naming_blocked(blocked):
    with pytest.raises(InvalidInput) as err:
        astar(blocked, (0, 0), (0, 1))
    assert err.value.name == "blocked"


def test_a_grid_beyond_the_kernels_cell_index_raises_invalid_input():
    # a zero-stride view: 2.5e9 cells without the memory
    huge = np.lib.stride_tricks.as_strided(np.zeros(1, dtype=bool), shape=(50_000, 50_000),
                                           strides=(0, 0))
    with pytest.raises(InvalidInput) as err:
        astar(huge, (0, 0), (1, 1))
    assert err.value.name == "blocked"


@pytest.mark.parametrize("cost, fragment", [
    (np.zeros((3, 4)), "shape"),
    (np.full((3, 3), -0.5), "-0.5"),
    (np.array([[0.0, np.nan, 0.0]] * 3), "nan"),
    (np.array([[0.0, 0.0, np.inf]] * 3), "inf"),
    (np.zeros((3, 3), dtype=complex), "dtype"),
    ([[0.0] * 3] * 3, "list"),
])
def test_bad_cost_layers_raise_invalid_input_naming_the_value(cost, fragment):
    with pytest.raises(InvalidInput) as err:
        astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), cost=cost)
    assert err.value.name == "cost"
    assert fragment in str(err.value)


def test_unknown_mode_raises_invalid_input():
    with pytest.raises(InvalidInput) as err:
        astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), mode="manhattan")
    assert err.value.name == "mode"


def test_integer_cost_layers_are_accepted():
    cost = np.zeros((3, 3), dtype=np.int32)
    assert astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), cost=cost).cost == pytest.approx(2 * math.sqrt(2))


# --- the MovingAI arena benchmark -----------------------------------------------

def read_map(path: FsPath) -> np.ndarray:
    lines = path.read_text().splitlines()
    height = int(lines[1].split()[1])
    rows = lines[4:4 + height]
    return np.array([[ch not in ".GS" for ch in row] for row in rows], dtype=bool)


def test_all_movingai_arena_problems_solve_at_the_optimal_length():
    # Given the 130 MovingAI arena problems
    blocked = read_map(ARENA / "arena.map")
    problems = [line.split("\t") for line in (ARENA / "arena.map.scen").read_text().splitlines()[1:]]
    assert len(problems) == 130

    # When A* solves each
    for p in problems:
        sx, sy, gx, gy = map(int, p[4:8])
        path = astar(blocked, (sy, sx), (gy, gx))  # MovingAI x = column, y = row

        # Then each path is legal and of the benchmark's optimal length
        assert path.cost == pytest.approx(float(p[8]), rel=1e-6), p
        assert_legal(blocked, path.cells)



def test_movingai_arena_paths_are_exactly_the_reference_astar():
    # Given the MovingAI arena: longer searches than the random maps, where the open list grows past the
    # kernel's short front and overflows into its heap
    blocked = read_map(ARENA / "arena.map")
    grid_list = blocked.tolist()

    # When A* and the reference solve each problem
    for line in (ARENA / "arena.map.scen").read_text().splitlines()[1:]:
        sx, sy, gx, gy = map(int, line.split("\t")[4:8])
        want = ref.astar(grid_list, (sy, sx), (gy, gx))
        got = astar(blocked, (sy, sx), (gy, gx))

        # Then they find the same cells at the same cost, expanding the same nodes
        assert (got.cost, got.expanded) == (want.cost, want.expanded), line
        assert [tuple(c) for c in got.cells.tolist()] == want.cells, line


@settings(max_examples=25, deadline=None)
@given(maps(max_side=48))
def test_larger_random_maps_match_the_reference_astar(case):
    # Given a random map up to 48 x 48, and the reference A*'s path on it
    blocked, start, goal, _ = case
    want = ref.astar(blocked.tolist(), start, goal)
    if want is None:
        return

    # When A* searches it
    got = astar(blocked, start, goal)

    # Then it finds the same cells at the same cost, expanding the same nodes
    assert (got.cost, got.expanded) == (want.cost, want.expanded)
    assert [tuple(c) for c in got.cells.tolist()] == want.cells


# --- the guide (guided=True) ----------------------------------------------------------

@contextlib.contextmanager
def guide_shift(shift):
    """Squares of 2**shift cells: small maps need small squares to give the guide a say."""
    saved = search.GUIDE_SHIFT
    search.GUIDE_SHIFT = shift
    try:
        yield
    finally:
        search.GUIDE_SHIFT = saved


@st.composite
def walled_maps(draw, max_side=40):
    """Maps the guide has something to say about: thick walls, caution-ring-like
    discs of one cost each, a sprinkle of single blocked cells."""
    rows = draw(st.integers(4, max_side))
    cols = draw(st.integers(4, max_side))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = np.zeros((rows, cols), dtype=bool)
    for _ in range(rng.integers(1, 5)):
        r0, c0 = rng.integers(0, rows), rng.integers(0, cols)
        blocked[r0:r0 + rng.integers(2, 15), c0:c0 + rng.integers(2, 15)] = True
    blocked |= rng.random((rows, cols)) < draw(st.sampled_from([0.0, 0.05]))
    start = (int(rng.integers(rows)), int(rng.integers(cols)))
    goal = (int(rng.integers(rows)), int(rng.integers(cols)))
    blocked[start] = blocked[goal] = False
    layer = draw(st.sampled_from([None, np.float64, np.float32]))
    cost = None
    if layer is not None:
        rr, cc = np.indices((rows, cols))
        cost = np.zeros((rows, cols), dtype=layer)
        for _ in range(rng.integers(1, 4)):
            r0, c0, radius = rng.integers(0, rows), rng.integers(0, cols), rng.integers(2, 12)
            cost[(rr - r0) ** 2 + (cc - c0) ** 2 <= radius * radius] = rng.choice([0.5, 2.5714285, 6.0])
    return blocked, start, goal, cost


def legal_moves(blocked, r, c):
    """(row, col, length) of every legal move out of free cell (r, c)."""
    return ref.moves(blocked.tolist(), r, c, math.sqrt(2))


@settings(max_examples=150, deadline=None)
@given(walled_maps(), st.sampled_from([1, 2, 3, 4]))
def test_guided_paths_are_optimal_and_exactly_the_reference_guided_astar(case, shift):
    # Given a map with walls and cost discs, the reference guided A* and Dijkstra on it
    blocked, start, goal, cost = case
    want = ref.astar(blocked.tolist(), start, goal, kind="guided", cost=cost, shift=shift)
    best = ref.dijkstra(blocked.tolist(), start, cost=cost).get(goal)

    with guide_shift(shift):
        # When there is no path, the guided A* says so
        if best is None:
            assert want is None
            with pytest.raises(NoPath):
                astar(blocked, start, goal, cost=cost, guided=True)
            return

        # When there is one, it finds the reference's cells, expanding the same nodes, at the optimal cost
        got = astar(blocked, start, goal, cost=cost, guided=True)
    assert [tuple(c) for c in got.cells.tolist()] == want.cells
    assert (got.cost, got.expanded) == (want.cost, want.expanded)
    assert got.cost == pytest.approx(best, rel=1e-12)
    assert_legal(blocked, got.cells)


@settings(max_examples=60, deadline=None)
@given(walled_maps(max_side=32), st.sampled_from([1, 2, 3, 4]))
def test_the_guide_is_consistent_on_every_legal_move_and_zero_at_the_goal(case, shift):
    # Given the guide of a map with walls and cost discs
    blocked, _, goal, cost = case
    guide = ref.Guide(blocked.tolist(), cost, goal, shift=shift)
    reach = ref.dijkstra(blocked.tolist(), goal, cost=cost)   # moves are reversible: who can reach the goal

    def h(r, c):
        return ref.heuristic("guided", r, c, goal, math.sqrt(2), guide)

    # Then h(goal) is 0, and no legal move lowers h by more than the move costs (so A* stays optimal),
    # but by the rounding the plain octile heuristic has too (a few ulps)
    assert guide.active and h(*goal) == 0.0
    rows, cols = blocked.shape
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            if h(r, c) == math.inf:   # a cell the guide cuts off really cannot reach the goal
                assert (r, c) not in reach
                continue
            for nr, nc, length in legal_moves(blocked, r, c):
                step = ref.step_cost(length, cost, nr, nc)
                assert h(r, c) - h(nr, nc) <= step + 1e-12 * h(r, c), ((r, c), (nr, nc))


def test_a_square_centre_exists_for_every_set_of_lipschitz_corners():
    # Given 20000 random corner values that change by at most B W along a side and sqrt(2) B W
    # along a diagonal, some at the extremes
    rng = np.random.default_rng(11)
    worst = -math.inf
    for k in range(20000):
        b, c = rng.uniform(-1, 1, 2)
        if abs(b - c) > math.sqrt(2):
            continue
        lo_d, hi_d = max(b - 1, c - 1, -math.sqrt(2)), min(b + 1, c + 1, math.sqrt(2))
        if lo_d > hi_d:
            continue
        d = (lo_d, hi_d)[k % 2] if k % 3 == 0 else rng.uniform(lo_d, hi_d)

        # When the centre's interval is computed
        lo, hi = ref.centre_interval(0.0, b, c, d, 1.0)

        # Then it is never empty but by rounding
        worst = max(worst, lo - hi)
    assert worst <= 1e-12


def test_the_guided_search_floods_less_than_half_the_pocket_the_goal_lies_behind():
    # Given a drone at the mouth of a walled pocket, and its goal just behind the pocket's back wall
    # (walls 24 cells thick, three of the guide's squares of 8 cells: it sees walls that fill a square
    # and the cell around it)
    blocked = np.zeros((200, 200), dtype=bool)
    blocked[20:180, 40:64] = True      # back wall
    blocked[20:44, 64:190] = True      # side walls
    blocked[156:180, 64:190] = True
    start, goal = (100, 180), (100, 20)

    # When planned with the plain and the guided heuristic
    plain = astar(blocked, start, goal)
    with guide_shift(3):
        guided = astar(blocked, start, goal, guided=True)

    # Then both are optimal, and the guided one expands a fraction of the cells
    assert guided.cost == pytest.approx(plain.cost, rel=1e-12)
    assert guided.expanded < 0.5 * plain.expanded


def test_the_guided_search_knows_a_caution_ring_costs_more_than_its_width():
    # Given a ring of slow flight (2.57 extra per metre) around a keep-out between start and goal,
    # guided on squares of 8 cells
    rr, cc = np.indices((200, 200))
    d2 = (rr - 100) ** 2 + (cc - 100) ** 2
    blocked = d2 <= 30 ** 2
    cost = np.where(d2 <= 80 ** 2, 2.5714285, 0.0).astype(np.float32)
    start, goal = (100, 5), (100, 195)

    # When planned with the plain and the guided heuristic
    plain = astar(blocked, start, goal, cost=cost)
    with guide_shift(3):
        guided = astar(blocked, start, goal, cost=cost, guided=True)

    # Then both are optimal under the layer, and the guided one expands fewer cells
    assert guided.cost == pytest.approx(plain.cost, rel=1e-12)
    assert guided.expanded < 0.7 * plain.expanded


def test_a_start_the_guide_cuts_off_from_the_goal_is_no_path_without_a_search():
    # Given a start walled in by a wall 32 cells thick, four of the guide's squares
    blocked = np.zeros((80, 80), dtype=bool)
    blocked[4:76, 4:76] = True
    blocked[36:44, 36:44] = False
    # When it plans to a goal outside, guided
    with pytest.raises(NoPath) as err:
        astar(blocked, (40, 40), (1, 1), guided=True)
    # Then there is no path, found before a single cell is expanded
    assert err.value.expanded == 0


def test_guided_movingai_arena_problems_solve_at_the_optimal_length():
    # Given the 130 MovingAI arena problems
    blocked = read_map(ARENA / "arena.map")
    for line in (ARENA / "arena.map.scen").read_text().splitlines()[1:]:
        f = line.split("\t")
        sx, sy, gx, gy = map(int, f[4:8])
        # When the guided A* solves each, Then at the benchmark's optimal length, along a legal path
        path = astar(blocked, (sy, sx), (gy, gx), guided=True)
        assert path.cost == pytest.approx(float(f[8]), rel=1e-6), line
        assert_legal(blocked, path.cells)


def test_the_guide_needs_the_octile_mode():
    with pytest.raises(InvalidInput) as err:
        astar(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), mode="paper", guided=True)
    assert err.value.name == "guided"


@pytest.mark.parametrize("guided", [False, True])
def test_a_float32_cost_layer_plans_exactly_as_the_same_values_in_float64(guided):
    # Given a cost layer in float32 and the same values in float64
    rng = np.random.default_rng(5)
    blocked = rng.random((60, 60)) < 0.2
    blocked[0, 0] = blocked[59, 59] = False
    layer = (rng.random((60, 60)) * 3.0).astype(np.float32)
    # When planned on each, Then the same cells, cost and expansions
    a = astar(blocked, (0, 0), (59, 59), cost=layer, guided=guided)
    b = astar(blocked, (0, 0), (59, 59), cost=layer.astype(np.float64), guided=guided)
    assert np.array_equal(a.cells, b.cells) and (a.cost, a.expanded) == (b.cost, b.expanded)
