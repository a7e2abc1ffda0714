"""YAML reading: every failure is a ConfigError naming the file."""

import pytest

from companion.configfiles.reader import load_species, load_yaml
from companion.core.errors import ConfigError


def test_missing_file_is_a_config_error_naming_it(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_yaml(tmp_path / "nope.yaml")
    assert "nope.yaml" in err.value.file


def test_invalid_yaml_reports_the_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: 1\nb: [unclosed\n")
    with pytest.raises(ConfigError) as err:
        load_yaml(bad)
    assert "line" in err.value.why


def test_species_file_errors_name_the_file_and_key(tmp_path):
    f = tmp_path / "sp.yaml"
    f.write_text("species:\n  koala:\n    alert_radius_m: 50\n    min_altitude_m: 30\n"
                 "    provenance: x\n    confidence: low\n    colour: grey\n")
    with pytest.raises(ConfigError) as err:
        load_species(f)
    assert (err.value.file, err.value.key) == (str(f), "species.koala.colour")


def test_a_species_file_named_relative_to_the_working_directory_is_named_by_its_full_path(tmp_path, monkeypatch):
    # Given a bad species table, named by a path relative to the working directory
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "sp.yaml").write_text("species:\n  koala:\n    alert_radius_m: -5\n")
    monkeypatch.chdir(tmp_path)
    # When it is loaded, Then the error names its full path, not the relative one typed
    with pytest.raises(ConfigError) as err:
        load_species("tables/sp.yaml")
    assert err.value.file == str(tmp_path.resolve() / "tables" / "sp.yaml")
    assert str(err.value).startswith(str(tmp_path.resolve() / "tables" / "sp.yaml") + ": species.koala")
