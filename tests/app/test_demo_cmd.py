"""`companion demo`: flies a scenario with the SITL and the companion and
writes the report (ground truth + the companion's part) and a map PNG.

The lockstep path flies in this process (companion.app.lockstep_demo) on
tests/data/short_survey.yaml: a 150 m line
with a resting koala 140 m off it, ~70 s of sim time, a few seconds of wall time.
Every demo records its packets to a tlog that `companion replay` re-runs
through the companion's core with the flown config: identical setpoints."""

import json
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from companion.cli.main import main
from companion.configfiles.loader import load_config
from companion.core.config import (
    CompanionConfig,
    MissionConfig,
    PlannerConfig,
    StaticZone,
    Waypoint,
    config_from_mapping,
)
from companion.replay.rerun import replay_own
from companion.reports.demo_map import MAP_MAX_PX, map_marks
from companion.reports.demo_report import (
    REQUIRED_KEYS,
    build_report,
    config_mapping,
    summary_table,
    write_flown_config,
)

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parents[1] / "data"
SHORT = DATA / "short_survey.yaml"


@pytest.fixture(scope="module")
def lockstep_demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    report, png = out / "report.json", out / "map.png"
    code = main(["demo", "--lockstep", "--scenario", str(SHORT), "--report", str(report), "--png", str(png)])
    return code, json.loads(report.read_text()), png


def replay_cli(command: str, capsys) -> str:
    """Run a printed `companion replay ...` command; its stdout."""
    argv = shlex.split(command)
    assert argv[:2] == ["companion", "replay"]
    capsys.readouterr()
    assert main(argv[1:]) == 0
    return capsys.readouterr().out


def test_lockstep_demo_completes_the_short_survey_without_disturbance(lockstep_demo):
    code, report, _ = lockstep_demo
    assert code == 0
    assert report["mission_complete"] is True
    assert report["disturbances"] == 0
    assert report["companion"]["waypoints_reached"] == report["companion"]["waypoints_total"] == 2


def test_report_has_every_key_the_issue_names(lockstep_demo):
    _, report, _ = lockstep_demo
    for key in REQUIRED_KEYS:
        assert key in report, key
    assert isinstance(report["mission_complete"], bool)
    assert isinstance(report["disturbances"], int) and isinstance(report["protocol_events"], int)
    assert report["flight_time_s"] > 30
    (koala,) = report["animals"]
    assert koala["id"] == "koala-1" and koala["alert_radius_m"] == 50
    assert koala["min_distance_m"] > koala["alert_radius_m"]
    latency = report["planning_latency_ms"]
    assert latency["count"] > 10 and 0 < latency["p50"] <= latency["p99"]
    # the stream runs at setpoint_rate_hz (20) whether or not a replan happened
    assert report["setpoint_rate_hz"] == pytest.approx(20.0, abs=1.0)
    assert all({"time_s", "reason", "text"} <= set(e) for e in report["safety_events"])
    assert report["demo"]["mode"] == "lockstep"


def test_report_carries_the_map_data(lockstep_demo):
    _, report, _ = lockstep_demo
    m = report["companion"]["map"]
    assert len(m["vehicle"]) > 30 and m["plans"] and m["tracks"]
    assert [w[:2] for w in m["waypoints"]] == [[0.0, 60.0], [0.0, 150.0]]
    (track,) = m["tracks"].values()
    assert track["species"] == "koala" and track["points"]
    # and the map rings and names the koala once, where the judge had it (resting 140 m south of the line)
    (koala,) = map_marks(report).animals
    assert (koala.animal_id, koala.north_m, koala.east_m, koala.keepout_m) == ("koala-1", -140.0, 100.0, 50.0)


def map_frame(image) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) of the black frame around the map: the
    columns and rows that are black over most of their length."""
    black = (np.asarray(image.convert("RGB")) == 0).all(axis=2)
    cols = np.flatnonzero(black.sum(axis=0) > 0.8 * black.sum(axis=0).max())
    rows = np.flatnonzero(black.sum(axis=1) > 0.8 * black.sum(axis=1).max())
    return int(cols.min()), int(rows.min()), int(cols.max()), int(rows.max())


def test_map_png_has_the_expected_size_and_metre_axes_outside_the_map(lockstep_demo):
    _, report, png = lockstep_demo
    with Image.open(png) as image:
        assert image.format == "PNG"
        left, top, right, bottom = map_frame(image)
        map_w, map_h = right - left - 1, bottom - top - 1
        # Padded by 40 m: east -40 .. 190 m (the line, the koala's 50 m keep-out
        # about east 100 m), north -230 .. 40 m (the koala 140 m south): north is
        # the longer side, drawn MAP_MAX_PX tall.
        assert map_h == MAP_MAX_PX
        assert map_w == pytest.approx(MAP_MAX_PX * 230 / 270, rel=0.03)
        pixels = np.asarray(image.convert("RGB")).astype(int)
    drawn = pixels.sum(axis=2) < 3 * 160          # text and ticks, not the white margin
    assert drawn[top:bottom, :left - 1].sum() > 200          # north tick labels left of the map
    assert drawn[bottom + 2:bottom + 45, left:right].sum() > 200   # east tick labels and "east (m)"
    # The margins frame the map on every side and the legend sits below it.
    assert left > 30 and top > 30 and pixels.shape[0] - bottom > 60 and pixels.shape[1] - right > 8


def test_the_demo_records_beside_the_report_and_its_replay_command_regenerates_every_setpoint(
        lockstep_demo, capsys):
    _, report, png = lockstep_demo
    demo = report["demo"]
    tlog = Path(demo["tlog"])
    assert tlog == png.parent / "demo.tlog" and tlog.stat().st_size > 100_000
    assert Path(demo["flown_config"]) == png.parent / "demo.config.yaml"
    out = replay_cli(demo["replay_command"], capsys)
    (line,) = [line for line in out.splitlines() if line.startswith("core replay:")]
    match = re.fullmatch(r"core replay: (\d+) setpoints regenerated vs (\d+) recorded: identical", line)
    assert match and match[1] == match[2] and int(match[1]) > 500


def stale_recording(tlog: Path) -> None:
    """An older run's packets already in `tlog` (setpoints the new run never sent)."""
    from companion.core.messages import Setpoint
    from companion.mavlink import codec as c
    from companion.mavlink.recorder import TlogRecorder
    sender = c.Codec(1, 191)
    with TlogRecorder(tlog) as rec:
        for k in range(50):
            rec.record(1_700_000_000.0 + 0.05 * k, sender.encode(c.setpoint_to_message(Setpoint(k, 5.0, 0, -9), 1)))


def test_a_short_recorded_ardupilot_flight_replays_identically_with_the_flown_config(tmp_path):
    tlog = tmp_path / "flights" / "short.tlog"
    stale_recording(tlog)                     # a previous run's log at the same path is replaced, not extended
    code = main(["demo", "--lockstep", "--scenario", str(SHORT), "--flavor", "ardupilot", "--time-limit", "25",
                 "--record", str(tlog), "--report", str(tmp_path / "r.json"), "--png", str(tmp_path / "m.png")])
    assert code == 1                          # 25 s: still on the survey line
    flown = load_config(tmp_path / "flights" / "short.config.yaml").config
    assert flown.mission.waypoints[-1] == Waypoint(north_m=0.0, east_m=150.0)   # the scenario's mission
    result = replay_own(tlog, flown)
    assert result.recorded_setpoints > 100
    assert result.identical and result.regenerated_setpoints == result.recorded_setpoints
    # The base config (another mission) does not reproduce the flight: the check can fail.
    assert not replay_own(tlog, load_config(ROOT / "configs" / "default.yaml").config).identical


def test_replay_command_names_the_base_config_when_it_is_the_flown_one(tmp_path, capsys):
    """configs/default.yaml carries the default scenario's mission; a short
    time limit keeps this fast."""
    code = main(["demo", "--lockstep", "--time-limit", "8", "--report", str(tmp_path / "r.json"),
                 "--png", str(tmp_path / "m.png")])
    assert code == 1
    demo = json.loads((tmp_path / "r.json").read_text())["demo"]
    argv = shlex.split(demo["replay_command"])
    assert argv[-2] == "--config" and Path(argv[-1]).resolve() == ROOT / "configs" / "default.yaml"
    assert re.search(r"vs \d+ recorded: identical", replay_cli(demo["replay_command"], capsys))


def test_no_record_writes_no_tlog(tmp_path):
    main(["demo", "--lockstep", "--scenario", str(SHORT), "--time-limit", "3", "--no-record",
          "--report", str(tmp_path / "r.json"), "--png", str(tmp_path / "m.png")])
    assert not list(tmp_path.glob("*.tlog"))
    assert "replay_command" not in json.loads((tmp_path / "r.json").read_text())["demo"]


def test_ctrl_c_during_a_lockstep_demo_writes_the_partial_report_map_and_tlog_and_exits_1(
        tmp_path, monkeypatch, capsys):
    import logging

    from companion.mavlink.tlog import read_tlog
    from companion.reports.flight_monitor import FlightMonitor

    # Given a lockstep demo in which the user presses Ctrl-C 1 s of sim time in
    observed = []
    observe = FlightMonitor.observe

    def interrupted_after_a_second(self, node, now):
        observed.append(now)
        if len(observed) == 50:
            raise KeyboardInterrupt
        return observe(self, node, now)

    monkeypatch.setattr(FlightMonitor, "observe", interrupted_after_a_second)
    level = logging.getLogger().level
    tlog, report, png = tmp_path / "f.tlog", tmp_path / "r.json", tmp_path / "m.png"

    # When it runs
    code = main(["demo", "--lockstep", "--scenario", str(SHORT), "--record", str(tlog),
                 "--report", str(report), "--png", str(png)])

    # Then it exits 1 (an interrupted mission did not complete) without a traceback, saying it was interrupted
    out, err = capsys.readouterr()
    assert code == 1 and "Traceback" not in err
    assert "INTERRUPTED" in out and "interrupted)" in out
    # And the partial report, map and tlog are written as at the end of a flight
    data = json.loads(report.read_text())
    assert data["interrupted"] is True and data["mission_complete"] is False
    assert data["sim_time_s"] == pytest.approx(1.0, abs=0.1)
    assert png.stat().st_size > 0
    assert any(m.get_type() == "HEARTBEAT" for _, m in read_tlog(tlog))     # flushed and closed
    assert logging.getLogger().level == level


def test_flown_config_reads_back_equal_with_zones_and_geodetic_waypoints(tmp_path):
    config = CompanionConfig(
        species_file=str(ROOT / "configs" / "species.yaml"),      # as companion.configfiles.loader leaves it
        planner=PlannerConfig(classic=True, static_zones=(
            StaticZone("pond", north_m=10.0, east_m=-20.5, radius_m=30.0),
            StaticZone("barn", north_min_m=0.0, north_max_m=5.0, east_min_m=1.0, east_max_m=2.0))),
        mission=MissionConfig(takeoff_alt_m=25.0, final_action="rtl", waypoints=(
            Waypoint(north_m=0.1, east_m=1 / 3), Waypoint(lat_deg=-35.0000001, lon_deg=138.6, altitude_m=30.0))))
    path = write_flown_config(config, tmp_path / "f.config.yaml", tlog="f.tlog", scenario="s.yaml")
    back = load_config(path).config
    assert back == config
    assert "north_m" not in config_mapping(config)["mission"]["waypoints"][1]   # no null noise
    assert config_from_mapping(yaml.safe_load(yaml.safe_dump(config_mapping(config)))) == config


def test_a_bad_scenario_fails_with_the_file_named(tmp_path, capsys):
    bad = tmp_path / "s.yaml"
    bad.write_text("name: x\nmission: {final_action: crash}\n")
    assert main(["demo", "--scenario", str(bad), "--report", str(tmp_path / "r.json")]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "mission.final_action" in err


def test_summary_table_shows_outcome_and_one_row_per_animal():
    sim = {"scenario": "s", "flavor": "px4", "disturbances": 1, "protocol_events": 0, "failsafes": 0,
           "flight_time_s": 12.5,
           "animals": [{"id": "a-1", "species": "geese", "min_distance_m": 250.0, "min_horizontal_m": 250.0,
                        "alert_radius_m": 300.0, "margin_m": -50.0, "disturbances": 1}]}
    companion = {"mission_complete": False, "planning_latency_ms": {"p50": 1.0, "p99": 2.0, "count": 3},
                 "setpoint_rate_hz": 19.9, "waypoints_reached": 1, "waypoints_total": 2,
                 "safety_events": [{"time_s": 1.0, "reason": "no_path", "text": "No path"}]}
    report = build_report(sim, companion, mode="udp", classic=True)
    assert report["mission_complete"] is False and report["disturbances"] == 1
    text = summary_table(report)
    assert "classic" in text and "mission complete   NO" in text and "no_path x1" in text
    assert "a-1" in text and "-50.0" in text


def test_summary_table_gives_the_horizontal_closest_distance_the_judge_decides_on():
    # Given an animal passed 99.0 m away horizontally, 40 m above: 106.9 m slant, inside its 100 m keep-out
    sim = {"disturbances": 1, "animals": [{
        "id": "elephant-1", "species": "african_elephant", "alert_radius_m": 100.0,
        "min_horizontal_m": 99.0, "min_distance_m": 106.9, "margin_m": 6.9, "disturbances": 1}]}
    report = build_report(sim, {"mission_complete": True}, mode="lockstep")

    # When the summary table is printed
    header, row = summary_table(report).splitlines()[-2:]

    # Then its closest column is the horizontal distance, its margin negative as the disturbance says,
    # and the slant distance is the column named 3-D
    columns = header.split()
    assert columns[2:] == ["horizontal", "m", "keep-out", "m", "margin", "m", "3-D", "m", "disturbed"]
    assert row.split()[2:] == ["99.0", "100.0", "-1.0", "106.9", "1"]


def test_the_default_demo_flies_two_processes_over_udp():
    """`companion demo` starts the SITL and the companion as two
    processes over UDP loopback; --lockstep is the one-process option."""
    from companion.cli.main import build_parser
    args = build_parser().parse_args(["demo"])
    assert args.udp is True and args.speed == 8.0
    assert build_parser().parse_args(["demo", "--lockstep"]).udp is False


def test_a_scenario_waypoint_outside_the_geofence_is_refused_before_flight(tmp_path, capsys):
    # Given the short survey with its far waypoint moved beyond the config's 1000 m geofence
    data = yaml.safe_load(SHORT.read_text())
    data["mission"]["waypoints"][-1] = {"north_m": 0, "east_m": 1200}
    bad = tmp_path / "far.yaml"
    bad.write_text(yaml.safe_dump(data))
    # When the demo is asked to fly it, Then it exits 2 naming the scenario file, the key and the value
    assert main(["demo", "--lockstep", "--scenario", str(bad), "--time-limit", "3", "--report", str(tmp_path / "r.json"),
                 "--png", str(tmp_path / "m.png"), "--no-record"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    key = f"mission.waypoints[{len(data['mission']['waypoints']) - 1}]"
    assert str(bad) in line and key in line and "east_m 1200" in line
    assert not (tmp_path / "r.json").exists()


@pytest.mark.parametrize("complete, disturbances, classic, code", [
    (True, 0, False, 0),
    (True, 2, False, 1),       # completed, but it disturbed animals: a failure
    (True, 2, True, 0),        # --classic: the baseline is expected to disturb
    (False, 0, False, 1),
    (False, 0, True, 1),
    (False, 3, True, 1),
])
def test_the_demo_exit_code_is_0_only_for_a_completed_undisturbing_mission(complete, disturbances, classic, code):
    from companion.reports.demo_report import demo_exit_code
    assert demo_exit_code({"mission_complete": complete, "disturbances": disturbances}, classic=classic) == code


def test_the_udp_banner_names_each_process_by_its_own_pid():
    from companion.app.demo import banner

    # Given the SITL subprocess's pid and the companion's (this process)
    # When the UDP demo's banner is formatted
    text = banner("px4", 8.0, 14555, sim_pid=4242, companion_pid=1717, record=Path("out/demo.tlog"))

    # Then the SITL carries its pid and the companion its own
    assert text == ("demo: SITL (px4, 8x, pid 4242) -> udp 127.0.0.1:14555 -> companion (pid 1717); "
                    "recording to out/demo.tlog")
