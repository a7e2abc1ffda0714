"""Every failsafe, hold and stop of a lockstep flight says when, where and
why, in the lockstep report, the demo's JSON report and its summary table
(companion.reports.incidents)."""

from pathlib import Path

import numpy as np
import pytest

from companion.app.lockstep import EPOCH_S, companion_time, fly
from companion.configfiles.reader import load_species
from companion.reports.demo_report import build_report, summary_table
from companion.reports.flight_monitor import FlightMonitor
from sim.scenario import load_scenario

SHORT = Path(__file__).resolve().parents[1] / "data" / "short_survey.yaml"
CUT_AT_S = 40.0          # sim time: on the survey line, between the two waypoints
FAILSAFE_TEXT = "Failsafe: offboard control lost, rtl"


@pytest.fixture(scope="module")
def cut_off():
    """The short survey on PX4 with every packet the companion sends lost from
    40 s on (its setpoint stream starved, as a loaded machine can starve it):
    COM_OF_LOSS_T (1 s) later PX4 takes its offboard-loss failsafe (hold 5 s,
    then RTL), and the companion, seeing the mode change, stops."""
    species = load_species()
    monitor = FlightMonitor(species, sim_epoch_s=EPOCH_S)
    result = fly(load_scenario(SHORT), "px4", species=species, time_limit_s=50.0,
                 drop_commands=lambda t: t >= CUT_AT_S,
                 progress=lambda world, node: monitor.observe(node, companion_time(world.now)))
    demo = build_report(result.report, monitor.companion_part(), mode="lockstep")
    return result, demo


def by_kind(incidents, kind):
    return [i for i in incidents if i["kind"] == kind]


def test_the_failsafe_says_when_where_and_what_the_autopilot_said(cut_off):
    result, _ = cut_off

    # Then the report lists the failsafe 1 s after the cut, what PX4 took and said, where the drone was
    (failsafe,) = by_kind(result.report["incidents"], "failsafe")
    assert failsafe["sim_time_s"] == pytest.approx(CUT_AT_S + 1.0, abs=0.05)
    assert failsafe["what"] == "offboard control lost -> rtl"
    assert failsafe["autopilot_text"] == FAILSAFE_TEXT
    track = np.array(result.report["path"]["track"])
    k = int(np.argmin(abs(track[:, 0] - failsafe["sim_time_s"])))
    where = failsafe["position"]
    assert where["north_m"] == pytest.approx(track[k, 1], abs=6.0)     # 1 s of track sampling at 5 m/s
    assert where["east_m"] == pytest.approx(track[k, 2], abs=6.0)
    assert where["alt_m"] == pytest.approx(20.0, abs=1.0)
    # And the companion did not cause it: it never stopped of its own accord
    assert failsafe["companion_reason"] is None


def test_the_companions_stop_says_its_safety_reason_and_the_autopilot_text_that_came_with_it(cut_off):
    result, _ = cut_off
    (failsafe,) = by_kind(result.report["incidents"], "failsafe")

    # Then the companion's stop follows the failsafe, with its reason, its words and the autopilot's
    (stop,) = by_kind(result.report["incidents"], "stop")
    assert failsafe["sim_time_s"] <= stop["sim_time_s"] <= failsafe["sim_time_s"] + 1.1   # the next HEARTBEAT
    assert stop["companion_reason"] == "pilot_mode_change"
    assert stop["what"] == "Mode AUTO.RTL: companion stopped"
    assert stop["autopilot_text"] == FAILSAFE_TEXT
    assert stop["position"]["alt_m"] == pytest.approx(20.0, abs=1.0)
    assert stop["position"]["east_m"] == pytest.approx(failsafe["position"]["east_m"], abs=6.0)


def test_the_companions_hold_says_why_where_and_for_how_long(cut_off):
    result, _ = cut_off

    # Then the wait for the first plan at the top of the climb is a hold with its reason and its length
    (hold,) = by_kind(result.report["incidents"], "hold")
    assert hold["companion_reason"] == "no_plan" and hold["what"] == "Waiting for a plan: holding"
    assert hold["position"]["alt_m"] == pytest.approx(20.0, abs=1.0) and 0 < hold["duration_s"] < 1.0


def test_the_demo_report_and_its_summary_table_carry_them_too(cut_off):
    result, demo = cut_off

    # Then the demo's JSON report has the same incidents as the lockstep report (both on the sim's clock)
    assert demo["incidents"] == result.report["incidents"]

    # And its summary table counts them and gives one line each: when, what, where, why
    text = summary_table(demo)
    assert "failsafes          1, holds 1, stops 1" in text
    (failsafe,) = by_kind(demo["incidents"], "failsafe")
    (line,) = [ln for ln in text.splitlines() if " failsafe " in ln]
    assert f"t {failsafe['sim_time_s']:7.1f} s  failsafe" in line
    assert "offboard control lost -> rtl" in line and f'autopilot: "{FAILSAFE_TEXT}"' in line
    assert " alt  20.0 m" in line and "N " in line and " E " in line
    (line,) = [ln for ln in text.splitlines() if " stop " in ln]
    assert "companion: pilot_mode_change" in line and "Mode AUTO.RTL: companion stopped" in line
