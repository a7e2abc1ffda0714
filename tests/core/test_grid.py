import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from companion.core.errors import InvalidInput
from companion.core.grid import GridSpec

GRID = GridSpec(origin_north_m=-50.0, origin_east_m=20.0, cell_m=2.5, rows=40, cols=30)


def test_row_grows_north_and_col_grows_east():
    assert GRID.world_to_cell(-50.0, 20.0) == (0, 0)
    assert GRID.world_to_cell(-50.0 + 2.5, 20.0) == (1, 0)
    assert GRID.world_to_cell(-50.0, 20.0 + 2.5) == (0, 1)


@given(st.integers(0, 39), st.integers(0, 29))
def test_cell_centre_round_trips(row, col):
    north, east = GRID.cell_to_world(row, col)
    assert GRID.world_to_cell(north, east) == (row, col)


@given(st.floats(-50.0, 49.99), st.floats(20.0, 94.99))
def test_point_lies_inside_its_cell(north, east):
    row, col = GRID.world_to_cell(north, east)
    c_north, c_east = GRID.cell_to_world(row, col)
    assert abs(north - c_north) <= GRID.cell_m / 2 + 1e-9
    assert abs(east - c_east) <= GRID.cell_m / 2 + 1e-9


def test_vectorised_centres_match_scalar():
    cells = np.array([[0, 0], [3, 7], [39, 29]])
    assert np.allclose(GRID.cells_to_world(cells), [GRID.cell_to_world(r, c) for r, c in cells])


@pytest.mark.parametrize("point", [(50.0, 30.0), (-50.1, 30.0), (0.0, 95.0), (math.nan, 30.0)])
def test_point_off_grid_or_nan_is_a_typed_error_naming_it(point):
    with pytest.raises(InvalidInput, match="point"):
        GRID.world_to_cell(*point)


@pytest.mark.parametrize("kwargs", [dict(cell_m=0.0), dict(rows=0), dict(cols=2.5), dict(origin_north_m=math.inf)])
def test_bad_geometry_is_rejected(kwargs):
    base = dict(origin_north_m=0.0, origin_east_m=0.0, cell_m=1.0, rows=4, cols=4)
    with pytest.raises(InvalidInput):
        GridSpec(**{**base, **kwargs})


def test_centered_grid_has_its_centre_at_the_point():
    grid = GridSpec.centered(100.0, -40.0, 200.0, 300.0, 1.0)
    assert grid.shape == (200, 300)
    assert grid.world_to_cell(100.0, -40.0) == (100, 150)
