"""companion.replay.rerun: our own flights re-run through the core, and what
the companion would have commanded along somebody else's flight.

The own-flight tests record short lockstep flights of tests/data/replay_short.yaml
(a survey leg past a koala) with the config in tests/data/replay_short_config.yaml
(2 m cells, the scenario's mission), once per flavor per test session.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil

from companion.app.lockstep import LockstepResult, companion_config, companion_time, fly
from companion.cli import main as cli
from companion.configfiles.loader import load_config
from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig, MissionConfig, TracksConfig, Waypoint
from companion.core.errors import InvalidInput, LogError
from companion.core.messages import AnimalObservation
from companion.core.node import Node
from companion.logs import read_trajectory
from companion.logs.trajectory import Trajectory
from companion.mavlink import dialect
from companion.mavlink.bridge import CompanionBridge
from companion.mavlink.codec import Codec
from companion.mavlink.outbound import observation_to_animal_track
from companion.mavlink.recorder import TlogRecorder
from companion.replay.overlay import load_overlay
from companion.replay.rerun import commands_along, replay_own
from companion.replay.results import CommandTrace, CoreReplay
from sim.scenario import load_scenario
from tests.shared_data import LOGS

DATA = Path(__file__).resolve().parents[1] / "data"
SCENARIO = DATA / "replay_short.yaml"
CONFIG = DATA / "replay_short_config.yaml"
DRONEKIT = LOGS / "arducopter_quad_flight_dronekit.tlog"
FLIGHT_S = 32.0                     # the mission starts at ~15 s; the koala bends the route at once
SETPOINT = "SET_POSITION_TARGET_LOCAL_NED"


def flown_config() -> CompanionConfig:
    scenario = load_scenario(SCENARIO)
    base = load_config(CONFIG).config
    config = companion_config(scenario, base)
    assert config == base, "the test config must carry the scenario's mission (so the CLI replay can use it)"
    return config


@dataclasses.dataclass(frozen=True)
class Flight:
    flavor: str
    path: Path
    result: LockstepResult


@pytest.fixture(scope="module", params=["px4", "ardupilot"])
def flight(request, tmp_path_factory) -> Flight:
    """A short lockstep flight, recorded."""
    path = tmp_path_factory.mktemp(f"flight_{request.param}") / "f.tlog"
    result = fly(load_scenario(SCENARIO), request.param, load_config(CONFIG).config, record_to=path,
                 time_limit_s=FLIGHT_S)
    assert result.node.phase.value == "mission"     # flying the leg past the koala when the recording ends
    return Flight(request.param, path, result)


@pytest.fixture(scope="module")
def same(flight) -> CoreReplay:
    """The flight replayed with the config it was flown with."""
    return replay_own(flight.path, flown_config(), None)


def recorded_counts(path: Path, component: int = 191) -> dict[str, int]:
    """Outbound messages per type, read with pymavlink (independent of
    companion.mavlink.tlog); its default dialect, so pymavlink's process-wide dialect
    is left as other tests expect it."""
    counts: dict[str, int] = {}
    conn = mavutil.mavlink_connection(str(path), dialect="ardupilotmega", robust_parsing=True)
    while (msg := conn.recv_match()) is not None:
        if msg.get_type() != "BAD_DATA" and msg.get_srcComponent() == component:
            counts[msg.get_type()] = counts.get(msg.get_type(), 0) + 1
    return counts


# ---- our own flights -------------------------------------------------------------

def test_replay_with_the_flown_config_regenerates_every_setpoint_identically(flight, same):
    # Given a recorded lockstep flight
    # When it is replayed with the config it was flown with
    path, result = flight.path, same
    assert isinstance(result, CoreReplay)
    expected = recorded_counts(path)

    # Then every setpoint, command, status text and heartbeat pymavlink reads in the log is regenerated alike
    assert result.recorded_setpoints == expected[SETPOINT] > 300
    assert result.regenerated_setpoints == result.recorded_setpoints
    assert result.identical and result.differences == ()
    details = result.details
    assert details["all_outbound_identical"]
    for kind in ("COMMAND_LONG", "STATUSTEXT", "HEARTBEAT"):
        assert details["counts"][kind]["recorded"] == expected[kind]
        assert details["counts"][kind]["regenerated"] == expected[kind]
        assert details["counts"][kind]["mismatched"] == 0

    # And the same bytes go on the wire, sequence numbers included: no divergence at all
    assert details["byte_identical_packets"] == sum(expected.values())
    assert details["first_divergence_s"] is None
    assert details["divergence"]["max_horizontal_m"] == 0.0
    json.dumps(details)


def test_replay_with_classic_planning_differs_and_says_where(flight, same):
    # Given a recorded lockstep flight
    path = flight.path

    # When it is replayed with classic planning (n = 0)
    classic = dataclasses.replace(flown_config(), planner=dataclasses.replace(flown_config().planner, classic=True))
    result = replay_own(path, classic, None)

    # Then it differs, at the same ticks, and says at what times and in what
    assert not result.identical
    assert result.regenerated_setpoints == result.recorded_setpoints    # open loop: the same ticks
    assert 0 < len(result.differences) <= 10
    assert all(d.startswith("t=") and " s: " in d for d in result.differences)
    assert any("setpoint" in d for d in result.differences)
    details = result.details

    # And before the mission (take-off) both configs command the same; the
    # planners differ from the mission's first plan on
    mission_start_s = next(t for t, text in _events(path) if "mission started" in text)
    assert details["first_divergence_s"] >= mission_start_s - 1.0
    div = details["divergence"]
    assert div["differing_setpoints"] > 100
    assert div["spans"] and div["spans"][0]["start_s"] >= mission_start_s - 1.0

    # And n = 0 flies straight at the goal while the disk keep-out swings west of the koala
    assert div["max_heading_difference_deg"] > 20
    assert div["max_velocity_difference_m_s"] > 1.0
    assert div["max_horizontal_m"] > 0.0
    assert same.details["divergence"]["differing_setpoints"] == 0
    json.dumps(details)


def _events(path: Path) -> list[tuple[float, str]]:
    """(log time, STATUSTEXT) of the companion, read with pymavlink."""
    out, first = [], None
    conn = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    while (msg := conn.recv_match()) is not None:
        first = msg._timestamp if first is None else first
        if msg.get_type() == "STATUSTEXT" and msg.get_srcComponent() == 191:
            out.append((msg._timestamp - first, msg.text))
    return out


def test_replay_with_the_default_config_differs_from_a_flight_flown_with_a_mission(flight):
    """config=None is CompanionConfig(): no survey waypoints, so it cannot
    regenerate a flight that flew one; the caller must pass the flown config."""
    # When a flight flown with a mission is replayed with the default config
    result = replay_own(flight.path, None, None)

    # Then it differs
    assert not result.identical


def test_a_log_without_our_component_is_refused_naming_the_file():
    # Given a log of a ground station and an autopilot, with no companion in it
    log = LOGS / "arducopter_quad_ground_fsbatt.tlog"    # a GCS and an autopilot only
    if not log.is_file():
        pytest.skip(f"{log} not present")

    # When it is replayed
    # Then it is refused, naming the file and the missing component
    with pytest.raises(LogError, match="fsbatt.tlog.*component 191"):
        replay_own(log, None, None)


def test_truncated_log_replays_up_to_the_cut(flight, same, tmp_path):
    # Given a recorded flight, cut off inside a record
    path = flight.path
    data = path.read_bytes()
    cut = tmp_path / "cut.tlog"
    cut.write_bytes(data[: int(len(data) * 0.6) + 5])        # ends inside a record

    # When it is replayed
    result = replay_own(cut, flown_config(), None)

    # Then it is identical up to the cut, and says it was truncated
    assert result.details["truncated"]
    assert "truncated" in result.details["note"]
    assert result.identical
    assert 0 < result.recorded_setpoints < same.recorded_setpoints
    assert result.recorded_setpoints == recorded_counts(cut)[SETPOINT]


def test_log_cut_between_the_packets_of_one_tick_compares_what_was_written(flight, tmp_path):
    """A log cut at a record boundary inside a tick (the heartbeat of a tick
    written, its setpoint not): the regenerated tick's extra packets are not
    counted as differences, and the details say so."""
    # Given a recorded flight, cut between the packets of one tick
    path = flight.path
    records = _record_bounds(path)
    # Find a tick with two outbound packets and cut after the first.
    for (_start, end, stamp, comp), (_s2, _end2, stamp2, comp2) in zip(records, records[1:]):  # noqa: B007 (`end` is read after the break)
        if comp == comp2 == 191 and stamp == stamp2:
            break
    else:
        pytest.fail("no tick with two outbound packets")
    cut = tmp_path / "cut.tlog"
    cut.write_bytes(path.read_bytes()[:end])

    # When it is replayed
    result = replay_own(cut, flown_config(), None)

    # Then it is not truncated, the cut tick is counted, and everything written is identical
    assert not result.details["truncated"]
    assert result.details["last_tick_cut"] >= 1
    assert result.identical and result.details["all_outbound_identical"]


def _record_bounds(path: Path) -> list[tuple[int, int, int, int]]:
    """(start, end, stamp_us, source component) of every record, by walking the framing."""
    data = path.read_bytes()
    out, pos = [], 0
    while pos + 10 <= len(data):
        stamp = int.from_bytes(data[pos:pos + 8], "big")
        magic, length = data[pos + 8], data[pos + 9]
        assert magic == 0xFD            # our recorder writes MAVLink 2 only
        incompat = data[pos + 10]
        total = 10 + length + 2 + (13 if incompat & 1 else 0)
        comp = data[pos + 8 + 6]
        out.append((pos, pos + 8 + total, stamp, comp))
        pos += 8 + total
    return out


def test_cli_replay_of_our_own_flight_reports_an_identical_core_replay(flight, tmp_path, capsys):
    """`companion replay F.tlog --config C.yaml --json --report R.json`."""
    # Given a recorded flight
    path = flight.path
    report = tmp_path / "r.json"

    # When `companion replay` runs on it with the flown config
    assert cli.main(["replay", str(path), "--config", str(CONFIG), "--json", "--report", str(report),
                     "--no-progress"]) == 0

    # Then it prints and writes an identical core replay, with every setpoint regenerated
    printed = json.loads(capsys.readouterr().out)
    core = printed["core_replay"]
    assert core["identical"] is True
    assert core["recorded_setpoints"] == core["regenerated_setpoints"] == recorded_counts(path)[SETPOINT]
    assert json.loads(report.read_text())["core_replay"] == core


def test_a_daemon_shutdown_at_the_end_of_the_log_is_regenerated(flight, tmp_path):
    """The daemon's last packets come from Node.shutdown (hold, and a
    STATUSTEXT), not from a tick: the replay regenerates them the same way."""
    # Given a recorded flight that ends with the daemon's shutdown: the hold command and its status text
    node = flight.result.node      # the flown node, where the recording stopped (no other test uses it)
    bridge = CompanionBridge(node)
    now = companion_time(flight.result.sim_time_s + 0.004)    # the daemon's next loop pass
    tail = tmp_path / "shutdown.tlog"         # a recorder starts a fresh file: record the tail, then join
    recorder = TlogRecorder(tail, fsync=False)
    for item in node.shutdown(now):           # as companion.runtime.daemon.Daemon.shutdown does
        recorder.record(now, bridge.codec.encode(bridge.to_message(item)))
    recorder.close()
    path = tmp_path / "with_shutdown.tlog"
    path.write_bytes(flight.path.read_bytes() + tail.read_bytes())

    # When it is replayed
    result = replay_own(path, flown_config(), None)

    # Then the shutdown is regenerated too, and the node ends stopped
    assert result.identical and result.details["all_outbound_identical"]
    counts = result.details["counts"]
    assert counts["STATUSTEXT"]["recorded"] == recorded_counts(flight.path)["STATUSTEXT"] + 1
    assert counts["COMMAND_LONG"]["recorded"] == recorded_counts(flight.path)["COMMAND_LONG"] + 1
    assert result.details["final_phase"] == "stopped"


def _session(path: Path, config: CompanionConfig, script: dict[float, list[bytes]], duration_s: float) -> Node:
    """Drive a node as the daemon does (receive a pass's packets, then tick,
    every 20 ms), recording every packet: a synthetic own tlog."""
    from companion.mavlink.driver import Driver, Port
    from companion.mavlink.transport import MemoryPipe

    recorder = TlogRecorder(path, fsync=False)
    node = Node(config, load_species())
    bridge = CompanionBridge(node)
    pipe = MemoryPipe()
    driver = Driver(bridge, [Port("autopilot", pipe, bridge.codec.decode_packets)],
                    record=lambda t, raw, _out: recorder.record(t, raw))
    by_tick: dict[int, list[bytes]] = {}
    for t, packets in script.items():
        by_tick.setdefault(round(t / 0.02), []).extend(packets)
    for k in range(round(duration_s / 0.02)):
        now = companion_time(k * 0.02)
        for raw in by_tick.get(k, []):
            pipe.put(raw)
        driver.step(now)
        pipe.take()
    recorder.close()
    return node


def test_a_track_expired_in_a_tick_that_sent_nothing_replays_identically(tmp_path):
    """ArduPilot, the pilot selects GUIDED while LOCAL_POSITION_NED is stale
    (no setpoint ever sent: the companion is blind and sends nothing); an
    elephant's track times out in one of those silent ticks, then the same
    track id reports 160 m away; telemetry comes back."""
    # Given a node on ArduPilot, blind while the elephant's track times out and comes back 160 m away
    config = CompanionConfig(mission=MissionConfig(takeoff_alt_m=20, waypoints=(Waypoint(north_m=100.0, east_m=0.0),)),
                             tracks=TracksConfig(track_timeout_s=3.0))
    autopilot, detector = Codec(1, 1), Codec(1, 100)

    def heartbeat(copter_mode):       # ArduCopter quad, armed, custom mode (GUIDED = 4, LOITER = 5)
        return autopilot.encode(dialect.MAVLink_heartbeat_message(2, 3, 1 | 128, copter_mode, 4, 3))

    def position(t):
        return autopilot.encode(dialect.MAVLink_local_position_ned_message(int(t * 1000), 0.0, 0.0, -20.0, 0, 0, 0))

    def track(t, north_m, east_m):
        obs = AnimalObservation(companion_time(t), 1, "african_elephant", north_m, east_m, 0.0, source_component=100)
        return detector.encode(observation_to_animal_track(obs))

    script: dict[float, list[bytes]] = {}
    for t in range(8):
        script.setdefault(float(t), []).append(heartbeat(5 if t < 2 else 4))     # GUIDED from t = 2 s
    for k in [*range(1, 11), *range(51, 81)]:                                    # no position 1.0 .. 5.1 s
        script.setdefault(k / 10, []).append(position(k / 10))
    script.setdefault(1.5, []).append(track(1.5, 50.0, -150.0))
    script.setdefault(4.8, []).append(track(4.8, 50.0, 10.0))     # expired at 4.52 s; back 160 m away
    path = tmp_path / "corner.tlog"

    # When the session is recorded and replayed
    flown = _session(path, config, script, 8.0)
    result = replay_own(path, config, None)

    # Then the flight took the late report, and the replay is identical
    assert flown.tracks.rejections == {}                          # the flight took the 4.8 s report
    assert result.identical, result.differences[:3]


# ---- what the companion would have commanded along a real flight ---------------

@pytest.fixture(scope="module")
def dronekit() -> Trajectory:
    if not DRONEKIT.is_file():
        pytest.skip(f"{DRONEKIT} not present")
    return read_trajectory(DRONEKIT)


def window(trajectory: Trajectory, start_s: float, end_s: float) -> Trajectory:
    keep = (trajectory.time_s >= start_s) & (trajectory.time_s <= end_s)
    return Trajectory(trajectory.time_s[keep], trajectory.north_m[keep], trajectory.east_m[keep],
                      trajectory.down_m[keep], trajectory.source, trajectory.stats, trajectory.file)


def test_commands_along_a_real_flight_keep_outside_the_keep_out_the_flown_track_went_through(dronekit):
    # Given a real flight whose westward excursion went through a koala's keep-out, below its lid
    overlay, species = load_overlay(DATA / "overlay_dronekit_edge.yaml", None)
    (koala,) = overlay.animals
    radius = species.get(koala.species).alert_radius_m
    part = window(dronekit, 660.0, 700.0)        # a westward excursion toward the koala

    # When the companion's commands along it are computed
    trace = commands_along(part, list(overlay.animals), species, None, seed=overlay.seed)

    # Then they come at 2 Hz of log time, ending at the track's last sample
    assert isinstance(trace, CommandTrace)
    steps = np.diff(trace.time_s)               # 2 Hz of log time, and the track's last sample
    assert trace.time_s.size == 81 and np.all(steps[:-1] == pytest.approx(0.5)) and 0 < steps[-1] <= 0.5
    assert trace.time_s[-1] == part.time_s[-1]
    assert "2 Hz" in trace.note

    # And the flown track went inside the keep-out, while the commands keep outside it, in the air
    flown = part.at(trace.time_s)
    flown_distance = np.hypot(flown[:, 0] - koala.north_m, flown[:, 1] - koala.east_m)
    commanded_distance = np.hypot(trace.north_m - koala.north_m, trace.east_m - koala.east_m)
    assert -part.down_m.max() < species.get(koala.species).min_altitude_m   # below the lid all along
    assert np.sum(flown_distance < radius) >= 10                             # the flight went inside
    assert commanded_distance.min() > radius                                 # the companion would not have
    assert np.all(np.isfinite(trace.down_m)) and np.all(trace.down_m < 0)    # and stays in the air


def test_commands_along_from_a_take_off_inside_a_keep_out_escape_it_and_stay_out(dronekit):
    """configs/overlays/dronekit_on_path.yaml puts a koala where the
    flight took off and flew (all of it within its 50 m): the companion,
    starting there, leads out along the shortest way and then stays out
    while the goal (the flown track 10 s ahead) stays inside."""
    # Given a real flight that took off and flew within a koala's keep-out
    overlay, species = load_overlay(Path(__file__).parents[2] / "configs/overlays/dronekit_on_path.yaml", None)
    koala = next(a for a in overlay.animals if a.species == "koala")
    radius = species.get("koala").alert_radius_m
    part = window(dronekit, 0.0, 500.0)

    # When the companion's commands along it are computed
    trace = commands_along(part, list(overlay.animals), species, None, seed=overlay.seed)

    # Then they start inside, lead out within 30 s moving away all the while, and never go back in
    distance = np.hypot(trace.north_m - koala.north_m, trace.east_m - koala.east_m)
    flown = part.at(trace.time_s)
    assert np.all(np.hypot(flown[:, 0] - koala.north_m, flown[:, 1] - koala.east_m) < radius)
    assert distance[0] < radius                              # it starts where the flight did
    out = int(np.argmax(distance >= radius))
    assert 0 < out and trace.time_s[out] - trace.time_s[0] < 30.0      # out within 30 s (caution-ring speed)
    assert np.all(np.diff(distance[:out + 1]) >= -0.05)                 # moving away all the while
    assert np.all(distance[out:] >= radius)                             # and never back in


def test_commands_along_with_the_vehicle_at_the_flown_position_hug_the_flown_track(dronekit):
    """vehicle="flown": guidance leads the position setpoint only lead_time_s
    ahead of the vehicle, so the commanded positions stay next to the flown ones."""
    # Given a real flight and the companion's vehicle placed at the flown position
    overlay, species = load_overlay(DATA / "overlay_dronekit_edge.yaml", None)
    part = window(dronekit, 640.0, 660.0)

    # When its commands along the flight are computed
    trace = commands_along(part, list(overlay.animals), species, None, seed=overlay.seed, vehicle="flown")

    # Then they stay within the guidance lead of the flown track
    flown = part.at(trace.time_s)
    config = CompanionConfig()
    lead_m = config.guidance.max_speed_m_s * config.guidance.lead_time_s
    assert np.hypot(trace.north_m - flown[:, 0], trace.east_m - flown[:, 1]).max() <= lead_m + 1e-6
    assert "flown position" in trace.note


def test_commands_along_far_from_every_animal_follow_the_flown_track(dronekit):
    """With the only animal far away nothing is avoided: the companion's
    vehicle chases the flown track (within its cruise-speed lag)."""
    # Given a real flight with the only animal far away
    overlay, species = load_overlay(Path(__file__).parents[2] / "configs/overlays/dronekit_far.yaml", None)
    part = window(dronekit, 640.0, 700.0)

    # When the companion's commands along it are computed
    trace = commands_along(part, list(overlay.animals), species, None, seed=overlay.seed)

    # Then they start where the flight did and chase the flown track
    goal = part.at(np.minimum(trace.time_s + 10.0, part.time_s[-1]))
    gap = np.hypot(trace.north_m - goal[:, 0], trace.east_m - goal[:, 1])
    flown_speed = np.hypot(np.diff(part.north_m), np.diff(part.east_m)) / np.diff(part.time_s)
    # never farther from its goal than the goal moves in the look-ahead plus a cruise-speed lag
    assert gap.max() <= 10.0 * flown_speed.max() + 20.0
    assert math.isclose(trace.north_m[0], part.north_m[0]) and math.isclose(trace.east_m[0], part.east_m[0])


def test_commands_along_rejects_a_bad_step(dronekit):
    with pytest.raises(InvalidInput, match="step_s"):
        commands_along(window(dronekit, 640.0, 650.0), [], None, None, step_s=0.0)
    with pytest.raises(InvalidInput, match="vehicle"):
        commands_along(window(dronekit, 640.0, 650.0), [], None, None, vehicle="teleport")
