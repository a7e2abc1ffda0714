"""The link (a transport of raw bytes) over real sockets on 127.0.0.1
(random free ports, bounded waits). Each end decodes with its own Codec, as
the driver loop does."""

import socket
import threading

import pytest

from companion.core.messages import Setpoint
from companion.mavlink import codec as c
from companion.mavlink import dialect
from companion.mavlink.link import Link, LinkError

pytestmark = pytest.mark.udp


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class End:
    """One end of a link with its codec: encode and send, receive and decode."""

    def __init__(self, connection: str, system_id: int, component_id: int) -> None:
        self.codec = c.Codec(system_id, component_id)
        self.link = Link(connection, system_id, component_id)

    def send_message(self, msg) -> bool:
        return self.link.send(self.codec.encode(msg))

    def receive_until(self, count, attempts=40, timeout_s=0.05):
        got = []
        for _ in range(attempts):
            self.link.wait(timeout_s)
            got += [m for chunk in self.link.receive() for m in self.codec.decode(chunk)]
            if len(got) >= count:
                break
        return got


@pytest.fixture
def udp_pair():
    port = free_port()
    autopilot = End(f"udpin:127.0.0.1:{port}", 1, 1)
    companion = End(f"udpout:127.0.0.1:{port}", 1, 191)
    yield autopilot, companion
    companion.link.close()
    autopilot.link.close()


def test_udp_round_trip_reply_goes_back_to_the_sender(udp_pair):
    autopilot, companion = udp_pair
    assert companion.send_message(c.heartbeat_onboard_controller())
    [heartbeat] = autopilot.receive_until(1)
    assert heartbeat.get_type() == "HEARTBEAT" and heartbeat.get_srcComponent() == 191

    autopilot.send_message(dialect.MAVLink_local_position_ned_message(1000, 1.0, 2.0, -3.0, 0, 0, 0))
    [position] = companion.receive_until(1)
    assert (position.x, position.y, position.z) == (1.0, 2.0, -3.0)
    assert position.get_srcSystem() == 1 and position.get_srcComponent() == 1


def test_receive_never_blocks_when_nothing_arrived(udp_pair):
    autopilot, _ = udp_pair
    assert autopilot.link.receive() == []


def test_many_datagrams_are_all_received_in_order(udp_pair):
    autopilot, companion = udp_pair
    for i in range(50):
        companion.send_message(c.setpoint_to_message(Setpoint(i, float(i), 0, -5), 1))
    got = autopilot.receive_until(50)
    assert [m.x for m in got] == [float(i) for i in range(50)]


def test_garbage_datagram_is_counted_by_the_codec_and_the_link_keeps_working(udp_pair):
    autopilot, companion = udp_pair
    companion.link.send(b"\xfd\x30\x00garbage that is not mavlink")
    companion.send_message(c.heartbeat_onboard_controller())
    got = autopilot.receive_until(1)
    assert [m.get_type() for m in got] == ["HEARTBEAT"]
    assert autopilot.codec.stats["skipped_bytes"] > 0


def test_a_closed_link_sends_nothing_and_says_so(udp_pair):
    _, companion = udp_pair
    companion.link.close()
    assert companion.link.send(companion.codec.encode(c.heartbeat_onboard_controller())) is False
    assert companion.link.receive() == []
    companion.link.close()                       # twice is fine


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
    end = End(f"tcp:127.0.0.1:{port}", 1, 191)
    got = end.receive_until(10)
    thread.join(timeout=2)
    assert [m.x for m in got] == [float(i) for i in range(10)]
    end.receive_until(1, attempts=5)
    assert end.link.closed
    server.close()


def test_unreachable_tcp_server_is_a_link_error():
    with pytest.raises(LinkError):
        Link(f"tcp:127.0.0.1:{free_port(socket.SOCK_STREAM)}")


def test_bad_serial_baud_is_a_link_error_naming_the_connection():
    with pytest.raises(LinkError, match="/dev/ttyAMA0,fast"):
        Link("/dev/ttyAMA0,fast")


def test_bad_udp_address_is_a_link_error():
    with pytest.raises(LinkError):
        Link("udpin:not-an-address")


def test_listening_on_a_port_already_in_use_is_a_link_error_naming_the_endpoint():
    # Given another program listening on a UDP port (with SO_REUSEADDR, as pymavlink's listeners do)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        taken.bind(("127.0.0.1", 0))
        port = taken.getsockname()[1]
        # When the companion listens there too, Then it is refused (not a silent share), naming the endpoint
        with pytest.raises(LinkError, match=rf"^udpin:127\.0\.0\.1:{port}: 127\.0\.0\.1:{port} is already in use"):
            Link(f"udpin:127.0.0.1:{port}")


def test_a_host_that_does_not_resolve_is_a_link_error():
    with pytest.raises(LinkError, match="cannot resolve host 'no-such-host.invalid'"):
        Link("udpout:no-such-host.invalid:14540")


def test_a_malformed_string_is_refused_before_pymavlink_sees_it():
    with pytest.raises(LinkError, match="port 99999 is out of range; the port must be 1-65535"):
        Link("udpin:127.0.0.1:99999")
