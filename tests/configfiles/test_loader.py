"""load_config: one config file read once into a bundle (config, species
table, signing secret, absolute paths), every relative path taken from the
config file's folder whatever the working directory."""

import os
from pathlib import Path

import pytest

from companion.configfiles.loader import ConfigPaths, LoadedConfig, load_config
from companion.configfiles.paths import default_config_path, default_species_path
from companion.core.config import CompanionConfig
from companion.core.errors import ConfigError

SECRET = bytes(range(1, 33))
KOALA_ONLY = ("species:\n  koala:\n    alert_radius_m: 77\n    min_altitude_m: 30\n"
              "    provenance: test\n    confidence: low\n")


def a_config_folder(tmp_path: Path) -> Path:
    """tmp/site/companion.yaml naming tables/koala.yaml and keys/signing.key, relative."""
    site = tmp_path / "site"
    (site / "tables").mkdir(parents=True)
    (site / "keys").mkdir()
    (site / "tables" / "koala.yaml").write_text(KOALA_ONLY)
    (site / "keys" / "signing.key").write_bytes(SECRET)
    (site / "keys" / "signing.key").chmod(0o600)
    config = site / "companion.yaml"
    config.write_text("species_file: tables/koala.yaml\nlink:\n  signing_key_file: keys/signing.key\n")
    return config


@pytest.mark.parametrize("cwd", ["tmp", "site", "site/tables", "elsewhere"])
def test_a_relative_species_file_is_taken_from_the_config_folder_whatever_the_working_directory(
        tmp_path, monkeypatch, cwd):
    # Given a config naming its species table relative to its own folder
    config_file = a_config_folder(tmp_path)
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path if cwd == "tmp" else tmp_path / cwd)
    # When it is loaded by a relative path from that working directory
    loaded = load_config(os.path.relpath(config_file))
    # Then the table is the config folder's, and the path it names is absolute
    assert loaded.species.get("koala").alert_radius_m == 77
    assert loaded.paths.species_file == tmp_path / "site" / "tables" / "koala.yaml"
    assert loaded.config.species_file == str(tmp_path / "site" / "tables" / "koala.yaml")


def test_the_bundle_holds_config_species_key_and_absolute_paths(tmp_path, monkeypatch):
    config_file = a_config_folder(tmp_path)
    monkeypatch.chdir(config_file.parent)
    loaded = load_config("companion.yaml")
    assert isinstance(loaded, LoadedConfig)
    assert loaded.signing_key == SECRET
    site = config_file.parent
    assert loaded.paths == ConfigPaths(config_file=config_file, species_file=site / "tables" / "koala.yaml",
                                       signing_key_file=site / "keys" / "signing.key")
    assert loaded.config.link.signing_key_file == str(loaded.paths.signing_key_file)
    assert loaded.species.names() == ["koala", "unknown"]


def test_a_config_naming_no_files_gets_the_repository_species_table_and_no_key(tmp_path):
    (tmp_path / "c.yaml").write_text("")
    loaded = load_config(tmp_path / "c.yaml")
    assert loaded.config == CompanionConfig()               # species_file stays null
    assert loaded.paths.species_file == default_species_path() and loaded.paths.signing_key_file is None
    assert loaded.signing_key is None and "koala" in loaded.species


def test_the_shipped_default_config_loads_with_the_repository_table():
    loaded = load_config(default_config_path())
    assert default_species_path().name == "species.yaml" and default_species_path().is_file()
    assert loaded.paths.species_file == default_species_path()


def test_a_missing_species_file_names_the_config_file_the_key_and_the_full_path(tmp_path):
    config_file = tmp_path / "c.yaml"
    config_file.write_text("species_file: ../nowhere/sp.yaml\n")
    with pytest.raises(ConfigError) as err:
        load_config(config_file)
    assert (err.value.file, err.value.key) == (str(config_file), "species_file")
    assert str(tmp_path.parent / "nowhere" / "sp.yaml") in err.value.why and "no such file" in err.value.why


def test_a_bad_row_in_the_species_file_names_that_file_by_full_path_and_the_row_key(tmp_path):
    (tmp_path / "sp.yaml").write_text(KOALA_ONLY + "    colour: grey\n")
    (tmp_path / "c.yaml").write_text("species_file: sp.yaml\n")
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "c.yaml")
    assert (err.value.file, err.value.key) == (str(tmp_path / "sp.yaml"), "species.koala.colour")


def test_a_species_file_that_is_no_path_is_named(tmp_path):
    (tmp_path / "c.yaml").write_text("species_file: 7\n")
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "c.yaml")
    assert err.value.key == "species_file" and "string" in err.value.why


@pytest.mark.parametrize("text, key, words", [
    ("link: {autopilot: 'udpin:0.0.0.0:99999'}\n", "link.autopilot", "the port must be 1-65535"),
    ("link: {autopilot: 'foo:bar'}\n", "link.autopilot", "unknown scheme 'foo'"),
    ("link: {autopilot: ''}\n", "link.autopilot", "empty connection string"),
    ("link: {detectors: ['udpin:0.0.0.0:14560', 'udpout:h']}\n", "link.detectors", "no port given"),
])
def test_a_bad_connection_string_in_the_config_names_file_and_key(tmp_path, text, key, words):
    (tmp_path / "c.yaml").write_text(text)
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "c.yaml")
    assert (err.value.file, err.value.key) == (str(tmp_path / "c.yaml"), key) and words in err.value.why


def test_a_waypoint_outside_the_geofence_names_the_file_the_key_and_the_value(tmp_path):
    (tmp_path / "c.yaml").write_text(
        "guidance: {geofence: {north_min_m: -200, north_max_m: 200}}\n"
        "mission:\n  waypoints:\n    - {north_m: 0, east_m: 10}\n    - {north_m: 10, east_m: 10}\n"
        "    - {north_m: 20, east_m: 10}\n    - {north_m: 250, east_m: 10}\n")
    with pytest.raises(ConfigError) as err:
        load_config(tmp_path / "c.yaml")
    assert (err.value.file, err.value.key) == (str(tmp_path / "c.yaml"), "mission.waypoints[3]")
    assert "north_m 250" in err.value.why and "geofence" in err.value.why


def test_an_empty_config_loads_as_every_default_without_a_mission(tmp_path):
    (tmp_path / "empty.yaml").write_text("")
    assert load_config(tmp_path / "empty.yaml").config == CompanionConfig()
    assert CompanionConfig().mission.waypoints == ()     # `run` and `demo` refuse to fly it
