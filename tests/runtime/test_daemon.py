"""The daemon shell: its clock; its loop over in-memory links on a fake
clock (no sockets, no sleeps): it binds to the autopilot, streams, contains
bad packets and failing ticks, counts signature drops and stops cleanly;
and a few real loops over UDP against the SITL (sim.server in a thread, at
4x), marked `udp`."""

import collections
import math
import signal
import socket
import threading
import time
from pathlib import Path

import pytest

from companion.configfiles.reader import load_species
from companion.core.config import CompanionConfig, LinkConfig, MissionConfig, RecordingConfig, Waypoint
from companion.core.node import Phase
from companion.mavlink import dialect
from companion.mavlink.codec import Codec, Signing
from companion.mavlink.tlog import read_tlog
from companion.mavlink.transport import MemoryPipe
from companion.runtime.daemon import AnchoredClock, Daemon
from sim.scenario import load_scenario
from sim.server import SimServer, parse_endpoint
from sim.world import World

SPEED = 4.0
T0 = 1_765_000_000.0
SECRET = bytes(range(100, 132))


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


# ---- over in-memory links, on a fake clock ----------------------------------------

class FakeClock:
    """The daemon's clock in tests: it only moves when told (trio-style autojump)."""
    speed = 1.0

    def __init__(self, t: float = T0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def px4_heartbeat(offboard: bool = False):
    armed = dialect.MAV_MODE_FLAG_SAFETY_ARMED if offboard else 0
    return dialect.MAVLink_heartbeat_message(dialect.MAV_TYPE_QUADROTOR, dialect.MAV_AUTOPILOT_PX4,
                                             dialect.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | armed,
                                             (6 << 16) if offboard else (4 << 16 | 3 << 24),
                                             dialect.MAV_STATE_ACTIVE, 3)


class FakeAutopilot:
    """PX4 at the far end of a MemoryPipe. Every wait of the daemon's loop
    jumps the fake clock ahead by the wait and the autopilot says what it
    would have said meanwhile: HEARTBEAT at 1 Hz (OFFBOARD and armed once
    `offboard`), LOCAL_POSITION_NED at 10 Hz."""

    def __init__(self, clock: FakeClock, signing: Signing | None = None) -> None:
        self.clock = clock
        self.codec = Codec(1, 1, signing=signing)
        self.pipe = MemoryPipe("fake px4", on_wait=self.advance)
        self.offboard = False
        self.next_heartbeat_s = self.next_position_s = clock.t
        self.received: list = []

    def advance(self, wait_s: float) -> None:
        self.clock.t = round(self.clock.t + wait_s, 6)
        if self.clock.t >= self.next_heartbeat_s:
            self.send(px4_heartbeat(self.offboard))
            self.next_heartbeat_s += 1.0
        if self.clock.t >= self.next_position_s:
            boot_ms = int((self.clock.t - T0) * 1000)
            self.send(dialect.MAVLink_local_position_ned_message(boot_ms, 0.0, 0.0, -20.0, 0, 0, 0))
            self.next_position_s += 0.1

    def send(self, msg) -> None:
        self.pipe.put(self.codec.encode(msg))

    def heard(self) -> list:
        """What the companion sent since the last call, decoded (and verified) here."""
        self.received += [m for raw in self.pipe.take() for m in self.codec.decode(raw)]
        return self.received


def survey_config(**changes) -> CompanionConfig:
    mission = MissionConfig(takeoff_alt_m=20.0, waypoints=(Waypoint(north_m=0.0, east_m=100.0),),
                            arm_and_takeoff=False, final_action="hold")
    return CompanionConfig(mission=mission, recording=RecordingConfig(enabled=False), **changes)


def signed_config(tmp_path, **link):
    key_file = tmp_path / "signing.key"
    key_file.write_bytes(SECRET)
    key_file.chmod(0o600)
    return CompanionConfig(link=LinkConfig(signing_key_file=str(key_file), **link),
                           recording=RecordingConfig(enabled=False))


def test_given_px4_telemetry_the_daemon_binds_and_streams_setpoints_once_the_pilot_engages_offboard():
    clock = FakeClock()
    px4 = FakeAutopilot(clock)
    phases = []

    def observer(node, now):
        phases.append(node.phase)
        px4.offboard = now - T0 >= 2.0           # the pilot switches to OFFBOARD after 2 s

    daemon = Daemon(survey_config(), load_species(), autopilot=px4.pipe, detectors=(), clock=clock,
                    observer=observer)
    assert daemon.run(duration_s=5.0) == 1                 # stopped mid-survey: the mission was not completed
    assert daemon.node.autopilot == (1, 1)
    assert Phase.WAIT_PILOT in phases and phases[-1] is Phase.MISSION
    assert daemon.node.phase is Phase.STOPPED               # the run's end stops commanding
    heard = collections.Counter(m.get_type() for m in px4.heard())
    assert heard["SET_POSITION_TARGET_LOCAL_NED"] >= 20 * 3       # 20 Hz, from the bind on
    assert heard["HEARTBEAT"] >= 5                                 # our own, 1 Hz
    assert clock.t - T0 == pytest.approx(5.0, abs=0.01)           # fake time only: no sleeps


def test_when_stop_is_requested_it_shuts_down_tells_the_operator_and_closes_link_and_log(tmp_path):
    clock = FakeClock()
    px4 = FakeAutopilot(clock)

    def observer(node, now):
        if node.phase is Phase.WAIT_PILOT:
            daemon.request_stop()                 # as SIGTERM would

    daemon = Daemon(survey_config(), load_species(), autopilot=px4.pipe, detectors=(), clock=clock,
                    log_dir=str(tmp_path), observer=observer)
    assert daemon.run(duration_s=60.0) == 0                # stopped before any mission began: nothing failed
    assert daemon.node.phase is Phase.STOPPED and px4.pipe.closed
    texts = [m.text for m in px4.heard() if m.get_type() == "STATUSTEXT"]
    assert texts[-1] == "Companion shutting down: stopped"
    (path,) = tmp_path.glob("*.tlog")
    logged = [m for _, m in read_tlog(path)]
    assert logged[-1].get_type() == "STATUSTEXT" and logged[-1].text == texts[-1]
    assert daemon.recorder.records == len(logged)
    daemon.shutdown()                             # twice is fine


@pytest.mark.parametrize("signum, interrupted", [(signal.SIGINT, True), (signal.SIGTERM, False), (None, False)])
def test_a_stop_by_ctrl_c_is_told_apart_as_interrupted_and_stops_as_cleanly(tmp_path, signum, interrupted, caplog):
    # Given a daemon waiting for the pilot, stopped by SIGINT (Ctrl-C), SIGTERM or the API
    clock = FakeClock()
    px4 = FakeAutopilot(clock)

    def observer(node, now):
        if node.phase is Phase.WAIT_PILOT:
            daemon.request_stop(signum)

    daemon = Daemon(survey_config(), load_species(), autopilot=px4.pipe, detectors=(), clock=clock,
                    log_dir=str(tmp_path), observer=observer)

    # When it runs
    code = daemon.run(duration_s=60.0)

    # Then only Ctrl-C counts as interrupted (and the log says so); each stops cleanly, the log closed
    assert daemon.interrupted is interrupted and code == 0 and px4.pipe.closed
    assert ("(interrupted)" in caplog.text) is interrupted
    assert [m for _, m in read_tlog(next(tmp_path.glob("*.tlog")))][-1].get_type() == "STATUSTEXT"


def test_the_log_holds_each_pass_inbound_first_then_what_its_tick_sent_at_the_same_time(tmp_path):
    clock = FakeClock()
    px4 = FakeAutopilot(clock)
    daemon = Daemon(survey_config(), load_species(), autopilot=px4.pipe, detectors=(), clock=clock,
                    log_dir=str(tmp_path))
    daemon.run(duration_s=1.0)
    (path,) = tmp_path.glob("*.tlog")
    records = [(r.time_s, r.message.get_srcComponent()) for r in read_tlog(path).records()]
    ours = [t for t, component in records if component == 191]
    theirs = [t for t, component in records if component == 1]
    assert ours and theirs
    for (t, component), (t_next, component_next) in zip(records, records[1:]):
        assert t_next >= t
        if t_next == t:
            assert not (component == 191 and component_next == 1)    # never inbound after the tick


def test_a_garbage_packet_is_counted_and_a_message_that_makes_the_node_raise_is_contained(caplog):
    clock = FakeClock()
    px4 = FakeAutopilot(clock)
    daemon = Daemon(survey_config(), load_species(), autopilot=px4.pipe, detectors=(), clock=clock)
    receive = daemon.bridge.receive_message

    def broken_on_the_first_position(msg, now, link="autopilot"):
        if msg.get_type() == "LOCAL_POSITION_NED" and not daemon.errors:
            raise KeyError("corrupt state")
        return receive(msg, now, link)

    daemon.bridge.receive_message = broken_on_the_first_position
    px4.pipe.put(b"\xfd\x30\x00garbage that is not mavlink")
    daemon.run(duration_s=1.0)
    assert daemon.codecs[0].stats["skipped_bytes"] > 0
    assert daemon.errors == {"LOCAL_POSITION_NED from autopilot: KeyError": 1}
    assert daemon.node.phase is Phase.STOPPED and daemon.node.position is not None   # later ones got through
    assert any("carrying on" in r.getMessage() for r in caplog.records)


def test_a_failing_tick_is_counted_and_logged_once_per_type_every_10_s(caplog, monkeypatch):
    clock = FakeClock()
    daemon = Daemon(CompanionConfig(recording=RecordingConfig(enabled=False)), load_species(),
                    autopilot=MemoryPipe(), detectors=(), clock=clock)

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


def test_a_failing_shutdown_still_closes_the_links_and_the_log(tmp_path, monkeypatch):
    pipe = MemoryPipe()
    daemon = Daemon(CompanionConfig(), load_species(), autopilot=pipe, detectors=(), clock=FakeClock(),
                    log_dir=str(tmp_path))
    daemon.step()

    def broken_shutdown(now):
        raise ValueError("bad state")

    monkeypatch.setattr(daemon.node, "shutdown", broken_shutdown)
    daemon.shutdown()
    assert pipe.closed
    assert daemon.errors == {"shutdown: ValueError": 1}
    (path,) = tmp_path.glob("*.tlog")
    assert any(m.get_type() == "HEARTBEAT" for _, m in read_tlog(path))


def test_tracks_arrive_on_an_extra_detector_link_only_from_detector_components():
    """--detector CONN: an onboard detector process talks to the companion
    directly; its ANIMAL_TRACKs reach the track table, a stranger's do not,
    and nothing but tracks is taken from a detector link."""
    from companion.core.messages import AnimalObservation
    from companion.mavlink.outbound import observation_to_animal_track

    detector_link = MemoryPipe("detector")
    daemon = Daemon(CompanionConfig(recording=RecordingConfig(enabled=False)), load_species(),
                    autopilot=MemoryPipe(), detectors=(detector_link,), clock=FakeClock())
    detector, stranger = Codec(1, 100), Codec(1, 50)
    obs = AnimalObservation(T0, 7, "giraffe", 120.0, -40.0, 0.0, position_sigma_m=3.0, confidence=0.9)
    detector_link.put(detector.encode(observation_to_animal_track(obs)))
    detector_link.put(stranger.encode(observation_to_animal_track(AnimalObservation(T0, 8, "impala", 10.0, 10.0, 0.0))))
    detector_link.put(Codec(1, 1).encode(px4_heartbeat()))       # an autopilot's voice on the wrong link
    daemon.step()
    daemon.shutdown()
    assert daemon.node.tracks.keys() == [(100, 7)]
    assert daemon.node.counters["track_from_unknown_component"] == 1
    assert daemon.node.autopilot is None and detector_link.closed


def test_with_a_key_unsigned_and_wrong_key_packets_are_dropped_and_counted_and_ours_are_signed(tmp_path):
    clock = FakeClock()
    pipe = MemoryPipe("px4")
    daemon = Daemon(signed_config(tmp_path, signing_link_id=9), load_species(), autopilot=pipe, detectors=(),
                    clock=clock)
    autopilot = Codec(1, 1, signing=Signing(SECRET, time.time(), link_id=3))
    unsigned = Codec(1, 1)
    forger = Codec(1, 1, signing=Signing(bytes(range(32)), time.time()))
    # An impostor's HEARTBEATs (same system and component as the autopilot) never reach the node.
    pipe.put(unsigned.encode(px4_heartbeat()))
    pipe.put(forger.encode(px4_heartbeat()))
    daemon.step()
    stats = daemon.codecs[0].stats
    assert stats["unsigned_rejected"] == 1 and stats["bad_signature"] == 1
    assert daemon.node.autopilot is None and daemon.signature_drops() == 2

    pipe.put(autopilot.encode(px4_heartbeat()))
    clock.t += 1.0
    daemon.step()
    daemon.shutdown()
    assert daemon.node.autopilot == (1, 1)              # bound by the signed HEARTBEAT
    ours = [raw for raw in pipe.take()]
    assert ours and all(raw[2] & 0x01 and raw[-13] == 9 for raw in ours)     # signed flag, our link id
    assert all(m._signed for raw in ours for m in autopilot.decode(raw))
    assert autopilot.stats["unsigned_rejected"] == 0 and autopilot.stats["bad_signature"] == 0


def test_the_key_load_config_read_is_the_one_the_daemon_signs_with(tmp_path):
    # Given a config whose key file load_config has read, and which is gone since
    config = signed_config(tmp_path)
    Path(config.link.signing_key_file).unlink()
    pipe = MemoryPipe("px4")
    # When the daemon starts with that key and the autopilot's signed HEARTBEAT arrives
    daemon = Daemon(config, load_species(), autopilot=pipe, detectors=(), clock=FakeClock(), signing_key=SECRET)
    pipe.put(Codec(1, 1, signing=Signing(SECRET, time.time())).encode(px4_heartbeat()))
    daemon.step()
    daemon.shutdown()
    # Then it binds and signs without reading the file again
    assert daemon.node.autopilot == (1, 1) and daemon.signature_drops() == 0
    assert all(raw[2] & 0x01 for raw in pipe.take())


def test_daemon_accepts_unsigned_packets_only_when_configured(tmp_path):
    pipe = MemoryPipe()
    daemon = Daemon(signed_config(tmp_path, accept_unsigned=True), load_species(), autopilot=pipe, detectors=(),
                    clock=FakeClock())
    pipe.put(Codec(1, 1).encode(px4_heartbeat()))
    daemon.step()
    daemon.shutdown()
    assert daemon.node.autopilot == (1, 1) and daemon.signature_drops() == 0


def test_signing_clock_follows_wall_time_while_the_daemon_runs(tmp_path, monkeypatch):
    import companion.runtime.daemon as daemon_module

    detector_link = MemoryPipe("detector")
    daemon = Daemon(signed_config(tmp_path), load_species(), autopilot=MemoryPipe(), detectors=(detector_link,),
                    clock=FakeClock())
    try:
        start = daemon.bridge.codec._mav.signing.timestamp
        assert abs(start / 1e5 + 1420070400 - time.time()) < 5       # 10 us ticks since 2015-01-01
        real = time.time
        monkeypatch.setattr(daemon_module.time, "time", lambda: real() + 3600.0)
        monkeypatch.setattr(daemon, "_signing_advanced_at", -math.inf)
        daemon.step()
    finally:
        daemon.shutdown()
    assert len(daemon.codecs) == 2 and daemon.codecs[0] is daemon.bridge.codec     # one codec per link
    for codec in daemon.codecs:
        assert codec._mav.signing.timestamp >= start + 3600 * 100_000


# ---- real UDP against the SITL ---------------------------------------------------

@pytest.fixture
def sitl():
    port = free_udp_port()
    world = World.from_scenario(load_scenario("tests/data/short_survey.yaml"), "px4")
    server = SimServer(world, [parse_endpoint(f"udpout:127.0.0.1:{port}")], speed=SPEED, duration_s=300)
    thread = threading.Thread(target=server.run, daemon=True)
    yield world, port, server, thread
    server.stop()
    thread.join(5.0)


@pytest.mark.udp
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


@pytest.mark.udp
def test_a_missing_signing_key_fails_before_any_link_or_log_is_opened(tmp_path):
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


@pytest.mark.udp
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


class UdpPeer:
    """A MAVLink peer over a real socket: a Link and its own codec."""

    def __init__(self, connection: str, codec: Codec) -> None:
        from companion.mavlink.link import Link
        self.codec = codec
        self.link = Link(connection, codec.system_id, codec.component_id)

    def send_message(self, msg) -> None:
        self.link.send(self.codec.encode(msg))

    def receive_packets(self) -> list:
        return [p for chunk in self.link.receive() for p in self.codec.decode_packets(chunk)]


@pytest.mark.udp
def test_tracks_arrive_over_udp_on_an_extra_detector_link_only_from_detector_components():
    from companion.core.messages import AnimalObservation
    from companion.mavlink.outbound import observation_to_animal_track

    detector_port = free_udp_port()
    config = CompanionConfig(recording=RecordingConfig(enabled=False))
    daemon = Daemon(config, load_species(), autopilot=f"udpin:127.0.0.1:{free_udp_port()}",
                    detectors=(f"udpin:127.0.0.1:{detector_port}",))
    detector = UdpPeer(f"udpout:127.0.0.1:{detector_port}", Codec(1, 100))
    stranger = UdpPeer(f"udpout:127.0.0.1:{detector_port}", Codec(1, 50))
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
        detector.link.close()
        stranger.link.close()
    assert daemon.node.tracks.keys() == [(100, 7)]
    assert daemon.node.counters["track_from_unknown_component"] >= 1


def pump(daemon, peers, until, timeout_s=3.0):
    """Step the daemon and read every peer until `until()` or the timeout;
    returns what each peer received."""
    got = {id(p): [] for p in peers}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not until(got):
        daemon.step()
        daemon.autopilot.wait(0.005)
        for peer in peers:
            got[id(peer)] += peer.receive_packets()
    return got


@pytest.mark.udp
def test_daemon_with_a_key_is_signed_both_ways_over_udp_and_drops_unsigned_or_wrong_key_packets(tmp_path):
    port = free_udp_port()
    daemon = Daemon(signed_config(tmp_path, signing_link_id=9), load_species(),
                    autopilot=f"udpin:127.0.0.1:{port}")
    autopilot = UdpPeer(f"udpout:127.0.0.1:{port}", Codec(1, 1, signing=Signing(SECRET, time.time(), link_id=3)))
    unsigned = UdpPeer(f"udpout:127.0.0.1:{port}", Codec(1, 1))
    forger = UdpPeer(f"udpout:127.0.0.1:{port}", Codec(1, 1, signing=Signing(bytes(range(32)), time.time())))
    stats = daemon.codecs[0].stats
    try:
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
        for peer in (autopilot, unsigned, forger):
            peer.link.close()
    assert daemon.node.autopilot == (1, 1)              # bound by the signed HEARTBEAT
    ours = [p for p in got[id(autopilot)] if p.message is not None and p.message.get_srcComponent() == 191]
    assert ours and all(p.message._signed for p in ours)
    assert all(p.raw[2] & 0x01 and p.raw[-13] == 9 for p in ours)     # signed flag, our link id
