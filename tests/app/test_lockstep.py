"""The lockstep runner (companion.app.lockstep.fly) stopped by Ctrl-C: the
flight ends where it is, and what it leaves behind is whole. Flown direct
(no MAVLink bytes in), it flies the very flight the byte pipe flies."""

import json
from pathlib import Path

import pytest

from companion.app.lockstep import EPOCH_S, fly
from companion.mavlink.tlog import read_tlog
from sim.scenario import load_scenario

SHORT = Path(__file__).resolve().parents[1] / "data" / "short_survey.yaml"
CTRL_C_AT_S = 12.0       # sim time: climbing out, the mission under way


def ctrl_c_at(t_s):
    """A world hook that raises KeyboardInterrupt, as Ctrl-C would, at sim `t_s`."""
    def hook(world, _node):
        if world.now >= t_s:
            raise KeyboardInterrupt
    return hook


def test_ctrl_c_mid_flight_returns_the_partial_report_marked_interrupted_and_a_whole_tlog(tmp_path):
    # Given the short survey flown interruptibly, recorded, with Ctrl-C 12 s into the flight
    tlog = tmp_path / "f.tlog"

    # When it is flown
    result = fly(load_scenario(SHORT), "px4", record_to=tlog, world_hook=ctrl_c_at(CTRL_C_AT_S),
                 interruptible=True)

    # Then it stops there, and says so, with the partial report of what flew until then
    assert result.interrupted and result.report["interrupted"] is True
    assert result.sim_time_s == pytest.approx(CTRL_C_AT_S, abs=0.05)
    assert result.report["mission_complete"] is False
    assert result.report["sim_time_s"] == pytest.approx(CTRL_C_AT_S, abs=0.05)
    assert result.report["path"]["takeoff_t_s"] is not None and result.report["path"]["landing_t_s"] is None
    # And the tlog is closed and whole up to that moment: no torn record, the last one at the Ctrl-C
    reader = read_tlog(tlog)
    stamps = [t - EPOCH_S for t, _ in reader]
    assert not reader.stats.truncated and reader.stats.corrupt_chunks == 0
    assert stamps[-1] == pytest.approx(CTRL_C_AT_S, abs=0.05) and stamps == sorted(stamps)
    assert {m.get_type() for _, m in read_tlog(tlog)} >= {"HEARTBEAT", "SET_POSITION_TARGET_LOCAL_NED"}


def test_a_flight_run_to_its_end_is_not_interrupted():
    # When the short survey is flown for 3 s (its time limit)
    result = fly(load_scenario(SHORT), "px4", time_limit_s=3.0, interruptible=True)

    # Then its report says it was not interrupted
    assert not result.interrupted and result.report["interrupted"] is False


def test_without_interruptible_ctrl_c_propagates_after_closing_the_tlog(tmp_path):
    # Given a flight not asked to be interruptible (a sweep's: an interrupted flight is no record)
    tlog = tmp_path / "f.tlog"

    # When Ctrl-C comes 2 s in
    with pytest.raises(KeyboardInterrupt):
        fly(load_scenario(SHORT), "px4", record_to=tlog, world_hook=ctrl_c_at(2.0))

    # Then it propagates, and the tlog is closed and readable
    reader = read_tlog(tlog)
    assert any(m.get_type() == "HEARTBEAT" for _, m in reader) and not reader.stats.truncated


@pytest.mark.parametrize("flavor", ["px4", "ardupilot"])
def test_direct_mode_flies_the_same_setpoints_to_the_same_report(flavor):
    # Given the short survey flown over MAVLink bytes and again direct (no byte round-trip in)
    def flown(direct):
        setpoints = []
        result = fly(load_scenario(SHORT), flavor, direct=direct,
                     progress=lambda world, node: setpoints.append((world.now, repr(node.last_setpoint))))
        return setpoints, json.dumps(result.report, sort_keys=True, default=str)

    # Then every setpoint, at every pass, and the judge's whole report are the same
    bytes_setpoints, bytes_report = flown(direct=False)
    direct_setpoints, direct_report = flown(direct=True)
    assert len(bytes_setpoints) > 1000
    assert direct_setpoints == bytes_setpoints
    assert direct_report == bytes_report


def test_direct_mode_has_no_bytes_to_record(tmp_path):
    with pytest.raises(ValueError, match="record_to"):
        fly(load_scenario(SHORT), "px4", direct=True, record_to=tmp_path / "f.tlog")
