"""The caution ring's default is defined once (companion.core.species
.default_caution_radius_m): a Species built in code and a row read from a
species file get the same ring."""

import pytest

from companion.core import species as species_module
from companion.core.species import Species, SpeciesTable, default_caution_radius_m


def parsed(**row):
    base = {"alert_radius_m": 100, "min_altitude_m": 60, "provenance": "test", "confidence": "low"}
    table = SpeciesTable.from_mapping({"species": {"x": {**base, **row}}}, file="sp.yaml")
    return table.get("x").caution_radius_m


def test_the_default_is_twice_the_radius_or_the_alert_distance_when_larger():
    assert default_caution_radius_m(100.0) == 200.0
    assert default_caution_radius_m(100.0, 344.0) == 344.0
    assert default_caution_radius_m(100.0, 150.0) == 200.0


def test_a_species_built_in_code_and_a_parsed_row_get_the_same_default():
    assert Species("x", alert_radius_m=100.0, min_altitude_m=60.0).caution_radius_m == parsed() == 200.0


def test_both_ways_follow_the_one_definition(monkeypatch):
    # Given the ring's factor changed in its one place
    monkeypatch.setattr(species_module, "CAUTION_RING_FACTOR", 3.0)
    # Then a Species built in code and a parsed row (with or without an alert distance) both follow it
    assert Species("x", alert_radius_m=100.0, min_altitude_m=60.0).caution_radius_m == 300.0
    assert parsed() == 300.0
    assert parsed(alert_distance_m=344) == 344.0
    assert parsed(alert_distance_m=250) == 300.0


@pytest.mark.parametrize("given", [150.0, 400.0])
def test_an_explicit_caution_radius_is_kept(given):
    assert Species("x", alert_radius_m=100.0, min_altitude_m=60.0, caution_radius_m=given).caution_radius_m == given
    assert parsed(caution_radius_m=given) == given
