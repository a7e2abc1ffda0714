"""The `companion plan --png` picture and the paper's panels: read at a glance
(metre axes, scale bar, north arrow, every animal named, a legend entry for
every kind of mark, the red keep-out rings included)."""

from pathlib import Path

import numpy as np
import pytest

from companion.reports import map_furniture, render
from companion.studies import paper
from companion.studies.plan_picture import RING_LABEL, plan_canvas
from companion.studies.plan_scenario import load_plan_scenario
from companion.studies.plan_solver import solve

PLANS = Path(__file__).resolve().parents[2] / "configs" / "plans"


@pytest.fixture(scope="module")
def savanna():
    return solve(load_plan_scenario(PLANS / "savanna.yaml"))


def test_the_plan_picture_has_metre_axes_a_scale_bar_and_a_north_arrow(savanna):
    # When the savanna plan is drawn
    canvas = plan_canvas(savanna)
    img = np.asarray(canvas.image()).astype(int)

    # Then it has metre ticks east along the bottom (0 .. 800 m) and north up the left (0 .. 600 m)
    north, east = canvas._ticks()
    assert east[0][0] == 0.0 and east[-1][0] == 800.0 and north[-1][0] == 600.0
    ox, oy = canvas._origin
    w, h = canvas.map_size_px
    assert (img[oy:oy + h, :ox - 2].sum(axis=2) < 3 * 160).sum() > 100        # north tick labels
    assert (img[oy + h + 2:oy + h + 40, ox:ox + w].sum(axis=2) < 3 * 160).sum() > 100   # east ones

    # And a scale bar and a north arrow on the map
    assert sorted(type(f).__name__ for f in canvas._furniture) == ["NorthArrow", "ScaleBar"]


def test_every_animal_is_named_with_its_species_and_its_ring_is_in_the_legend(savanna):
    # When the savanna plan is drawn
    canvas = plan_canvas(savanna)

    # Then each animal has its name and species row beside it
    assert [lb.text for lb in canvas._labels] == [
        "elephant cow (african_elephant)", "elephant calf (african_elephant)",
        "giraffe (giraffe_zebra_wildebeest)", "impala herd (impala_lechwe_tsessebe)"]
    for label, animal in zip(canvas._labels, savanna.scenario.animals):
        assert (label.x, label.y) == canvas.world_px(animal.north_m, animal.east_m)

    # And the legend has an entry for every kind of mark: layers, the red keep-out ring, path, points
    assert canvas.legend_labels == [
        "cost band", "keep-out (inflated)", "obstacle", "animal", RING_LABEL,
        f"path {savanna.length_m:.2f} m", f"waypoint legs {savanna.waypoint_length_m:.2f} m", "waypoints",
        "start", "goal"]


def test_the_keep_out_ring_is_drawn_red_at_the_animals_radius(savanna):
    # Given the giraffe, whose keep-out radius is drawn as a red ring
    giraffe = savanna.scenario.animals[2]
    canvas = plan_canvas(savanna, cell_px=2)
    img = canvas.image()
    ox, oy = canvas._origin

    # Then the ring's colour is on the circle due north of it, at its radius
    x, y = canvas.world_px(giraffe.north_m + giraffe.radius_m, giraffe.east_m)
    colours = {img.getpixel((int(x + ox), int(y + oy) + dy)) for dy in (-1, 0, 1)}
    assert render.CIRCLE in colours


def test_the_papers_panels_are_in_metres_of_one_metre_cells_with_the_animals_named():
    # When the paper's n = 1 figure is drawn with its own model
    (_, scenario), _ = paper.variants(load_plan_scenario(paper.PAPER_SCENARIO), 1)
    canvas = plan_canvas(solve(scenario), cell_px=36, tick_m=1.0)

    # Then its axes tick every metre over the 14 x 10 m map, it names A1 and A2 and rings them in the legend
    north, east = canvas._ticks()
    assert [n for n, _ in north] == [float(k) for k in range(11)]
    assert [e for e, _ in east] == [float(k) for k in range(15)]
    assert [lb.text for lb in canvas._labels] == ["A1", "A2"]
    assert RING_LABEL in canvas.legend_labels
    assert map_furniture.nice_floor(14 / 4) == canvas._scale_bar_px(canvas._furniture[0])[1]
