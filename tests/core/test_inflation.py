"""Inflation: the paper's cross, the diamond and the Euclidean disk; per-animal
stamping; the Nav2-style cost band; achieved clearance."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.core.errors import InvalidInput
from companion.core.inflation import (
    FOOTPRINTS,
    clearance_cells,
    cost_band,
    footprint_mask,
    footprint_offsets,
    inflate,
    paint,
    path_clearance,
    polyline_clearance,
    radius_to_cells,
    stamp,
)


def grid(text):
    """ASCII art: '#' blocked, '.' free; the first line is the top row as drawn."""
    return np.array([[ch == "#" for ch in line.strip()] for line in text.strip().splitlines()])


# --- radius -> cells ------------------------------------------------------------

def test_radius_to_cells_rounds_up():
    assert radius_to_cells(0, 1.0) == 0
    assert radius_to_cells(0.1, 1.0) == 1
    assert radius_to_cells(2.0, 1.0) == 2
    assert radius_to_cells(2.01, 1.0) == 3
    assert radius_to_cells(100, 2.5) == 40


def test_radius_to_cells_ignores_float_noise():
    assert radius_to_cells(0.3, 0.1) == 3          # 0.3 / 0.1 = 2.9999999999999996
    assert radius_to_cells(0.7, 0.1) == 7          # 0.7 / 0.1 = 6.999999999999999
    assert radius_to_cells(3 * 0.1 * 10, 1.0) == 3  # 3.0000000000000004


@pytest.mark.parametrize("radius, cell", [(-1, 1), (math.nan, 1), (1, 0), (1, -2), (math.inf, 1)])
def test_radius_to_cells_rejects_bad_numbers(radius, cell):
    with pytest.raises(InvalidInput):
        radius_to_cells(radius, cell)


# --- footprints -------------------------------------------------------------------

def test_cross_adds_4_cells_at_n1_and_8_at_n2_as_in_the_paper_figs_5_and_6():
    assert len(footprint_offsets(1, "cross")) - 1 == 4
    assert len(footprint_offsets(2, "cross")) - 1 == 8
    assert set(map(tuple, footprint_offsets(1, "cross"))) == {(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)}


def test_cross_n2_drawn():
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[2, 2] = True
    assert (inflate(blocked, 2, "cross") == grid("""
        ..#..
        ..#..
        #####
        ..#..
        ..#..""")).all()


def test_diamond_is_the_manhattan_ball():
    for n in range(6):
        offsets = footprint_offsets(n, "diamond")
        assert len(offsets) == 2 * n * n + 2 * n + 1
        assert (np.abs(offsets).sum(axis=1) <= n).all()


@pytest.mark.parametrize("n", range(0, 12))
def test_disk_is_exactly_the_cells_within_n_euclidean(n):
    offsets = {tuple(o) for o in footprint_offsets(n, "disk")}
    expected = {(dr, dc) for dr in range(-n, n + 1) for dc in range(-n, n + 1) if dr * dr + dc * dc <= n * n}
    assert offsets == expected


def test_footprints_nest_cross_in_diamond_in_disk():
    for n in range(8):
        cross, diamond, disk = (footprint_mask(n, f) for f in ("cross", "diamond", "disk"))
        assert (cross <= diamond).all() and (diamond <= disk).all()


def test_unknown_footprint_is_rejected():
    with pytest.raises(InvalidInput):
        footprint_offsets(2, "square")


# --- inflate ------------------------------------------------------------------------

def test_n0_returns_an_equal_copy():
    blocked = np.random.default_rng(0).random((9, 7)) < 0.3
    out = inflate(blocked, 0)
    assert (out == blocked).all() and out is not blocked
    out[0, 0] = not out[0, 0]
    assert out[0, 0] != blocked[0, 0]


def test_inflate_does_not_modify_its_input():
    blocked = np.zeros((6, 6), dtype=bool)
    blocked[3, 3] = True
    inflate(blocked, 2)
    assert blocked.sum() == 1


def test_inflation_is_clipped_at_the_grid_edge():
    blocked = np.zeros((4, 4), dtype=bool)
    blocked[0, 0] = True
    assert (inflate(blocked, 1, "cross") == grid("""
        ##..
        #...
        ....
        ....""")).all()
    assert inflate(blocked, 10, "disk").all()


@settings(max_examples=60, deadline=None)
@given(rows=st.integers(1, 30), cols=st.integers(1, 30), n=st.integers(0, 9),
       footprint=st.sampled_from(FOOTPRINTS), seed=st.integers(0, 2**32 - 1),
       density=st.sampled_from([0.01, 0.1, 0.5, 0.9]))
def test_inflate_equals_growing_every_blocked_cell_by_its_footprint(rows, cols, n, footprint, seed, density):
    # Large dense grids take the row-run path, sparse ones the stamping path: both
    # must equal the definition (every cell within the footprint of a blocked cell).
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows * 4, cols * 4)) < density
    R, C = blocked.shape
    padded = np.pad(blocked, n)
    expected = np.zeros_like(blocked)
    for dr, dc in footprint_offsets(n, footprint):   # out[r, c] |= blocked[r - dr, c - dc]
        expected |= padded[n - dr:n - dr + R, n - dc:n - dc + C]
    assert (inflate(blocked, n, footprint) == expected).all()


def test_inflate_equals_stamp_for_single_cells():
    for footprint in FOOTPRINTS:
        for n in (1, 3, 6):
            blocked = np.zeros((20, 20), dtype=bool)
            blocked[5, 14] = True
            assert (inflate(blocked, n, footprint) == stamp((20, 20), [(5, 14)], [n], footprint)).all()


@pytest.mark.parametrize("bad", [np.zeros((3, 3), dtype=int), np.zeros(5, dtype=bool), [[False]],
                                 np.zeros((2, 2, 2), dtype=bool)])
def test_inflate_rejects_wrong_shape_or_dtype(bad):
    with pytest.raises(InvalidInput):
        inflate(bad, 1)


@pytest.mark.parametrize("n", [-1, 1.5, True])
def test_inflate_rejects_non_integer_radius(n):
    with pytest.raises(InvalidInput):
        inflate(np.zeros((3, 3), dtype=bool), n)


# --- stamp --------------------------------------------------------------------------

def test_each_animal_gets_its_own_radius():
    out = stamp((30, 30), [(5, 5), (20, 20)], [1, 4])
    assert out[5, 6] and not out[5, 7]
    assert out[20, 24] and not out[20, 25]
    assert out.sum() == len(footprint_offsets(1)) + len(footprint_offsets(4))


def test_stamp_clips_animals_at_and_beyond_the_border():
    out = stamp((10, 10), [(0, 0), (-2, 5), (50, 50)], [2, 3, 2])
    assert out[0, 0] and out[2, 0] and out[0, 2] and not out[2, 2]
    assert out[0, 5] and out[1, 5] and not out[2, 5]   # centre 2 rows south of the grid
    assert out.sum() == 6 + (5 + 1)   # quarter disk; rows dr=2 (5 cells) and dr=3 (1 cell)


def test_stamp_ors_into_out():
    out = np.zeros((8, 8), dtype=bool)
    out[7, 7] = True
    result = stamp((8, 8), [(1, 1)], 1, out=out)
    assert result is out and out[7, 7] and out[1, 2]


def test_stamp_rejects_float_centres_and_mismatched_radii():
    with pytest.raises(InvalidInput):
        stamp((5, 5), [(1.5, 2.0)], [1])
    with pytest.raises(InvalidInput):
        stamp((5, 5), [(1, 2), (3, 3)], [1, 2, 3])


def masks_ored(shape, centers, radii, footprint):
    """The definition: each centre's footprint mask ORed in, clipped at the border."""
    rows, cols = shape
    out = np.zeros(shape, dtype=bool)
    for (r, c), n in zip(centers, radii):
        for dr, dc in footprint_offsets(n, footprint):
            if 0 <= r + dr < rows and 0 <= c + dc < cols:
                out[r + dr, c + dc] = True
    return out


@settings(max_examples=150, deadline=None)
@given(rows=st.integers(1, 25), cols=st.integers(1, 25), footprint=st.sampled_from(FOOTPRINTS),
       seed=st.integers(0, 2**32 - 1), count=st.integers(0, 8))
def test_stamp_and_paint_cover_exactly_the_union_of_the_footprints(rows, cols, footprint, seed, count):
    # Given overlapping animals of many radii, some off the grid, over cells already set
    rng = np.random.default_rng(seed)
    centers = np.column_stack((rng.integers(-12, rows + 12, count), rng.integers(-12, cols + 12, count)))
    radii = rng.integers(0, 12, count)
    before = rng.random((rows, cols)) < 0.1
    union = masks_ored((rows, cols), centers.tolist(), radii.tolist(), footprint)
    # When stamped, the blocked cells are the old ones plus the union
    assert (stamp((rows, cols), centers, radii, footprint, out=before.copy()) == (before | union)).all()
    # When painted, the union takes the value and every other cell keeps its own
    layer = rng.random((rows, cols)).astype(np.float32)
    expected = np.where(union, np.float32(2.5), layer)
    assert (paint(layer.copy(), centers, radii, 2.5, footprint) == expected).all()


def test_stamp_writes_through_a_non_contiguous_out():
    out = np.zeros((12, 24), dtype=bool)[:, ::2]
    stamp((12, 12), [(5, 5)], [3], out=out)
    assert out.sum() == len(footprint_offsets(3))


def test_paint_rejects_a_layer_that_is_not_float32_and_a_nan_value():
    with pytest.raises(InvalidInput):
        paint(np.zeros((4, 4)), [(1, 1)], [1], 1.0)
    with pytest.raises(InvalidInput):
        paint(np.zeros((4, 4), dtype=np.float32), [(1, 1)], [1], math.nan)


# --- cost band ----------------------------------------------------------------------

def test_cost_band_decays_from_weight_at_the_radius_to_zero_beyond_the_band():
    cost = cost_band((41, 41), [(20, 20)], [5], band_cells=10, weight=8.0)
    assert cost.dtype == np.float32
    assert cost[20, 25] == pytest.approx(8.0)          # at the hard radius
    assert cost[20, 20] == pytest.approx(8.0)          # inside
    assert cost[20, 26] < cost[20, 25]
    assert cost[20, 35] == pytest.approx(0.08, rel=1e-3)  # 1 % at the band edge
    assert cost[20, 36] == 0.0 and cost[0, 0] == 0.0
    ring = [cost[20, 25 + k] for k in range(11)]
    assert all(a > b for a, b in zip(ring, ring[1:]))  # strictly decreasing


def test_cost_band_takes_the_maximum_where_animals_overlap():
    both = cost_band((21, 41), [(10, 15), (10, 25)], [2, 2], band_cells=8, weight=1.0)
    one = cost_band((21, 41), [(10, 15)], [2], band_cells=8, weight=1.0)
    assert both[10, 20] == pytest.approx(one[10, 20])


def test_cost_band_off_is_all_zero():
    assert not cost_band((5, 5), [(2, 2)], [1], band_cells=0, weight=5).any()


# --- clearance ------------------------------------------------------------------------

def test_clearance_is_the_nearest_path_cell_per_animal():
    path = np.array([(0, 0), (0, 1), (1, 2), (2, 3)])
    got = clearance_cells(path, [(0, 5), (4, 3)])
    assert got == pytest.approx([math.hypot(2, 2), 2.0])


def test_polyline_clearance_measures_segments_not_just_vertices():
    points = np.array([(0.0, 0.0), (0.0, 10.0)])
    assert polyline_clearance(points, np.array([(3.0, 5.0)])) == pytest.approx([3.0])
    assert polyline_clearance(points, np.array([(0.0, 13.0)])) == pytest.approx([3.0])


def test_a_path_around_a_disk_keeps_the_radius():
    blocked = stamp((21, 21), [(10, 10)], [6])
    free = np.argwhere(~blocked)
    assert clearance_cells(free, [(10, 10)])[0] > 6


def test_path_clearance_reports_cells_and_metres():
    cells, metres = path_clearance(np.array([(0, 0), (0, 4)]), [(3, 4)], cell_m=2.5)
    assert cells == pytest.approx([3.0]) and metres == pytest.approx([7.5])
