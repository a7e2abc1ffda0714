"""The link over real sockets on 127.0.0.1 (random free ports, bounded waits)."""

import socket
import threading

import pytest

from companion.mavlink import codec as c
from companion.mavlink import dialect
from companion.mavlink.link import Link, LinkError
from companion.core.messages import Setpoint
from companion.mavlink.recorder import TlogRecorder
from companion.mavlink.tlog import read_tlog


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def receive_until(link, count, attempts=40, timeout_s=0.05):
    got = []
    for _ in range(attempts):
        link.wait(timeout_s)
        got += link.receive()
        if len(got) >= count:
            break
    return got


@pytest.fixture
def udp_pair():
    port = free_port()
    autopilot = Link(f"udpin:127.0.0.1:{port}", c.Codec(1, 1))
    companion = Link(f"udpout:127.0.0.1:{port}", c.Codec(1, 191))
    yield autopilot, companion
    companion.close()
    autopilot.close()


def test_udp_round_trip_reply_goes_back_to_the_sender(udp_pair):
    autopilot, companion = udp_pair
    companion.send_message(c.heartbeat_onboard_controller())
    [heartbeat] = receive_until(autopilot, 1)
    assert heartbeat.get_type() == "HEARTBEAT" and heartbeat.get_srcComponent() == 191

    autopilot.send_message(dialect.MAVLink_local_position_ned_message(1000, 1.0, 2.0, -3.0, 0, 0, 0))
    [position] = receive_until(companion, 1)
    assert (position.x, position.y, position.z) == (1.0, 2.0, -3.0)
    assert position.get_srcSystem() == 1 and position.get_srcComponent() == 1


def test_receive_never_blocks_when_nothing_arrived(udp_pair):
    autopilot, _ = udp_pair
    assert autopilot.receive() == []


def test_many_datagrams_are_all_received_in_order(udp_pair):
    autopilot, companion = udp_pair
    for i in range(50):
        companion.send_message(c.setpoint_to_message(Setpoint(i, float(i), 0, -5), 1))
    got = receive_until(autopilot, 50)
    assert [m.x for m in got] == [float(i) for i in range(50)]


def test_garbage_datagram_is_counted_and_the_link_keeps_working(udp_pair):
    autopilot, companion = udp_pair
    companion.send(b"\xfd\x30\x00garbage that is not mavlink")
    companion.send_message(c.heartbeat_onboard_controller())
    got = receive_until(autopilot, 1)
    assert [m.get_type() for m in got] == ["HEARTBEAT"]
    assert autopilot.codec.stats["skipped_bytes"] > 0


def test_link_records_every_packet_in_and_out(tmp_path):
    port = free_port()
    clock = iter(1_765_000_000.0 + 0.1 * k for k in range(1000))
    recorder = TlogRecorder(tmp_path / "run.tlog")
    autopilot = Link(f"udpin:127.0.0.1:{port}", c.Codec(1, 1))
    with Link(f"udpout:127.0.0.1:{port}", c.Codec(1, 191), recorder=recorder,
              clock=lambda: next(clock)) as companion:
        companion.send_message(c.heartbeat_onboard_controller())
        receive_until(autopilot, 1)
        autopilot.send_message(dialect.MAVLink_local_position_ned_message(1000, 1.0, 2.0, -3.0, 0, 0, 0))
        autopilot.send_message(dialect.MAVLink_attitude_message(1000, 0, 0, 1.0, 0, 0, 0))
        assert len(receive_until(companion, 2)) == 2
    autopilot.close()
    recorder.close()
    kinds = [m.get_type() for _, m in read_tlog(tmp_path / "run.tlog")]
    assert kinds == ["HEARTBEAT", "LOCAL_POSITION_NED", "ATTITUDE"]


def test_tcp_link_reassembles_a_stream_and_notices_the_peer_closing():
    port = free_port(socket.SOCK_STREAM)
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", port))
    server.listen(1)
    sender = c.Codec(1, 1)
    data = b"".join(sender.encode(c.setpoint_to_message(Setpoint(i, float(i), 0, -5), 1)) for i in range(10))

    def serve():
        conn, _ = server.accept()
        for start in range(0, len(data), 13):       # deliberately split packets
            conn.sendall(data[start:start + 13])
        conn.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    link = Link(f"tcp:127.0.0.1:{port}", c.Codec(1, 191))
    got = receive_until(link, 10)
    thread.join(timeout=2)
    assert [m.x for m in got] == [float(i) for i in range(10)]
    receive_until(link, 1, attempts=5)
    assert link.closed
    server.close()


def test_unreachable_tcp_server_is_a_link_error():
    with pytest.raises(LinkError):
        Link(f"tcp:127.0.0.1:{free_port(socket.SOCK_STREAM)}", c.Codec(1, 191))


def test_bad_serial_baud_is_a_link_error_naming_the_connection():
    with pytest.raises(LinkError, match="/dev/ttyAMA0,fast"):
        Link("/dev/ttyAMA0,fast", c.Codec(1, 191))


def test_bad_udp_address_is_a_link_error():
    with pytest.raises(LinkError):
        Link("udpin:not-an-address", c.Codec(1, 191))
