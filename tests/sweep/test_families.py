"""Scenario families: every shipped family draws loadable, reproducible,
solvable scenarios; a bad family file names file and key."""

from __future__ import annotations

import copy
import functools

import numpy as np
import pytest
import yaml

from companion.configfiles.reader import load_species, load_yaml
from companion.core.errors import ConfigError
from companion.sweep.family import families_dir, family_from_mapping, load_family
from companion.sweep.generate import draw, true_paths
from sim.scenario import scenario_from_mapping

SEEDS = range(20)
FAMILY_FILES = sorted(families_dir().glob("*.yaml"))
TABLE = load_species()


@functools.cache
def _draws(stem: str) -> list[dict]:
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    return [draw(family, seed, TABLE) for seed in SEEDS]


def test_the_three_families_ship():
    assert {p.stem for p in FAMILY_FILES} == {"crossing_herds", "slow_walkers", "charging"}


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_every_draw_loads_as_a_scenario(stem):
    for mapping in _draws(stem):
        scenario = scenario_from_mapping(mapping, file=f"{stem}.yaml", species_table=TABLE)
        assert scenario.animals and scenario.mission is not None
        assert "redraw" in scenario.description


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_same_seed_same_mapping_and_different_seeds_differ(stem):
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    assert draw(family, 3, TABLE) == _draws(stem)[3]
    distinct = {repr(m) for m in _draws(stem)}
    assert len(distinct) == len(SEEDS)


@pytest.mark.parametrize("stem", [p.stem for p in FAMILY_FILES])
def test_home_and_waypoints_stay_clear_of_every_true_path(stem):
    family = load_family(families_dir() / f"{stem}.yaml", TABLE)
    for mapping in _draws(stem):
        species, paths = true_paths(mapping, TABLE)
        rings = np.array([TABLE.get(s).caution_radius_m for s in species]) + family.clearance_margin_m
        points = [(0.0, 0.0)] + [(w["north_m"], w["east_m"]) for w in mapping["mission"]["waypoints"]]
        for north, east in points:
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
