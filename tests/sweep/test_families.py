"""Scenario families: every shipped family draws loadable, reproducible,
solvable scenarios; a bad family file names file and key."""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
import pytest
import yaml

from companion.configfiles.loader import load_config
from companion.configfiles.paths import default_config_path
from companion.configfiles.reader import load_species, load_yaml
from companion.core.errors import ConfigError
from companion.sweep.corridors import corridors_open
from companion.sweep.family import Corridors, families_dir, family_from_mapping, load_family
from companion.sweep.flight import flight_config
from companion.sweep.generate import SAMPLE_STEP_S, draw, solvable, true_paths
from sim.scenario import scenario_from_mapping

SEEDS = range(20)
NEW_SEEDS = range(3)     # the later families: fewer seeds keep the file fast (dense_walkers is ~0.5 s a draw)
FIRST_THREE = {"crossing_herds", "slow_walkers", "charging"}
NEW = {"dense_walkers", "mixed_groups", "enclosed_goal", "lossy_detectors", "windy", "fast_survey", "paper_grid"}
FAMILY_FILES = sorted(families_dir().glob("*.yaml"))
TABLE = load_species()


def _family(stem: str):
    return load_family(families_dir() / f"{stem}.yaml", TABLE)


@functools.cache
def _draws(stem: str) -> list[dict]:
    family = _family(stem)
    return [draw(family, seed, TABLE) for seed in (SEEDS if stem in FIRST_THREE else NEW_SEEDS)]


def _points(mapping: dict) -> list[tuple[float, float]]:
    return [(0.0, 0.0)] + [(w["north_m"], w["east_m"]) for w in mapping["mission"]["waypoints"]]


def test_the_ten_families_ship():
    assert {p.stem for p in FAMILY_FILES} == FIRST_THREE | NEW


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_every_draw_loads_as_a_scenario(stem):
    for mapping in _draws(stem):
        scenario = scenario_from_mapping(mapping, file=f"{stem}.yaml", species_table=TABLE)
        assert scenario.animals and scenario.mission is not None
        assert "redraw" in scenario.description


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_same_seed_same_mapping_and_different_seeds_differ(stem):
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    last = len(_draws(stem)) - 1
    assert draw(family, last, TABLE) == _draws(stem)[last]
    distinct = {repr(m) for m in _draws(stem)}
    assert len(distinct) == len(_draws(stem))


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_home_and_waypoints_stay_clear_of_every_true_path(stem):
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    for mapping in _draws(stem):
        species, paths = true_paths(mapping, TABLE)
        rings = np.array([TABLE.get(s).caution_radius_m for s in species]) + family.clearance_margin_m
        for north, east in _points(mapping):
            gap = np.hypot(paths[:, :, 0] - north, paths[:, :, 1] - east).min(axis=0)
            assert np.all(gap > rings), (mapping["name"], north, east)


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_every_survey_fits_the_geofence_and_the_time_limit(stem):
    # Given the family's draws (the companion's default geofence is +-1000 m about home)
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    for mapping in _draws(stem):
        mission = mapping["mission"]
        points = [(0.0, 0.0)] + [(w["north_m"], w["east_m"]) for w in mission["waypoints"]]
        survey_s = sum(np.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:])) \
            / mission["cruise_speed_m_s"]
        # Then every waypoint is inside the box and there is time to fly the survey three times over
        assert all(abs(n) <= family.survey_box_half_m and abs(e) <= family.survey_box_half_m for n, e in points)
        assert mapping["time_limit_s"] >= 3 * survey_s + 120 - 0.01 and mapping["time_limit_s"] >= family.time_limit_s


def test_a_family_that_cannot_be_solved_names_its_file():
    # Given a family whose animals always sit on home's doorstep
    data = load_yaml(families_dir() / "slow_walkers.yaml")
    data["placement"]["offset_from_path_m"] = {"min": 0, "max": 0}
    data["survey"]["leg_length_m"] = {"min": 100, "max": 100}
    data["max_redraws"] = 3
    family = family_from_mapping(data, "tight.yaml", TABLE)
    # When drawn, Then the error names the file and the redraw budget
    with pytest.raises(ConfigError) as info:
        draw(family, 0, TABLE)
    assert info.value.file == "tight.yaml" and info.value.key == "max_redraws"


@pytest.mark.parametrize("edit, key", [
    (lambda d: d["survey"].update(altitude_m={"min": 50, "max": 30}), "survey.altitude_m.max"),
    (lambda d: d["survey"].update(legs={"min": 0, "max": 2}), "survey.legs.min"),
    (lambda d: d["species"].update(dodo=1), "species.dodo"),
    (lambda d: d["motion"].update(teleport=1), "motion.teleport"),
    (lambda d: d["herds"].update(sise=3), "herds.sise"),
    (lambda d: d.update(flavor="betaflight"), "flavor"),
    (lambda d: d["detector"].update(latency_s="fast"), "detector.latency_s"),
])
def test_a_bad_family_file_names_file_and_key(edit, key):
    data = copy.deepcopy(load_yaml(families_dir() / "crossing_herds.yaml"))
    edit(data)
    with pytest.raises(ConfigError) as info:
        family_from_mapping(data, "bad_family.yaml", TABLE)
    assert info.value.file == "bad_family.yaml"
    assert info.value.key == key


# --- the later families: each stresses what its file says -------------------------

@pytest.mark.parametrize("stem", sorted(NEW))
def test_every_draw_of_a_new_family_passes_its_own_solvability_rule(stem):
    family = _family(stem)
    for mapping in _draws(stem):
        assert solvable(mapping, family.clearance_margin_m, TABLE, corridors=family.corridors,
                        half_m=family.survey_box_half_m), mapping["name"]


def test_dense_walkers_are_many_slow_walkers_with_a_corridor_at_every_check():
    family = _family("dense_walkers")
    assert family.corridors is not None and family.corridors.may_close_until_s == 0
    for mapping in _draws("dense_walkers"):
        animals = mapping["animals"]
        walkers = [a for a in animals if a["motion"]["model"] == "random_walk"]
        # Then there are 20-60 animals, most of them walking slowly
        assert 20 <= len(animals) <= 60 and len(walkers) > len(animals) / 2
        assert all(a["motion"]["speed_m_s"] <= 0.6 and a["motion"]["segment_s"] == 6 for a in walkers)


def test_mixed_groups_put_species_of_different_keep_outs_in_one_herd():
    mixed = 0
    for mapping in _draws("mixed_groups"):
        for herd in (a for a in mapping["animals"] if "herd" in a):
            radii = {TABLE.get(m["species"]).alert_radius_m for m in herd["members"]}
            mixed += len(radii) > 1
    assert mixed >= 1
    # And with mix_within_herd 0 every herd is one species
    data = load_yaml(families_dir() / "mixed_groups.yaml")
    data["herds"]["mix_within_herd"] = 0.0
    plain = family_from_mapping(data, "plain.yaml", TABLE)
    for seed in NEW_SEEDS:
        for herd in (a for a in draw(plain, seed, TABLE)["animals"] if "herd" in a):
            assert len({m["species"] for m in herd["members"]}) == 1


def _ring(mapping: dict) -> list[dict]:
    return [a for a in mapping["animals"] if str(a.get("id", "")).startswith("ring-")]


def test_enclosed_goal_rings_a_waypoint_with_no_way_in_until_the_gap_opens():
    family = _family("enclosed_goal")
    for mapping in _draws("enclosed_goal"):
        ring = _ring(mapping)
        centre = np.mean([(a["north_m"], a["east_m"]) for a in ring], axis=0)
        points = _points(mapping)
        # Given a ring of 10-12 centred on a survey waypoint other than home, 2-3 of them leaving
        assert 10 <= len(ring) <= 12 and min(np.hypot(*(np.array(points[2:]) - centre).T)) < 1.0
        leaving = [a for a in ring if a["motion"]["model"] == "waypoints"]
        assert 2 <= len(leaving) <= 3 and all(60 <= a["motion"]["start_time_s"] <= 240 for a in leaving)
        # When the keep-outs are checked at the start, Then no path leads in
        species, paths = true_paths(mapping, TABLE)
        keep_out = np.array([TABLE.get(s).alert_radius_m for s in species]) + family.clearance_margin_m
        assert not corridors_open(points, keep_out, paths[:1], SAMPLE_STEP_S, family.survey_box_half_m,
                                  Corridors())
        # And the strict rule ("a path at all times") would throw the draw away; the family's passes it
        assert not solvable(mapping, family.clearance_margin_m, TABLE, corridors=Corridors(step_s=10.0),
                            half_m=family.survey_box_half_m)
        assert solvable(mapping, family.clearance_margin_m, TABLE, corridors=family.corridors,
                        half_m=family.survey_box_half_m)
        # And the time limit pays for the wait and the crawl in and out through the caution rings
        survey_s = sum(math.dist(a, b) for a, b in zip(points, points[1:])) / mapping["mission"]["cruise_speed_m_s"]
        elephant = TABLE.get(ring[0]["species"])
        crawl_s = 2 * (family.enclosure.ring_radius_m.max + elephant.caution_radius_m) / elephant.max_approach_speed_m_s
        wait_s = family.corridors.may_close_until_s
        assert mapping["time_limit_s"] >= 3 * survey_s + 120 + wait_s + crawl_s - 0.01


def test_corridors_close_behind_a_wall_of_keep_outs_and_open_through_a_gap():
    # Given two points 400 m apart and a line of keep-outs (radius 60 m) across the way, 100 m apart
    points = [(-200.0, 0.0), (200.0, 0.0)]
    wall = np.array([[[0.0, e] for e in np.arange(-450.0, 451.0, 100.0)]])
    keep_out = np.full(wall.shape[1], 60.0)
    # When the wall spans the box, Then no path; When one animal is taken out, Then a way through
    assert not corridors_open(points, keep_out, wall, 1.0, 450.0, Corridors())
    gap = np.delete(wall, 4, axis=1)
    assert corridors_open(points, keep_out[:-1], gap, 1.0, 450.0, Corridors())


def test_lossy_detectors_drop_lag_blur_and_invent_tracks():
    for mapping in _draws("lossy_detectors"):
        d = scenario_from_mapping(mapping, file="lossy_detectors.yaml", species_table=TABLE).detector
        assert 0.3 <= d.dropout_probability <= 0.6 and 0.5 <= d.latency_s <= 1.5
        assert 3.0 <= d.position_sigma_m <= 8.0 and 0.01 <= d.false_track_rate_hz <= 0.05


def test_windy_blows_5_to_10_m_s_with_gusts_up_to_2():
    for mapping in _draws("windy"):
        w = mapping["wind"]
        assert 5.0 - 0.01 <= np.hypot(w["north_m_s"], w["east_m_s"]) <= 10.0 + 0.01
        assert 0.5 <= w["gust_sigma_m_s"] <= 2.0


def test_fast_survey_cruises_8_to_10_m_s_and_the_companion_accepts_it():
    for mapping in _draws("fast_survey"):
        scenario = scenario_from_mapping(mapping, file="fast_survey.yaml", species_table=TABLE)
        assert 8.0 <= scenario.mission.cruise_speed_m_s <= 10.0


def test_the_paper_grid_cases_plan_lone_standing_animals_on_10_m_cells():
    assert _family("paper_grid").grid_cell_m == 10.0
    for mapping in _draws("paper_grid"):
        assert len(mapping["mission"]["waypoints"]) == 2          # one transect: home, then its far end
        assert all(a["motion"]["model"] == "static" and "members" not in a for a in mapping["animals"])  # lone


@pytest.mark.parametrize("stem, edit, key", [
    ("mixed_groups", lambda d: d["herds"].update(mix_within_herd=1.5), "herds.mix_within_herd"),
    ("dense_walkers", lambda d: d["placement"].update(along_leg_fraction={"min": 0.2, "max": 1.2}),
     "placement.along_leg_fraction.max"),
    ("dense_walkers", lambda d: d["placement"].update(random_walk_segment_s=0), "placement.random_walk_segment_s"),
    ("dense_walkers", lambda d: d["corridors"].update(cell_m=0), "corridors.cell_m"),
    ("enclosed_goal", lambda d: d["enclosure"].update(gap_members={"min": 2, "max": 10}),
     "enclosure.gap_members.max"),
    ("enclosed_goal", lambda d: d["enclosure"].update(leave_m={"min": 0, "max": 10}), "enclosure.leave_m.min"),
    ("enclosed_goal", lambda d: d["corridors"].update(may_close_until_s=5000), "corridors.may_close_until_s"),
    ("enclosed_goal", lambda d: d["enclosure"].update(ring=3), "enclosure.ring"),
    ("lossy_detectors", lambda d: d["detector"].update(false_track_rate_hz={"min": -1, "max": 0}),
     "detector.false_track_rate_hz.min"),
    ("paper_grid", lambda d: d.update(grid_cell_m=0), "grid_cell_m"),
])
def test_a_bad_new_key_names_file_and_key(stem, edit, key):
    data = copy.deepcopy(load_yaml(families_dir() / f"{stem}.yaml"))
    edit(data)
    with pytest.raises(ConfigError) as info:
        family_from_mapping(data, "bad_family.yaml", TABLE)
    assert info.value.file == "bad_family.yaml"
    assert info.value.key == key


def test_a_bad_family_file_on_disk_is_named_by_its_full_path(tmp_path):
    # Given a family file whose species table names a species nobody knows
    data = copy.deepcopy(load_yaml(families_dir() / "crossing_herds.yaml"))
    data["species"].update(dodo=1)
    path = tmp_path / "families" / "bad.yaml"
    path.parent.mkdir()
    path.write_text(yaml.safe_dump(data))
    # When it is loaded, Then the error names the whole path and the key
    with pytest.raises(ConfigError) as info:
        load_family(path, TABLE)
    assert info.value.file == str(path) and info.value.key == "species.dodo"


@pytest.mark.parametrize("config_name", ["ours", "classic", "paper1", "paper2"])
def test_every_config_flies_a_family_on_its_own_grid_cell(config_name):
    # Given the shipped config (2 m cells) and the paper's grid family (10 m cells)
    shipped = load_config(default_config_path()).config
    # When a sweep config is made for one of its flights
    config = flight_config(shipped, _family("paper_grid"), config_name)
    # Then it plans on the family's cells, and a family without its own keeps the shipped ones
    assert config.planner.cell_m == 10.0
    assert flight_config(shipped, _family("charging"), config_name).planner.cell_m == shipped.planner.cell_m
