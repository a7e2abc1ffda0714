"""The paper reproduction: its map, its expansion rule, its figures and table."""

import itertools

import numpy as np
import pytest
from PIL import Image

from companion.studies import paper
from companion.studies.plan_scenario import load_plan_scenario
from companion.studies.plan_solver import solve


@pytest.fixture(scope="module")
def base():
    return load_plan_scenario(paper.PAPER_SCENARIO)


def test_the_map_is_the_papers_14_by_10_with_its_start_and_goal(base):
    assert (base.grid.cols, base.grid.rows) == (14, 10)
    # paper (x, y) = (3, 4) and (10, 5), 1-based, x east / y north
    assert base.start == (4 - 1, 3 - 1) and base.goal == (5 - 1, 10 - 1)


@pytest.mark.parametrize("n", [0, 1, 2])
def test_paper_model_expands_each_single_cell_animal_n_cells_up_down_left_right(base, n):
    # Given the paper's own model of the animals, expanded n cells
    (_, paper_model), _ = paper.variants(base, n)

    # When the paper's scenario is solved with it
    keepout = solve(paper_model).keepout
    expected = np.zeros_like(keepout)

    # Then each single-cell animal's keep-out is a cross of arms n cells up, down, left and right, and nothing more
    for animal in base.animals:
        r, c = animal.cell
        arms = {(r, c)} | {(r + k * dr, c + k * dc) for k in range(1, n + 1)
                           for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1))}
        assert len(arms) == 1 + 4 * n            # Figs. 5-6: 4 cells at n = 1, 8 at n = 2
        for cell in arms:
            expected[cell] = True
    assert (keepout == expected).all()


def test_n_0_1_2_give_different_routes_and_longer_ones(base):
    # When the paper's scenario is solved with its own model at n = 0, 1 and 2
    lengths, routes = [], []
    for n in (0, 1, 2):
        (_, paper_model), _ = paper.variants(base, n)
        r = solve(paper_model)

        # Then each reaches the goal from the start as given
        assert not r.path.goal_substituted and not r.path.start_escaped
        lengths.append(r.length_m)
        routes.append(tuple(map(tuple, r.cells.tolist())))

    # And each route is different, and longer as n grows
    assert lengths[0] < lengths[1] < lengths[2]
    assert len(set(routes)) == 3


def test_our_disk_model_keeps_n_cells_from_every_animal(base):
    # When the paper's scenario is solved with our disk model at n = 1 and 2
    for n in (1, 2):
        _, (_, ours) = paper.variants(base, n)
        r = solve(ours)

        # Then the path keeps more than n cells from every animal
        assert all(c.path_cells > n for c in r.clearances)


def test_median_uses_the_injected_timer(base):
    # Given a timer that ticks 0.5 s at each reading
    clock = itertools.count(0.0, 0.5)

    # Then the median over five runs is 0.5 s
    assert paper.median_seconds(base, 5, lambda: next(clock)) == pytest.approx(0.5)


def test_reproduce_writes_the_three_figures_and_the_table(tmp_path):
    # When the reproduction runs
    rows = paper.reproduce(tmp_path, runs=3)

    # Then it gives a row per n with the paper's own times
    assert [r.n for r in rows] == [0, 1, 2]
    assert [r.paper_s for r in rows] == [3.687, 4.566, 7.829]

    # And writes each figure as a PNG of two panels side by side
    for name in ("fig8_n0.png", "fig9_n1.png", "fig10_n2.png"):
        with Image.open(tmp_path / name) as img:
            assert img.format == "PNG" and img.width > img.height   # two panels side by side

    # And its table quotes the paper's times next to the measured ones
    text = paper.table(rows)
    for seconds in ("3.687", "4.566", "7.829"):
        assert seconds in text
    assert all(r.paper_model_s > 0 and r.our_model_s > 0 for r in rows)
