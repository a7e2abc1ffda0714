"""The daemon shell: its clock, and one real loop against the SITL over UDP
(sim.server in a thread, at 4x): it binds to the autopilot, streams, stops
cleanly on request, and its .tlog holds what crossed the wire."""

import math
import socket
import threading
import time

import pytest

from companion.core.config import CompanionConfig, MissionConfig, RecordingConfig, Waypoint
from companion.configfiles.reader import load_species
from companion.runtime.daemon import AnchoredClock, Daemon
from companion.core.node import Phase
from companion.mavlink.tlog import read_tlog
from sim.scenario import load_scenario
from sim.server import SimServer, parse_endpoint
from sim.world import World

SPEED = 4.0


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_clock_is_unix_time_in_whole_microseconds():
    clock = AnchoredClock()
    now = clock()
    assert abs(now - time.time()) < 0.5
    assert round(now * 1e6) == pytest.approx(now * 1e6, abs=1e-3)
    assert clock() >= now


def test_sped_up_clock_runs_k_times_faster():
    clock = AnchoredClock(speed=10.0)
    t0, w0 = clock(), time.monotonic()
    time.sleep(0.2)
    assert (clock() - t0) / (time.monotonic() - w0) == pytest.approx(10.0, rel=0.2)
    with pytest.raises(ValueError):
        AnchoredClock(speed=0.0)


@pytest.fixture
def sitl():
    port = free_udp_port()
    world = World.from_scenario(load_scenario("tests/data/short_survey.yaml"), "px4")
    server = SimServer(world, [parse_endpoint(f"udpout:127.0.0.1:{port}")], speed=SPEED, duration_s=300)
    thread = threading.Thread(target=server.run, daemon=True)
    yield world, port, server, thread
    server.stop()
    thread.join(5.0)


def test_daemon_flies_against_the_sitl_then_stops_cleanly_on_request(sitl, tmp_path):
    world, port, server, thread = sitl
    mission = MissionConfig(takeoff_alt_m=20.0, waypoints=(Waypoint(north_m=0.0, east_m=60.0),),
                            arm_and_takeoff=True, final_action="hold")
    config = CompanionConfig(mission=mission)
    seen = []

    def observer(node, now):
        seen.append(node.phase)
        if node.phase is Phase.TAKEOFF and world.state.down_m < -3.0:
            daemon.request_stop()           # as SIGTERM would, mid-climb

    daemon = Daemon(config, load_species(), autopilot=f"udpin:127.0.0.1:{port}", log_dir=str(tmp_path),
                    speed=SPEED, observer=observer)
    thread.start()
    assert daemon.run(duration_s=120.0) == 0
    assert Phase.WAIT_POSITION in seen and Phase.ARMING in seen and Phase.TAKEOFF in seen
    assert daemon.node.phase is Phase.STOPPED
    assert daemon.autopilot.closed
    latencies = sorted(daemon.step_latency_s)
    assert latencies and latencies[len(latencies) // 2] < 0.01

    time.sleep(0.5)                          # the SITL handles the hold request
    assert world.autopilot.logic.mode.value == "hold"      # handed to the autopilot's hold, not abandoned

    texts, own_setpoints = [], 0
    (path,) = tmp_path.glob("*.tlog")
    for record in read_tlog(path).records():
        msg = record.message
        if msg is None:
            continue
        if msg.get_type() == "STATUSTEXT":
            texts.append(msg.text)
        if msg.get_type() == "SET_POSITION_TARGET_LOCAL_NED":
            own_setpoints += 1
    assert "Companion shutting down: stopped" in texts
    assert own_setpoints > 20


def test_tracks_arrive_on_an_extra_detector_link_only_from_detector_components(tmp_path):
    """--detector CONN: an onboard detector process talks to the companion
    directly; its ANIMAL_TRACKs reach the track table, a stranger's do not."""
    from companion.mavlink.codec import Codec
    from companion.mavlink.outbound import observation_to_animal_track
    from companion.mavlink.link import Link
    from companion.core.messages import AnimalObservation

    detector_port = free_udp_port()
    config = CompanionConfig(recording=RecordingConfig(enabled=False))
    daemon = Daemon(config, load_species(), autopilot=f"udpin:127.0.0.1:{free_udp_port()}",
                    detectors=(f"udpin:127.0.0.1:{detector_port}",))
    detector = Link(f"udpout:127.0.0.1:{detector_port}", Codec(1, 100))
    stranger = Link(f"udpout:127.0.0.1:{detector_port}", Codec(1, 50))
    obs = AnimalObservation(time.time(), 7, "giraffe", 120.0, -40.0, 0.0, position_sigma_m=3.0,
                            confidence=0.9)
    sent = []

    def observer(node, now):
        if len(sent) < 5:
            detector.send_message(observation_to_animal_track(obs))
            stranger.send_message(observation_to_animal_track(AnimalObservation(
                obs.time_s, 8, "impala", 10.0, 10.0, 0.0)))
            sent.append(now)
        elif len(daemon.node.tracks) and daemon.node.counters.get("track_from_unknown_component"):
            daemon.request_stop()

    daemon.observer = observer
    try:
        daemon.run(duration_s=5.0)
    finally:
        detector.close()
        stranger.close()
    assert daemon.node.tracks.keys() == [(100, 7)]
    assert daemon.node.counters["track_from_unknown_component"] >= 1


# ---- MAVLink 2 signing end to end -----------------------------------------------

SECRET = bytes(range(100, 132))


def px4_heartbeat():
    from companion.mavlink import dialect
    return dialect.MAVLink_heartbeat_message(dialect.MAV_TYPE_QUADROTOR, dialect.MAV_AUTOPILOT_PX4,
                                             dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 0,
                                             dialect.MAV_STATE_STANDBY, 3)


def signed_config(tmp_path, **link):
    from companion.core.config import LinkConfig
    key_file = tmp_path / "signing.key"
    key_file.write_bytes(SECRET)
    key_file.chmod(0o600)
    return CompanionConfig(link=LinkConfig(signing_key_file=str(key_file), **link),
                           recording=RecordingConfig(enabled=False))


def pump(daemon, peers, until, timeout_s=3.0):
    """Step the daemon and read every peer until `until()` or the timeout;
    returns what each peer received."""
    got = {id(p): [] for p in peers}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until(got):
        daemon.step()
        time.sleep(0.005)
        for peer in peers:
            got[id(peer)] += peer.receive_packets()
    return got


def test_daemon_with_a_key_is_signed_both_ways_and_drops_unsigned_or_wrong_key_packets(tmp_path):
    from companion.mavlink.codec import Codec, Signing
    from companion.mavlink.link import Link

    port = free_udp_port()
    daemon = Daemon(signed_config(tmp_path, signing_link_id=9), load_species(),
                    autopilot=f"udpin:127.0.0.1:{port}")
    autopilot = Link(f"udpout:127.0.0.1:{port}", Codec(1, 1, signing=Signing(SECRET, time.time(), link_id=3)))
    unsigned = Link(f"udpout:127.0.0.1:{port}", Codec(1, 1))
    forger = Link(f"udpout:127.0.0.1:{port}", Codec(1, 1, signing=Signing(bytes(range(32)), time.time())))
    stats = daemon.autopilot.codec.stats
    try:
        # An impostor's HEARTBEATs (same system and component as the autopilot) never reach the node.
        unsigned.send_message(px4_heartbeat())
        forger.send_message(px4_heartbeat())
        pump(daemon, [], lambda _: stats["unsigned_rejected"] and stats["bad_signature"])
        assert stats["unsigned_rejected"] == 1 and stats["bad_signature"] == 1
        assert daemon.node.autopilot is None and daemon.signature_drops() == 2

        autopilot.send_message(px4_heartbeat())
        got = pump(daemon, [autopilot], lambda got: daemon.node.autopilot and any(
            p.message is not None and p.message.get_srcComponent() == 191 for p in got[id(autopilot)]))
    finally:
        daemon.shutdown()
        for link in (autopilot, unsigned, forger):
            link.close()
    assert daemon.node.autopilot == (1, 1)              # bound by the signed HEARTBEAT
    ours = [p for p in got[id(autopilot)] if p.message is not None and p.message.get_srcComponent() == 191]
    assert ours and all(p.message._signed for p in ours)
    assert all(p.raw[2] & 0x01 and p.raw[-13] == 9 for p in ours)     # signed flag, our link id
    assert autopilot.codec.stats["unsigned_rejected"] == 0 and autopilot.codec.stats["bad_signature"] == 0


def test_daemon_accepts_unsigned_packets_only_when_configured(tmp_path):
    from companion.mavlink.codec import Codec
    from companion.mavlink.link import Link

    port = free_udp_port()
    daemon = Daemon(signed_config(tmp_path, accept_unsigned=True), load_species(),
                    autopilot=f"udpin:127.0.0.1:{port}")
    unsigned = Link(f"udpout:127.0.0.1:{port}", Codec(1, 1))
    try:
        unsigned.send_message(px4_heartbeat())
        pump(daemon, [], lambda _: daemon.node.autopilot)
    finally:
        daemon.shutdown()
        unsigned.close()
    assert daemon.node.autopilot == (1, 1) and daemon.signature_drops() == 0


def test_signing_clock_follows_wall_time_while_the_daemon_runs(tmp_path, monkeypatch):
    import companion.runtime.daemon as daemon_module

    daemon = Daemon(signed_config(tmp_path), load_species(), autopilot=f"udpin:127.0.0.1:{free_udp_port()}")
    try:
        start = daemon.bridge.codec._mav.signing.timestamp
        assert abs(start / 1e5 + 1420070400 - time.time()) < 5       # 10 us ticks since 2015-01-01
        real = time.time
        monkeypatch.setattr(daemon_module.time, "time", lambda: real() + 3600.0)
        monkeypatch.setattr(daemon, "_signing_advanced_at", -math.inf)
        daemon.step()
    finally:
        daemon.shutdown()
    for codec in (daemon.bridge.codec, daemon.autopilot.codec):
        assert codec._mav.signing.timestamp >= start + 3600 * 100_000


def test_a_missing_signing_key_fails_before_any_link_or_log_is_opened(tmp_path):
    from companion.core.config import LinkConfig
    from companion.core.errors import ConfigError

    port = free_udp_port()
    config = CompanionConfig(link=LinkConfig(signing_key_file=str(tmp_path / "gone.key")),
                             recording=RecordingConfig(log_dir=str(tmp_path / "logs")))
    with pytest.raises(ConfigError) as err:
        Daemon(config, load_species(), autopilot=f"udpin:127.0.0.1:{port}")
    assert err.value.key == "link.signing_key_file" and "gone.key" in err.value.why
    assert not (tmp_path / "logs").exists() or not list((tmp_path / "logs").iterdir())
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", port))                     # the port was never taken


# ---- one bad packet or one failing tick never ends the daemon ----------------------

class SteppedClock:
    speed = 1.0

    def __init__(self, t: float = 1_765_000_000.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def test_a_failing_tick_is_counted_and_logged_once_per_type_every_10_s(tmp_path, caplog, monkeypatch):
    clock = SteppedClock()
    daemon = Daemon(CompanionConfig(recording=RecordingConfig(enabled=False)), load_species(),
                    autopilot=f"udpin:127.0.0.1:{free_udp_port()}", clock=clock)

    def broken_tick(now, send=None):
        raise ZeroDivisionError("planner bug")

    monkeypatch.setattr(daemon.bridge, "tick", broken_tick)
    try:
        for _ in range(12):                              # 0, 1, ... 11 s
            daemon.step()
            clock.t += 1.0
    finally:
        monkeypatch.undo()
        daemon.shutdown()
    assert daemon.steps == 12 and daemon.errors == {"tick: ZeroDivisionError": 12}
    reports = [r for r in caplog.records if r.name == "companion.runtime.daemon" and "carrying on" in r.getMessage()]
    assert len(reports) == 2                             # at 0 s and at 10 s
    assert reports[0].exc_info and "planner bug" in reports[0].getMessage()
    assert "9 more since" in reports[1].getMessage()


def test_daemon_keeps_flying_after_a_message_and_a_tick_raise(sitl, tmp_path):
    """A message that makes the node raise and a tick that raises, mid-flight:
    both are counted, and the companion keeps streaming setpoints and flies on."""
    world, port, server, thread = sitl
    mission = MissionConfig(takeoff_alt_m=20.0, waypoints=(Waypoint(north_m=0.0, east_m=60.0),),
                            arm_and_takeoff=True, final_action="hold")
    daemon = Daemon(CompanionConfig(mission=mission), load_species(), autopilot=f"udpin:127.0.0.1:{port}",
                    log_dir=str(tmp_path), speed=SPEED)
    failed_at = []
    receive, tick = daemon.bridge.receive_message, daemon.bridge.tick

    def receive_once_broken(msg, now, link="autopilot"):
        if not failed_at and daemon.node.phase is Phase.TAKEOFF and msg.get_type() == "LOCAL_POSITION_NED":
            failed_at.append(now)
            raise KeyError("corrupt state")
        return receive(msg, now, link)

    def tick_once_broken(now, send=None):
        if len(failed_at) == 1:
            failed_at.append(now)
            raise RuntimeError("replan blew up")
        return tick(now, send=send)

    daemon.bridge.receive_message = receive_once_broken
    daemon.bridge.tick = tick_once_broken

    def observer(node, now):
        if len(failed_at) == 2 and world.state.down_m < -6.0:
            daemon.request_stop()

    daemon.observer = observer
    thread.start()
    assert daemon.run(duration_s=120.0) == 0
    assert daemon.errors == {"LOCAL_POSITION_NED from autopilot: KeyError": 1, "tick: RuntimeError": 1}
    assert world.state.down_m < -6.0                     # climbed on after both failures
    (path,) = tmp_path.glob("*.tlog")
    after = [r for r in read_tlog(path).records() if r.message is not None and r.time_s > failed_at[1]
             and r.message.get_type() == "SET_POSITION_TARGET_LOCAL_NED"]
    assert len(after) > 10


def test_a_failing_shutdown_still_closes_the_links_and_the_log(tmp_path, monkeypatch):
    daemon = Daemon(CompanionConfig(), load_species(), autopilot=f"udpin:127.0.0.1:{free_udp_port()}",
                    log_dir=str(tmp_path))
    daemon.step()

    def broken_shutdown(now):
        raise ValueError("bad state")

    monkeypatch.setattr(daemon.node, "shutdown", broken_shutdown)
    daemon.shutdown()
    assert daemon.autopilot.closed
    assert daemon.errors == {"shutdown: ValueError": 1}
    (path,) = tmp_path.glob("*.tlog")
    assert any(m.get_type() == "HEARTBEAT" for _, m in read_tlog(path))
