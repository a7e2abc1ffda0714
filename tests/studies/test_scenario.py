"""`companion plan` scenarios: the schema, its errors (file + key), and solving them (plan_solver)."""

from pathlib import Path

import numpy as np
import pytest

from companion.configfiles.reader import load_species
from companion.core.errors import ConfigError, NoPath
from companion.core.smoothing import line_is_free
from companion.studies.plan_scenario import load_plan_scenario, parse_plan_scenario
from companion.studies.plan_solver import solve

ROOT = Path(__file__).resolve().parents[2]
# Every `companion plan` example (configs/plans/ holds only that schema).
SCENARIOS = sorted((ROOT / "configs" / "plans").glob("*.yaml"))


@pytest.fixture(scope="module")
def species():
    return load_species()


def base(**overrides):
    data = {"grid": {"rows": 20, "cols": 30, "cell_m": 1.0}, "start": [10, 2], "goal": [10, 27]}
    data.update(overrides)
    return data


def parse(data, species=None):
    return parse_plan_scenario(data, "test.yaml", species)


def error_of(data, species=None):
    with pytest.raises(ConfigError) as err:
        parse(data, species)
    assert err.value.file == "test.yaml"
    return err.value


# --- coordinates ------------------------------------------------------------------

def test_paper_coords_are_1_based_x_east_y_north():
    s = parse(base(coords="paper", grid={"rows": 10, "cols": 14}, start=[3, 4], goal=[10, 5]))
    assert s.start == (3, 2) and s.goal == (4, 9)          # (row, col)


def test_metre_points_use_the_grid_spec():
    s = parse(base(coords="metres", grid={"rows": 10, "cols": 10, "cell_m": 2.0, "origin_m": [100.0, -20.0]},
                   start=[101.0, -19.0], goal=[119.9, -0.1]))
    assert s.start == (0, 0) and s.goal == (9, 9)


def test_explicit_point_mappings_override_coords():
    s = parse(base(coords="paper", start={"row": 1, "col": 2}, goal={"north_m": 5.5, "east_m": 7.5}))
    assert s.start == (1, 2) and s.goal == (5, 7)


def test_off_grid_point_is_an_error_naming_the_key():
    assert error_of(base(goal=[10, 30])).key == "goal"
    assert error_of(base(coords="paper", start=[0, 1])).key == "start"


# --- obstacles ----------------------------------------------------------------------

def test_obstacles_block_single_cells_and_rectangles_corners_included():
    s = parse(base(obstacles=[{"cell": [0, 0]}, {"cells": [[1, 1], [2, 2]]}, {"rect": [[5, 8], [3, 6]]}]))
    assert s.obstacles[0, 0] and s.obstacles[1, 1] and s.obstacles[2, 2]
    assert s.obstacles[3:6, 6:9].all() and s.obstacles.sum() == 3 + 9


def test_metre_rectangles_take_cells_whose_centre_is_inside():
    s = parse(base(coords="metres", start=[10.5, 2.5], goal=[10.5, 27.5],
                   obstacles=[{"rect": [[2.0, 3.0], [4.0, 5.9]]}]))
    # centres 2.5, 3.5 north; 3.5, 4.5, 5.5 east
    assert np.argwhere(s.obstacles).tolist() == [[2, 3], [2, 4], [2, 5], [3, 3], [3, 4], [3, 5]]


def test_obstacle_entry_needs_exactly_one_kind():
    assert error_of(base(obstacles=[{"cell": [0, 0], "rect": [[0, 0], [1, 1]]}])).key == "obstacles[0]"
    assert error_of(base(obstacles=[{"box": [0, 0]}])).key == "obstacles[0].box"


# --- animals ------------------------------------------------------------------------

def test_species_radius_comes_from_the_table(species):
    s = parse(base(coords="metres", grid={"rows": 100, "cols": 100, "cell_m": 5.0}, start=[2, 2], goal=[490, 490],
                   animals=[{"species": "Eastern Curlew", "at": [250.0, 250.0]}]), species)
    (curlew,) = s.animals
    assert curlew.species == "eastern_curlew" and curlew.radius_m == 300 and curlew.radius_cells == 60


def test_low_confidence_animal_gets_the_unknown_row(species):
    s = parse(base(animals=[{"species": "koala", "at": [5, 5], "confidence": 0.2}]), species)
    assert s.animals[0].species == "unknown" and s.animals[0].radius_m == 150


def test_a_typo_in_an_animal_key_names_file_and_key(species):
    # Given an animal entry with a misspelt key
    data = base(animals=[{"radius_m": 1, "at": [1, 1]}, {"radius_m": 1, "at": [2, 2]},
                         {"specis": "koala", "at": [3, 3]}])

    # When the scenario is parsed
    err = error_of(data, species)

    # Then the error names the file, the entry and the key
    assert err.key == "animals[2].specis"
    assert str(err).startswith("test.yaml: animals[2].specis: unknown key 'specis'")


def test_unknown_species_name_is_an_error_not_a_silent_fallback(species):
    err = error_of(base(animals=[{"species": "elefant", "at": [3, 3]}]), species)
    assert err.key == "animals[0].species" and "elefant" in err.why


def test_animal_needs_species_or_radius_but_not_both(species):
    assert error_of(base(animals=[{"at": [3, 3]}]), species).key == "animals[0]"
    assert error_of(base(animals=[{"at": [3, 3], "radius_m": 2, "species": "koala"}]), species).key == "animals[0]"


def test_fixed_n_overrides_every_radius():
    s = parse(base(animals=[{"radius_m": 7.0, "at": [5, 5]}], inflation={"n": 2}))
    assert s.animals[0].radius_cells == 2 and s.animals[0].radius_m == 2.0


def test_margin_is_added_before_rounding_up():
    s = parse(base(grid={"rows": 20, "cols": 30, "cell_m": 2.0},
                   animals=[{"radius_m": 3.0, "at": [5, 5]}], inflation={"margin_m": 1.5}))
    assert s.animals[0].radius_m == 4.5 and s.animals[0].radius_cells == 3


def test_overflight_height_skips_only_species_that_allow_it(species):
    # Given a weddell seal, which may be overflown above its floor, and an elephant, which may not
    animals = [{"species": "weddell_seal", "at": [5, 5]}, {"species": "african_elephant", "at": [15, 15]}]

    # When the scenario is planned 40 m up, and 20 m up
    high = parse(base(grid={"rows": 200, "cols": 200}, animals=animals, inflation={"height_above_m": 40.0}), species)
    low = parse(base(grid={"rows": 200, "cols": 200}, animals=animals, inflation={"height_above_m": 20.0}), species)

    # Then 40 m up only the seal is left uninflated, and 20 m up neither is
    assert [a.inflated for a in high.animals] == [False, True]
    assert [a.inflated for a in low.animals] == [True, True]


@pytest.mark.parametrize("inflation, key", [
    ({"footprint": "square"}, "inflation.footprint"),
    ({"mode": "fast"}, "inflation.mode"),
    ({"n": -1}, "inflation.n"),
    ({"n": 1.5}, "inflation.n"),
    ({"cost_band": "yes"}, "inflation.cost_band"),
    ({"cost_band": {"width": 3}}, "inflation.cost_band.width"),
    ({"radius": 3}, "inflation.radius"),
])
def test_bad_inflation_settings_name_the_key(inflation, key):
    assert error_of(base(inflation=inflation)).key == key


@pytest.mark.parametrize("data, key", [
    ({"start": [0, 0], "goal": [1, 1]}, "grid"),
    (base(grid={"rows": 0, "cols": 5}), "grid.rows"),
    (base(grid={"rows": 5, "cols": 5, "cell_m": -1}), "grid.cell_m"),
    (base(coords="feet"), "coords"),
    (base(start=[1, 2, 3]), "start"),
    (base(start=[1.5, 2]), "start[0]"),
    (base(extra=1), "extra"),
])
def test_bad_top_level_names_the_key(data, key):
    assert error_of(data).key == key


def test_load_reports_the_file_by_its_full_path(tmp_path):
    # Given a scenario file with a misspelt animal key
    f = tmp_path / "paper_14x10.yaml"
    f.write_text("grid: {rows: 5, cols: 5}\nstart: [0, 0]\ngoal: [4, 4]\n"
                 "animals:\n  - {radius_m: 1, at: [2, 2]}\n  - {radius_m: 1, at: [3, 3]}\n"
                 "  - {specis: koala, at: [1, 1]}\n")

    # When it is loaded
    # Then the error starts with the file's full path (not only its base name) and the key
    with pytest.raises(ConfigError) as err:
        load_plan_scenario(f)
    assert str(err.value).startswith(f"{f}: animals[2].specis: unknown key 'specis'")


# --- solving ------------------------------------------------------------------------

def test_disk_path_keeps_every_animal_radius_in_cells():
    # Given two animals between start and goal
    s = parse(base(animals=[{"radius_m": 4.0, "at": [10, 12]}, {"radius_m": 3.0, "at": [6, 20]}]))

    # When the scenario is solved
    r = solve(s)

    # Then the path keeps more than each animal's radius in cells, and never enters a blocked cell
    for animal, c in zip(s.animals, r.clearances):
        assert c.path_cells > animal.radius_cells
    assert not r.blocked[r.cells[:, 0], r.cells[:, 1]].any()


def test_waypoint_legs_never_cross_a_blocked_cell():
    # Given a wall and an animal between start and goal
    s = parse(base(obstacles=[{"rect": [[4, 10], [15, 11]]}], animals=[{"radius_m": 3.0, "at": [12, 20]}]))

    # When the scenario is solved
    r = solve(s)

    # Then the waypoints run from start to goal, their legs cross no blocked cell and are no longer than the path
    assert r.waypoints[0].tolist() == list(s.start) and r.waypoints[-1].tolist() == list(r.path.goal)
    for a, b in zip(r.waypoints[:-1], r.waypoints[1:]):
        assert line_is_free(r.blocked, tuple(a), tuple(b))
    assert r.waypoint_length_m <= r.length_m + 1e-9


def test_open_field_length_is_the_straight_line():
    # When a scenario with nothing in the way is solved
    r = solve(parse(base()))

    # Then the path is the straight line, in one leg
    assert r.length_m == pytest.approx(25.0) and len(r.waypoints) == 2


def test_cost_band_buys_extra_clearance_when_it_is_cheap():
    # Given an animal 3 m off the line
    animals = [{"radius_m": 3.0, "at": [10, 15]}]

    # When the scenario is solved with and without a cost band
    hard = solve(parse(base(start=[7, 2], goal=[7, 27], animals=animals)))
    soft = solve(parse(base(start=[7, 2], goal=[7, 27], animals=animals,
                            inflation={"cost_band": {"band_m": 6.0, "weight": 2.0}})))

    # Then only the banded plan carries a cost, and it keeps further away by a route no shorter
    assert soft.cost is not None and hard.cost is None
    assert soft.clearances[0].path_m > hard.clearances[0].path_m
    assert soft.length_m >= hard.length_m


def test_goal_inside_a_keep_out_stops_at_the_nearest_safe_cell():
    # When the goal is inside an animal's keep-out
    r = solve(parse(base(animals=[{"radius_m": 3.0, "at": [10, 26]}])))

    # Then the path stops short of it, at a free cell
    assert r.path.goal_substituted
    assert not r.blocked[r.path.goal]


def test_start_inside_a_keep_out_leads_out_first():
    # When the start is inside an animal's keep-out
    r = solve(parse(base(animals=[{"radius_m": 3.0, "at": [10, 3]}])))

    # Then the path leads out first, from the start
    assert r.path.start_escaped and r.cells[0].tolist() == [10, 2]


def test_walled_off_goal_is_no_path():
    with pytest.raises(NoPath):
        solve(parse(base(obstacles=[{"rect": [[0, 15], [19, 15]]}])))


def test_timer_is_injected_and_covers_planning():
    # Given a timer that reads 10 s, then 10.25 s
    ticks = iter([10.0, 10.25])

    # When a scenario is solved with it
    r = solve(parse(base()), timer=lambda: next(ticks))

    # Then the planning took 0.25 s, and with no timer it is not timed
    assert r.seconds == pytest.approx(0.25)
    assert solve(parse(base())).seconds == 0.0


def test_to_dict_is_plain_json():
    import json

    # Given a solved scenario
    r = solve(parse(base(animals=[{"radius_m": 2.0, "at": [10, 15]}])))

    # When its result is turned into a dict and through JSON
    d = json.loads(json.dumps(r.to_dict()))

    # Then it comes back the same, clearance included
    assert d["length_m"] == pytest.approx(r.length_m, abs=1e-6) and d["clearance"][0]["required_m"] == 2.0


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_every_example_scenario_loads_and_solves(path):
    r = solve(load_plan_scenario(path))
    assert len(r.cells) >= 2 and not r.path.goal_substituted
