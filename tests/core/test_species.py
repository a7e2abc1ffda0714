"""Species profiles: the keep-out volume (ground truth), the planner's overflight
policy, lookup with a precautionary fallback, and validation of the table."""

import math

import pytest

from companion.configfiles.reader import load_species
from companion.core.errors import ConfigError, InvalidInput
from companion.core.species import Species, SpeciesTable


def row(**overrides):
    base = {"alert_radius_m": 100, "min_altitude_m": 60, "provenance": "test", "confidence": "medium"}
    base.update(overrides)
    return base


@pytest.fixture(scope="module")
def table():
    return load_species()


# --- the keep-out volume ------------------------------------------------------

def test_cylinder_disturbs_inside_radius_below_min_altitude():
    elephant = Species("elephant", alert_radius_m=100, min_altitude_m=60)
    assert elephant.disturbs(99.0, 0.0)
    assert elephant.disturbs(50.0, 59.9)
    assert not elephant.disturbs(50.0, 60.0)     # at the lid: outside
    assert not elephant.disturbs(100.0, 0.0)     # on the wall: outside
    assert not elephant.disturbs(150.0, 10.0)


def test_no_safe_height_means_the_keep_out_has_no_lid():
    curlew = Species("curlew", alert_radius_m=300, min_altitude_m=None)
    assert curlew.disturbs(0.0, 10_000.0)
    assert not curlew.disturbs(300.0, 0.0)
    assert curlew.blocks_at(10_000.0)


def test_sphere_keep_out_holds_in_any_direction():
    humpback = Species("humpback", alert_radius_m=305, min_altitude_m=305, sphere=True)
    assert humpback.disturbs(0.0, 304.0)
    assert humpback.disturbs(200.0, 200.0)        # 283 m slant range
    assert not humpback.disturbs(250.0, 200.0)    # 320 m slant range
    assert humpback.blocks_at(304.0)
    assert not humpback.blocks_at(305.0)


def test_planner_blocks_overflight_unless_the_species_allows_it():
    no_overflight = Species("a", alert_radius_m=100, min_altitude_m=60)
    overflight = Species("b", alert_radius_m=100, min_altitude_m=60, overflight_allowed=True)
    assert no_overflight.blocks_at(500.0)
    assert overflight.blocks_at(59.0)
    assert not overflight.blocks_at(60.0)


def test_disturbs_rejects_non_finite_offsets():
    with pytest.raises(InvalidInput):
        Species("a", alert_radius_m=10, min_altitude_m=5).disturbs(math.nan, 0.0)


def test_caution_ring_defaults_to_twice_the_radius_or_the_alert_distance():
    data = {"species": {"a": row(alert_radius_m=100),
                        "b": row(alert_radius_m=100, alert_distance_m=344),
                        "c": row(alert_radius_m=100, caution_radius_m=150)}}
    t = SpeciesTable.from_mapping(data, "t.yaml")
    assert t.get("a").caution_radius_m == 200
    assert t.get("b").caution_radius_m == 344
    assert t.get("c").caution_radius_m == 150


# --- lookup -------------------------------------------------------------------

def test_lookup_is_case_insensitive_and_knows_aliases(table):
    assert table.get("Eastern Curlew").name == "eastern_curlew"
    assert table.get("african-elephant").name == "african_elephant"
    assert table.get("ELEPHANT").name == "african_elephant"
    assert table.get("Loxodonta africana").name == "african_elephant"


def test_unknown_species_gets_150_m_horizontal_120_m_altitude(table):
    unknown = table.get("yeti")
    assert unknown.name == "unknown"
    assert (unknown.alert_radius_m, unknown.min_altitude_m) == (150, 120)


def test_low_confidence_detection_gets_the_unknown_row(table):
    assert table.get("koala", confidence=0.49).name == "unknown"
    assert table.get("koala", confidence=0.5).name == "koala"
    assert table.get("koala", confidence=math.nan).name == "unknown"


def test_confidence_outside_0_1_is_rejected(table):
    with pytest.raises(InvalidInput):
        table.get("koala", confidence=1.5)


def test_table_without_unknown_row_still_falls_back_to_150_120():
    t = SpeciesTable.from_mapping({"species": {"a": row()}}, "t.yaml")
    assert (t.get("zz").alert_radius_m, t.get("zz").min_altitude_m) == (150, 120)


# --- the repository's table ---------------------------------------------------

def test_repository_table_has_the_research_rows_with_provenance(table):
    for name in ("african_elephant", "geese", "adelie_penguin", "shorebirds", "eastern_curlew",
                 "humpback_hawaii", "whale_nsw_qld", "whale_sa_tas_wa", "whale_vic", "koala"):
        species = table.get(name)
        assert species.name == name
        assert species.provenance
        assert species.confidence in ("high", "medium", "low")


def test_science_seed_values_follow_the_cited_studies(table):
    # Bennitt 2019: < 100 m horizontal, < 60 m AGL; Bech-Hansen 2019: vigilance within ~300 m.
    assert (table.get("giraffe").alert_radius_m, table.get("giraffe").min_altitude_m) == (100, 60)
    assert table.get("geese").alert_radius_m == 300
    assert table.get("adelie_penguin").min_altitude_m >= 50


def test_whale_legal_floors_are_spheres_of_the_jurisdictions_distance(table):
    expected = {"whale_nsw_qld": 100, "whale_sa_tas_wa": 300, "whale_vic": 500, "humpback_hawaii": 305}
    for name, radius in expected.items():
        whale = table.get(name)
        assert whale.sphere and whale.alert_radius_m == radius
        assert whale.confidence == "high" and whale.legal
    assert table.get("humpback_hawaii").alert_radius_m >= 1000 * 0.3048


def test_eastern_curlew_has_no_safe_height(table):
    curlew = table.get("eastern curlew")
    assert curlew.min_altitude_m is None and not curlew.overflight_allowed
    assert curlew.disturbs(0.0, 120.0)


# --- validation ---------------------------------------------------------------

@pytest.mark.parametrize("bad_row, key", [
    (row(alert_radus_m=5), "species.x.alert_radus_m"),
    (row(alert_radius_m=-1), "species.x.alert_radius_m"),
    (row(alert_radius_m="far"), "species.x.alert_radius_m"),
    (row(forbid_descent="yes"), "species.x.forbid_descent"),
    (row(overflight_allowed=1), "species.x.overflight_allowed"),
    (row(confidence="certain"), "species.x.confidence"),
    (row(caution_radius_m=50), "species.x.caution_radius_m"),
    (row(max_approach_speed_m_s=0), "species.x.max_approach_speed_m_s"),
    ({"alert_radius_m": 5, "provenance": "p", "confidence": "low"}, "species.x.min_altitude_m"),
])
def test_bad_rows_name_the_file_and_key(bad_row, key):
    with pytest.raises(ConfigError) as err:
        SpeciesTable.from_mapping({"species": {"x": bad_row}}, "species.yaml")
    assert err.value.file == "species.yaml"
    assert err.value.key == key


def test_bad_top_level_is_a_config_error():
    for data, key in (([], ""), ({"specis": {}}, "specis"), ({"species": {}}, "species"),
                      ({"species": {"x": row()}, "min_confidence": 2}, "min_confidence")):
        with pytest.raises(ConfigError) as err:
            SpeciesTable.from_mapping(data, "s.yaml")
        assert err.value.key == key


def test_an_alias_may_not_name_two_species():
    data = {"species": {"a": row(aliases=["same"]), "b": row(aliases=["same"])}}
    with pytest.raises(ConfigError):
        SpeciesTable.from_mapping(data, "s.yaml")
