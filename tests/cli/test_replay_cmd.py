"""`companion replay`: real logs against overlays, from the command line."""

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from companion.cli import main as cli
from companion.cli.replay import ProgressBar
from companion.mavlink import dialect
from companion.replay.log_replay import replay_log
from companion.replay.report import to_report
from companion.replay.results import CommandTrace, CoreReplay
from companion.replay.summary import describe
from tests.shared_data import LOGS as SHARED_LOGS

ROOT = Path(__file__).resolve().parents[2]
LOGS = SHARED_LOGS
DRONEKIT = LOGS / "arducopter_quad_flight_dronekit.tlog"
QUADPLANE = LOGS / "arduplane_quadplane_sitl_vtol.tlog"
FSBATT = LOGS / "arducopter_quad_ground_fsbatt.tlog"
CUBEORANGE = LOGS / "px4_cubeorange_vtol_hover.ulg"
ON_PATH = ROOT / "configs" / "overlays" / "dronekit_on_path.yaml"
FAR = ROOT / "configs" / "overlays" / "dronekit_far.yaml"

needs_logs = pytest.mark.skipif(not LOGS.is_dir(), reason="real logs not present")


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(["replay", *map(str, argv)])
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def on_path(tmp_path_factory):
    d = tmp_path_factory.mktemp("on_path")
    # --no-core: the companion's commanded path (node_replay, tens of seconds
    # over this 10-minute flight) is another module's test.
    code, out, err = run_cli(DRONEKIT, "--scenario", ON_PATH, "--no-core",
                             "--report", d / "r.json", "--png", d / "r.png")
    return code, out, err, json.loads((d / "r.json").read_text()), d / "r.png"


@pytest.fixture(scope="module")
def far():
    code, out, err = run_cli(DRONEKIT, "--scenario", FAR, "--json", "--no-core")
    return code, json.loads(out)


@needs_logs
def test_an_animal_on_the_flown_path_is_reported_disturbed_and_the_replay_exits_1(on_path):
    code, _out, _err, report, _png = on_path
    assert code == 1 and report["disturbed"] is True      # reported in full, then exit 1: animals were disturbed
    koala = next(a for a in report["animals"] if a["id"] == "koala-1")
    assert koala["disturbed"] and koala["events"]
    assert koala["min_distance_3d_m"] < koala["alert_radius_m"]
    assert koala["min_horizontal_m"] < 1.0       # it sits on the track


@needs_logs
def test_animals_far_away_are_reported_undisturbed(far):
    code, report = far
    assert code == 0 and report["disturbed"] is False
    assert len(report["animals"]) == 4
    assert all(not a["disturbed"] and a["margin_m"] > 400 for a in report["animals"])


@needs_logs
def test_the_summary_table_lists_each_animal_against_its_radius(on_path):
    _code, out, _err, _report, _png = on_path
    assert "animal" in out and "min 3-D m" in out and "radius m" in out
    koala_line = next(line for line in out.splitlines() if line.strip().startswith("koala-1"))
    assert "koala" in koala_line and "50" in koala_line and "YES" in koala_line
    assert "result: 2 of 2 animals disturbed" in out


@needs_logs
def test_the_summary_says_what_was_skipped_in_the_log(on_path):
    _code, out, _err, report, _png = on_path
    assert "1314 corrupt chunks" in out and "replayed up to the cut" in out
    assert report["stats"]["corrupt_chunks"] == 1314 and report["stats"]["truncated"] is True
    assert report["trajectory"]["source"] == "LOCAL_POSITION_NED" and report["trajectory"]["samples"] == 1161


@needs_logs
def test_the_png_draws_the_track(on_path):
    *_, png = on_path
    with Image.open(png) as image:
        assert image.format == "PNG" and min(image.size) > 200
        pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    flown_track_blue = (30, 90, 220)
    assert np.any(np.all(pixels == flown_track_blue, axis=1))


@needs_logs
def test_json_output_is_one_object_with_warnings_for_a_non_multicopter():
    code, out, _err = run_cli(CUBEORANGE, "--json")
    report = json.loads(out)
    assert code == 0
    assert report["is_multicopter"] is False and report["mav_type"] == 22
    assert any("not a multicopter" in w for w in report["warnings"])
    assert report["overlay"] is None and report["animals"] == []


@needs_logs
def test_a_log_without_position_says_what_it_is_then_fails_naming_the_file():
    code, out, err = run_cli(FSBATT)
    assert code == 2
    assert "format tlog" in out and "QUADROTOR" in out
    assert str(FSBATT) in err and "no usable position" in err


def test_an_empty_log_fails_naming_the_file(tmp_path):
    empty = tmp_path / "flight.tlog"
    empty.write_bytes(b"")
    code, _out, err = run_cli(empty)
    assert code == 2 and str(empty) in err and "empty" in err


@needs_logs
@pytest.mark.parametrize("text, key", [
    ("animals: []\nspeed_up: 2\n", "speed_up"),
    ("animals:\n  - {id: a, species: not_a_species, north_m: 0, east_m: 0}\n", "animals[0].species"),
    ("seed: many\n", "seed"),
])
def test_a_bad_overlay_fails_naming_the_file_and_key(tmp_path, text, key):
    overlay = tmp_path / "overlay.yaml"
    overlay.write_text(text)
    code, _out, err = run_cli(QUADPLANE, "--scenario", overlay, "--no-core")
    assert code == 2 and str(overlay) in err and key in err


@needs_logs
def test_without_an_overlay_the_track_is_still_summarised():
    code, out, _err = run_cli(QUADPLANE)
    assert code == 0
    assert "trajectory: LOCAL_POSITION_NED, 807 samples" in out
    assert "NOT a multicopter" in out and "no overlay" in out


# ---- progress bar ------------------------------------------------------------------

class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_progress_stays_silent_for_quick_work_then_draws_a_bar():
    clock, stream = FakeClock(), io.StringIO()
    bar = ProgressBar(stream, delay_s=2.0, enabled=True, clock=clock)
    reading = bar.stage("reading log", 0.0, 0.5)
    reading(0.5)
    assert stream.getvalue() == ""               # under 2 s: nothing
    clock.now = 3.0
    reading(1.0)
    assert "50%" in stream.getvalue() and "reading log" in stream.getvalue()
    bar.stage("animals", 0.5, 1.0)(1.0)
    assert "100%" in stream.getvalue()
    bar.close()
    assert stream.getvalue().endswith("\r")


def test_progress_is_off_when_stderr_is_not_a_terminal():
    clock, stream = FakeClock(), io.StringIO()   # StringIO.isatty() is False
    bar = ProgressBar(stream, clock=clock)
    clock.now = 100.0
    bar.update(0.5)
    bar.close()
    assert stream.getvalue() == ""


# ---- the companion core: called for our own tlogs, stand-ins injected here ------------

def companion_tlog(path: Path) -> Path:
    """A few seconds of our own kind of recording: an autopilot (1/1, PX4 quad)
    and a companion (1/191, ONBOARD_CONTROLLER) heartbeating, positions flowing."""
    mav = dialect.MAVLink(None, srcSystem=1, srcComponent=1)
    companion = dialect.MAVLink(None, srcSystem=1, srcComponent=191)
    with path.open("wb") as f:
        for k in range(50):
            t_us = 1_700_000_000_000_000 + k * 100_000
            packets = [mav.local_position_ned_encode(k * 100, 0.5 * k, 0.0, -10.0, 5.0, 0.0, 0.0).pack(mav)]
            if k % 10 == 0:
                packets.append(mav.heartbeat_encode(2, 12, 0, 0, 4).pack(mav))
                packets.append(companion.heartbeat_encode(18, 8, 0, 0, 4).pack(companion))
            for p in packets:
                f.write(t_us.to_bytes(8, "big") + p)
    return path


def test_our_own_tlog_with_the_core_skipped_reports_the_track_only(tmp_path):
    log = companion_tlog(tmp_path / "own.tlog")
    result = replay_log(log, replay_own=None, commands_along=None)
    assert result.trajectory.stats.has_companion
    assert result.core is None and result.core_note == "" and result.core_error == ""
    assert len(result.trajectory) == 50


def test_our_own_tlog_goes_through_the_node_replay_when_it_exists(tmp_path):
    log = companion_tlog(tmp_path / "own.tlog")
    calls = []

    def replay_own(log_path, config, progress):
        # A working stand-in with the hook's signature: counts the recorded setpoints (none here).
        calls.append(log_path)
        return CoreReplay(recorded_setpoints=0, regenerated_setpoints=0, identical=True)

    result = replay_log(log, replay_own=replay_own)
    assert calls == [log]
    assert result.core.identical and result.core_note == ""


def test_other_peoples_logs_never_call_the_core_replay(tmp_path):
    log = tmp_path / "theirs.tlog"
    mav = dialect.MAVLink(None, srcSystem=1, srcComponent=1)
    with log.open("wb") as f:
        for k in range(5):
            for p in (mav.heartbeat_encode(2, 3, 0, 0, 4).pack(mav),
                      mav.local_position_ned_encode(k * 100, k, 0, -3, 0, 0, 0).pack(mav)):
                f.write((1_700_000_000_000_000 + k * 100_000).to_bytes(8, "big") + p)

    def replay_own(*_args):
        raise AssertionError("not our log")

    result = replay_log(log, replay_own=replay_own)
    assert result.core is None and result.core_note == ""


def test_the_companions_commands_are_judged_against_the_same_animals(tmp_path):
    # The flown track (north 0 -> 4.9 m, 10 m up) passes over a koala; a
    # commands_along stand-in with the hook's signature keeps 80 m east of it.
    log = companion_tlog(tmp_path / "own.tlog")
    overlay = tmp_path / "overlay.yaml"
    overlay.write_text("animals:\n  - {id: k, species: koala, north_m: 2, east_m: 0}\n")

    def commands_along(trajectory, animals, species, config):
        return CommandTrace(trajectory.time_s, trajectory.north_m, trajectory.east_m + 80.0,
                            trajectory.down_m, note="80 m east")

    result = replay_log(log, overlay_path=overlay, replay_own=None, commands_along=commands_along)
    (flown,) = result.exposure.animals
    (ours,) = result.commands_exposure.animals
    assert flown.disturbed and not ours.disturbed
    assert ours.min_horizontal_m == pytest.approx(80.0)
    report = to_report(result)
    assert report["commands"]["samples"] == 50
    assert report["animals"][0]["companion"]["disturbed"] is False
    assert "companion commands: 50 setpoints (80 m east)" in describe(result)


@needs_logs
def test_a_bad_step_fails_naming_the_option():
    code, _out, err = run_cli(QUADPLANE, "--scenario", FAR, "--dt", "0", "--no-core")
    assert code == 2 and "--dt" in err


@needs_logs
def test_a_fixed_step_is_used_and_reported(tmp_path):
    code, out, _err = run_cli(QUADPLANE, "--scenario", FAR, "--dt", "0.5", "--json", "--no-core")
    report = json.loads(out)
    assert code == 0 and report["overlay"]["dt_s"] == 0.5
    assert report["overlay"]["steps"] == 417          # 0.009 .. 207.602 s every 0.5 s, plus the last sample
    assert "written for arducopter_quad_flight_dronekit.tlog" in report["note"]


def test_a_failing_core_replay_is_reported_without_losing_the_track(tmp_path):
    log = companion_tlog(tmp_path / "own.tlog")

    def replay_own(*_args):
        raise IndexError("tuple index out of range")

    result = replay_log(log, replay_own=replay_own)
    assert result.core is None and "IndexError" in result.core_error
    assert len(result.trajectory) == 50
    assert "FAILED: core replay failed" in describe(result)
    assert to_report(result)["core_error"].startswith("core replay failed")
