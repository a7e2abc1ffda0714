"""The paper's planning (planner.classic, planner.paper_n): each animal blocks
the cross of n cells about the cell it stands in, n = 0 is classic A*, and
like classic it knows no keep-outs (no swept discs, no fence)."""

from dataclasses import replace

import numpy as np
import pytest

from companion.core.config import CompanionConfig
from companion.core.guard import AutopilotGuard
from companion.core.inflation import footprint_offsets
from companion.core.own_cells import paper_radius_cells
from tests.core.test_planner import ALT, EXACT, SPECIES, planner, vole

START, GOAL, ANIMAL = (0.5, 0.5, ALT), (0.5, 40.5, ALT), (0.5, 20.5)


def animal_cells(plan) -> set[tuple[int, int]]:
    """What the animals blocked: the plan's blocked cells minus those of the same plan with no animal."""
    empty = planner(replace(EXACT, classic=True)).plan(START, GOAL, []).blocked
    return {(int(r), int(c)) for r, c in np.argwhere(plan.blocked & ~empty)}


def test_paper_n_zero_plans_exactly_what_classic_plans():
    # Given the classic planner and the paper's with n = 0
    classic = planner(replace(EXACT, classic=True)).plan(START, GOAL, [vole(*ANIMAL)])
    paper0 = planner(replace(EXACT, paper_n=0)).plan(START, GOAL, [vole(*ANIMAL)])

    # Then both block the same cells and fly the same path
    assert np.array_equal(paper0.blocked, classic.blocked)
    assert np.array_equal(paper0.cells, classic.cells)
    assert np.array_equal(paper0.waypoints_ned, classic.waypoints_ned)


@pytest.mark.parametrize("n", [1, 2])
def test_paper_n_blocks_the_cross_of_n_cells_about_the_animals_cell_and_nothing_is_swept(n):
    # When the paper's planner with n plans past a walking vole (its walk is not predicted)
    plan = planner(replace(EXACT, paper_n=n)).plan(START, GOAL, [vole(*ANIMAL, ve=1.0)])

    # Then the animal blocks its own cell and n cells up, down, left and right: 1 + 4n cells
    row, col = plan.grid.world_to_cell(*ANIMAL)
    assert animal_cells(plan) == {(row + dr, col + dc) for dr, dc in footprint_offsets(n, "cross")}
    assert len(animal_cells(plan)) == 1 + 4 * n
    assert plan.discs == ()
    # And the path goes round the cross, never through it
    assert not plan.blocked[plan.cells[:, 0], plan.cells[:, 1]].any()


def test_an_animal_just_off_the_window_blocks_what_of_its_cross_is_on_it():
    # Given an animal one cell beyond the window's southern edge, under the line
    p = planner(replace(EXACT, paper_n=2))
    grid = p.plan(START, GOAL, []).grid
    south = grid.origin_north_m - 0.5

    # When the paper's planner with n = 2 plans
    plan = p.plan(START, GOAL, [vole(south, 20.5)])

    # Then only the top of its cross reaches into the window: the two cells above it, rows 0 and 1
    col = plan.grid.world_to_cell(0.5, 20.5)[1]
    assert animal_cells(plan) == {(0, col), (1, col)}


@pytest.mark.parametrize("planner_keys,n,fence", [
    ({}, None, True),
    ({"classic": True}, 0, False),
    ({"paper_n": 0}, 0, False),
    ({"paper_n": 2}, 2, False),
])
def test_the_papers_planners_know_no_keep_outs_so_the_guard_writes_no_fence(planner_keys, n, fence):
    config = CompanionConfig(planner=replace(CompanionConfig().planner, **planner_keys))
    assert paper_radius_cells(config.planner) == n
    assert AutopilotGuard(config, SPECIES).cfg.fence is fence
