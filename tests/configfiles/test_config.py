"""The companion config: defaults for everything, typos and bad values named
by file and dotted key, and a shipped default that is complete and matches
the demo scenario's mission."""

import copy
import dataclasses
import pickle
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from companion.configfiles.loader import load_config
from companion.configfiles.signing_key import read_signing_key
from companion.core.config import MIN_SETPOINT_RATE_HZ, CompanionConfig, MissionConfig, Waypoint, config_from_mapping
from companion.core.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "configs" / "default.yaml"
SCENARIO = ROOT / "configs" / "scenarios" / "default.yaml"


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "companion.yaml"
    path.write_text(text)
    return path


def error_for(tmp_path, text: str) -> ConfigError:
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, text))
    return err.value


def test_an_empty_file_is_the_default_config(tmp_path):
    assert load_config(write(tmp_path, "")).config == CompanionConfig()


def test_defaults_the_issue_asks_for():
    c = CompanionConfig()
    assert c.stream.setpoint_rate_hz == 20.0
    assert c.planner.replan_hz == 10.0
    assert c.safety.telemetry_timeout_s == 0.5
    assert c.safety.climb_descent_standoff_m == 100.0
    assert c.link.component_id == 191                 # MAV_COMP_ID_ONBOARD_COMPUTER
    assert c.planner.footprint == "disk" and not c.planner.classic


@pytest.mark.parametrize("text,key", [
    ("planer:\n  cell_m: 2\n", "planer"),
    ("planner:\n  cel_m: 2\n", "planner.cel_m"),
    ("guidance:\n  geofence:\n    north_max: 5\n", "guidance.geofence.north_max"),
    ("mission:\n  waypoints:\n    - {north_m: 0, east_m: 1}\n    - {north_m: 0, eats_m: 2}\n",
     "mission.waypoints[1].eats_m"),
    ("planner:\n  static_zones:\n    - {north_m: 0, east_m: 0, radius: 5}\n", "planner.static_zones[0].radius"),
])
def test_a_typo_is_named_with_the_file_and_the_dotted_key(tmp_path, text, key):
    err = error_for(tmp_path, text)
    assert err.key == key and "unknown key" in err.why
    assert err.file.endswith("companion.yaml")
    assert f"companion.yaml: {key}:" in str(err)


@pytest.mark.parametrize("text,key,words", [
    ("stream:\n  setpoint_rate_hz: 4\n", "stream.setpoint_rate_hz", f">= {MIN_SETPOINT_RATE_HZ}"),
    ("planner:\n  cell_m: 0\n", "planner.cell_m", "> 0"),
    ("planner:\n  escape_margin_m: -1\n", "planner.escape_margin_m", ">= 0"),
    ("planner:\n  escape_commit_s: .nan\n", "planner.escape_commit_s", "finite"),
    ("planner:\n  ring_speed_cost: 1\n", "planner.ring_speed_cost", "true or false"),
    ("safety:\n  keepout_emergency_s: 0\n", "safety.keepout_emergency_s", "> 0"),
    ("tracks:\n  velocity_smoothing_s: -4\n", "tracks.velocity_smoothing_s", ">= 0"),
    ("tracks:\n  velocity_reset_sigmas: 0\n", "tracks.velocity_reset_sigmas", "> 0"),
    ("tracks:\n  roam_window_s: -60\n", "tracks.roam_window_s", ">= 0"),
    ("mission:\n  resume: always\n", "mission.resume", "hold"),
    ("planner:\n  cell_m: fine\n", "planner.cell_m", "number"),
    ("planner:\n  classic: 1\n", "planner.classic", "true or false"),
    ("planner:\n  paper_n: -1\n", "planner.paper_n", ">= 0"),
    ("planner:\n  paper_n: 1.5\n", "planner.paper_n", "integer"),
    ("planner:\n  paper_n: 2\n  classic: true\n", "planner.paper_n", "classic is paper_n: 0"),
    ("planner:\n  footprint: square\n", "planner.footprint", "disk"),
    ("guidance:\n  yaw_mode: spin\n", "guidance.yaw_mode", "along_track"),
    ("guidance:\n  cruise_speed_m_s: 9\n  max_speed_m_s: 8\n", "guidance.cruise_speed_m_s", "max_speed_m_s"),
    ("guidance:\n  geofence:\n    north_min_m: 10\n    north_max_m: 0\n", "guidance.geofence.north_min_m", "below"),
    ("mission:\n  final_action: crash\n", "mission.final_action", "hold"),
    ("mission:\n  waypoints:\n    - {north_m: 1}\n", "mission.waypoints[0].north_m", "both"),
    ("mission:\n  waypoints:\n    - {north_m: 1, east_m: 2, lat_deg: 3, lon_deg: 4}\n",
     "mission.waypoints[0].north_m", "either"),
    ("mission:\n  waypoints: {north_m: 1}\n", "mission.waypoints", "list"),
    ("mission:\n  cruise_speed_m_s: 20\n", "mission.cruise_speed_m_s", "max_speed_m_s"),
    ("link:\n  component_id: 300\n", "link.component_id", "1..255"),
    ("link:\n  detector_component_ids: [100, 0]\n", "link.detector_component_ids", "1..255"),
    ("tracks:\n  species_max_speed_m_s: {elephant: -1}\n", "tracks.species_max_speed_m_s.elephant", "> 0"),
    ("recording:\n  flush_interval_s: 5\n", "recording.flush_interval_s", "second"),
    ("autopilot_guard:\n  enabled: yes please\n", "autopilot_guard.enabled", "true or false"),
    ("autopilot_guard:\n  fence_margin_m: -1\n", "autopilot_guard.fence_margin_m", ">= 0"),
    ("autopilot_guard:\n  max_return_alt_m: 0\n", "autopilot_guard.max_return_alt_m", "> 0"),
    ("autopilot_guard:\n  max_rally_points: 9\n", "autopilot_guard.max_rally_points", "PX4 stores 8"),
    ("autopilot_guard:\n  max_fence_circles: 0\n", "autopilot_guard.max_fence_circles", "1..40"),
    ("autopilot_guard:\n  fence_marjin_m: 1\n", "autopilot_guard.fence_marjin_m", "unknown key"),
    ("planner: 3\n", "planner", "mapping"),
    ("- 1\n- 2\n", "", "mapping"),
])
def test_a_bad_value_is_named_with_the_file_and_key(tmp_path, text, key, words):
    err = error_for(tmp_path, text)
    assert err.key == key
    assert words in err.why


def test_unreadable_or_invalid_yaml_names_the_file(tmp_path):
    err = error_for(tmp_path, "planner: [unclosed\n")
    assert "invalid YAML" in err.why and err.file.endswith("companion.yaml")
    with pytest.raises(ConfigError, match="no such file"):
        load_config(tmp_path / "missing.yaml")


def test_waypoints_in_local_metres_or_lat_lon():
    c = config_from_mapping({"mission": {"waypoints": [
        {"north_m": 0, "east_m": 100}, {"lat_deg": -19.28, "lon_deg": 23.44, "altitude_m": 60}]}})
    local, geo = c.mission.waypoints
    assert local.is_local and (local.north_m, local.east_m, local.altitude_m) == (0.0, 100.0, None)
    assert not geo.is_local and geo.altitude_m == 60.0


def test_mission_speed_and_acceptance_override_guidance():
    c = config_from_mapping({"guidance": {"cruise_speed_m_s": 4}, "mission": {"acceptance_radius_m": 3}})
    assert (c.cruise_speed_m_s, c.acceptance_radius_m) == (4.0, 3.0)
    c = replace(c, mission=replace(c.mission, cruise_speed_m_s=6.0))
    assert c.cruise_speed_m_s == 6.0


def _field_paths(cls, prefix=""):
    for f in dataclasses.fields(cls):
        path = f"{prefix}{f.name}"
        yield path
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        if dataclasses.is_dataclass(default):
            yield from _field_paths(type(default), path + ".")


def _has(data, path):
    for part in path.split("."):
        if not isinstance(data, dict) or part not in data:
            return False
        data = data[part]
    return True


def test_shipped_default_config_lists_every_key_and_loads():
    data = yaml.safe_load(DEFAULT.read_text())
    missing = [p for p in _field_paths(CompanionConfig) if not _has(data, p)]
    assert missing == []
    load_config(DEFAULT)


def test_shipped_default_config_has_the_code_defaults_apart_from_its_mission_speed_caps_and_guard():
    shipped = load_config(DEFAULT).config
    # as configs/default.yaml's header says: the mission, tracks.species_max_speed_m_s and
    # autopilot_guard.enabled (on as shipped, off in the code), nothing else
    tracks = replace(shipped.tracks, species_max_speed_m_s={})
    guard = replace(shipped.autopilot_guard, enabled=False)
    assert shipped.autopilot_guard.enabled
    assert replace(shipped, mission=MissionConfig(), tracks=tracks, autopilot_guard=guard) == CompanionConfig()


def test_shipped_mission_is_the_demo_scenario_survey():
    scenario = yaml.safe_load(SCENARIO.read_text())["mission"]
    assert load_config(DEFAULT).config.mission == config_from_mapping({"mission": scenario}).mission
    assert load_config(DEFAULT).config.mission.waypoints[:2] == (Waypoint(0.0, 100.0), Waypoint(0.0, 800.0))


def test_config_survives_pickling_and_deep_copies():
    c = load_config(DEFAULT).config
    assert pickle.loads(pickle.dumps(c)) == c
    assert copy.deepcopy(c) == c


# ---- MAVLink 2 signing key -------------------------------------------------

SECRET = bytes(range(1, 33))


def test_signing_is_off_by_default_and_strict_once_a_key_is_set():
    link = CompanionConfig().link
    assert link.signing_key_file is None and link.signing_link_id == 0 and link.accept_unsigned is False


@pytest.mark.parametrize("content", [SECRET, SECRET.hex().encode(), SECRET.hex().upper().encode() + b"\n"])
def test_signing_key_file_is_raw_32_bytes_or_64_hex_relative_to_the_config_file(tmp_path, content, monkeypatch):
    (tmp_path / "keys").mkdir()
    (tmp_path / "keys" / "signing.key").write_bytes(content)
    monkeypatch.chdir(tmp_path / "keys")            # not the config's directory: must not matter
    config = load_config(write(tmp_path, "link:\n  signing_key_file: keys/signing.key\n  signing_link_id: 7\n")).config
    assert Path(config.link.signing_key_file) == tmp_path / "keys" / "signing.key"
    assert read_signing_key(config.link.signing_key_file) == SECRET
    assert config.link.signing_link_id == 7 and config.link.accept_unsigned is False


def test_missing_signing_key_file_names_the_config_file_the_key_and_the_key_file(tmp_path):
    err = error_for(tmp_path, "link:\n  signing_key_file: nope.key\n")
    assert err.file.endswith("companion.yaml") and err.key == "link.signing_key_file"
    assert str(tmp_path / "nope.key") in err.why and "no such file" in err.why


@pytest.mark.parametrize("content,words", [
    (b"\x01" * 31, "31 bytes"),
    (b"ab" * 33, "66 bytes"),
    (b"zz" * 32, "64 bytes"),                      # 64 characters, not hex
    (b"", "0 bytes"),
    (bytes(32), "all-zero"),
    (b"00" * 32, "all-zero"),
])
def test_a_signing_key_of_the_wrong_length_or_all_zero_is_named(tmp_path, content, words):
    (tmp_path / "bad.key").write_bytes(content)
    err = error_for(tmp_path, "link:\n  signing_key_file: bad.key\n")
    assert err.key == "link.signing_key_file" and str(tmp_path / "bad.key") in err.why and words in err.why
    assert SECRET.hex() not in str(err)


@pytest.mark.parametrize("text,key,words", [
    ("link:\n  signing_link_id: 256\n", "link.signing_link_id", "0..255"),
    ("link:\n  signing_key_file: ''\n", "link.signing_key_file", "path"),
    ("link:\n  accept_unsigned: yes please\n", "link.accept_unsigned", "true or false"),
])
def test_bad_signing_settings_are_named(tmp_path, text, key, words):
    err = error_for(tmp_path, text)
    assert err.key == key and words in err.why


def test_a_key_readable_by_others_loads_with_a_warning(tmp_path, caplog):
    path = tmp_path / "open.key"
    path.write_bytes(SECRET)
    path.chmod(0o644)
    assert read_signing_key(path) == SECRET
    assert "readable by other users" in caplog.text
    caplog.clear()
    path.chmod(0o600)
    read_signing_key(path)
    assert "readable by other users" not in caplog.text
