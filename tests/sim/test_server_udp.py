"""sim.server and the `sim` command over real UDP sockets: connection strings,
both endpoint kinds, several endpoints at once, --speed in sim time, and a
clean stop on SIGTERM/SIGINT with the report written.

REAL UDP / subprocess tests: each takes about a second of wall time.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from companion.core.frames import GeoOrigin
from companion.mavlink import dialect as d
from companion.mavlink.codec import Codec
from sim.server import SimServer, parse_endpoint
from sim.world import World
from tests.net import free_udp_port

ROOT = Path(__file__).resolve().parents[2]
ORIGIN = GeoOrigin(47.397742, 8.545594, 488.0)


def listener():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    return sock


def receive(sock, codec, seconds, until=None):
    """Read datagrams for at most `seconds`; returns (messages, last sender address)."""
    out, addr, deadline = [], None, time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            data, addr = sock.recvfrom(65535)
        except TimeoutError:
            continue
        out += codec.decode(data)
        if until is not None and until(out):
            break
    return out, addr


@pytest.mark.parametrize("text, kind, host, port, profile", [
    ("udpout:127.0.0.1:14540", "udpout", "127.0.0.1", 14540, "onboard"),
    ("udpout:127.0.0.1:14550", "udpout", "127.0.0.1", 14550, "normal"),
    ("udpin:0.0.0.0:14560", "udpin", "0.0.0.0", 14560, "onboard"),
    ("udp:127.0.0.1:14580,normal", "udpin", "127.0.0.1", 14580, "normal"),
])
def test_endpoints_use_pymavlink_connection_strings(text, kind, host, port, profile):
    spec = parse_endpoint(text)
    assert (spec.kind, spec.host, spec.port, spec.profile) == (kind, host, port, profile)


@pytest.mark.parametrize("text", ["tcp:127.0.0.1:5760", "udpout:127.0.0.1", "udpout:h:99999",
                                  "udpout:h:port", "udpout:h:14540,fast"])
def test_bad_endpoint_strings_are_rejected_with_the_reason(text):
    with pytest.raises(ValueError, match="endpoint"):
        parse_endpoint(text)


@pytest.fixture
def running():
    servers = []

    def start(world, endpoints, speed=10.0):
        server = SimServer(world, [parse_endpoint(e) for e in endpoints], speed=speed, duration_s=600)
        thread = threading.Thread(target=server.run, daemon=True)
        thread.start()
        servers.append((server, thread))
        return server

    yield start
    for server, thread in servers:
        server.stop()
        thread.join(5.0)
        assert not thread.is_alive()


@pytest.mark.udp
def test_udpout_sends_to_the_client_and_reads_its_replies_on_the_same_socket(running):
    # Given a sim sending to a client's socket
    sock = listener()
    port = sock.getsockname()[1]
    world = World("px4", ORIGIN)
    running(world, [f"udpout:127.0.0.1:{port}"])
    codec = Codec(245, 191)

    # When the client hears a heartbeat and asks the sender for AUTOPILOT_VERSION
    messages, sim_addr = receive(sock, codec, 3.0, lambda ms: any(m.get_type() == "HEARTBEAT" for m in ms))
    assert any(m.get_type() == "HEARTBEAT" for m in messages) and sim_addr is not None
    sock.sendto(codec.encode(d.MAVLink_command_long_message(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0,
                                                            d.MAVLINK_MSG_ID_AUTOPILOT_VERSION,
                                                            0, 0, 0, 0, 0, 0)), sim_addr)

    # Then the sim answers on the same socket
    messages, _ = receive(sock, codec, 3.0, lambda ms: any(m.get_type() == "AUTOPILOT_VERSION" for m in ms))
    assert any(m.get_type() == "AUTOPILOT_VERSION" for m in messages)
    sock.close()


@pytest.mark.udp
def test_udpin_stays_silent_until_a_peer_speaks_then_answers_it(running):
    # Given a sim listening on a port
    port = free_udp_port()
    world = World("px4", ORIGIN)
    running(world, [f"udpin:127.0.0.1:{port}"])
    sock = listener()
    codec = Codec(245, 191)

    # Then it stays silent while nobody has spoken
    assert receive(sock, codec, 0.5)[0] == []

    # When a ground station sends it a heartbeat
    sock.sendto(codec.encode(d.MAVLink_heartbeat_message(d.MAV_TYPE_GCS, d.MAV_AUTOPILOT_INVALID,
                                                         0, 0, 0, 3)), ("127.0.0.1", port))

    # Then it answers that peer
    messages, _ = receive(sock, codec, 3.0, lambda ms: any(m.get_type() == "HEARTBEAT" for m in ms))
    assert any(m.get_type() == "HEARTBEAT" for m in messages)
    sock.close()


@pytest.mark.udp
def test_several_endpoints_at_once_each_with_its_profile(running):
    # Given a sim sending to an onboard API client and to a ground station on the normal profile
    api, gcs = listener(), listener()
    world = World("px4", ORIGIN, param_overrides={"SIM_EKF_READY_T": 0.0})
    running(world, [f"udpout:127.0.0.1:{api.getsockname()[1]}",
                    f"udpout:127.0.0.1:{gcs.getsockname()[1]},normal"])

    # When both listen for 0.6 s
    a, _ = receive(api, Codec(245, 191), 0.6)
    g, _ = receive(gcs, Codec(255, 190), 0.6)

    # Then the onboard client gets far more position messages, and the ground station its heartbeats
    count = lambda ms, name: sum(1 for m in ms if m.get_type() == name)   # noqa: E731
    assert count(a, "LOCAL_POSITION_NED") > 5 * max(1, count(g, "LOCAL_POSITION_NED"))
    assert count(g, "HEARTBEAT") >= 1
    api.close()
    gcs.close()


@pytest.mark.udp
def test_speed_runs_k_times_real_time_with_sim_timestamps(running):
    # Given a sim running at ten times real time
    sock = listener()
    world = World("px4", ORIGIN)
    start = time.monotonic()
    running(world, [f"udpout:127.0.0.1:{sock.getsockname()[1]}"], speed=10.0)

    # When a client listens for half a second of wall time
    messages, _ = receive(sock, Codec(245, 191), 0.5)
    wall = time.monotonic() - start

    # Then the sim's timestamps have advanced about ten times as far
    stamps = [m.time_boot_ms for m in messages if m.get_type() == "ATTITUDE"]
    assert stamps and stamps[-1] / 1000.0 == pytest.approx(10.0 * wall, rel=0.3)
    sock.close()


@pytest.mark.udp
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_the_sim_command_stops_cleanly_on_a_signal_and_writes_the_report(tmp_path, sig):
    # Given the sim command sending telemetry to a client
    sock = listener()
    report = tmp_path / "report.json"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sim", "--speed", "5", "--endpoint", f"udpout:127.0.0.1:{sock.getsockname()[1]}",
         "--report", str(report), "--log-level", "WARNING"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        # When it gets the signal, once telemetry flows
        messages, _ = receive(sock, Codec(245, 191), 10.0, lambda ms: len(ms) > 10)
        assert messages, proc.stderr.read1().decode() if proc.poll() is not None else "no telemetry"
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        sock.close()

    # Then it exits cleanly and writes a report of the flight so far, printing its summary
    assert proc.returncode == 0, err.decode()
    data = json.loads(report.read_text())
    assert data["scenario"] == "default" and data["sim_time_s"] > 0
    assert json.loads(out.decode().strip().splitlines()[-1])["disturbances"] == 0


def test_the_sim_command_rejects_a_bad_endpoint_naming_it():
    proc = subprocess.run([sys.executable, "-m", "sim", "--endpoint", "tcp:1.2.3.4:5"], cwd=ROOT,
                          capture_output=True, timeout=30)
    assert proc.returncode == 2 and b"tcp:1.2.3.4:5" in proc.stderr
