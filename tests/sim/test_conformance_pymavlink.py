"""Conformance with a real client: pymavlink's mavutil connection flies both
flavors over real UDP, the way a DroneKit/pymavlink script flies PX4 or
ArduPilot SITL.

REAL UDP, SLOW-ish (a few seconds wall each): the sim runs at 10x in a thread
on a random free port.
"""

import math
import threading
import time

import pytest
from pymavlink import mavutil

from companion.core.frames import GeoOrigin
from sim.server import SimServer, parse_endpoint
from sim.world import World
from tests.net import free_udp_port

pytestmark = pytest.mark.udp      # real sockets on loopback

SPEED = 10.0
ORIGIN = GeoOrigin(-35.363262, 149.165237, 584.0)


@pytest.fixture
def connect():
    started = []

    def start(flavor):
        port = free_udp_port()
        world = World(flavor, ORIGIN, param_overrides={"SIM_EKF_READY_T": 2.0})
        server = SimServer(world, [parse_endpoint(f"udpout:127.0.0.1:{port}")], speed=SPEED,
                           duration_s=900)
        thread = threading.Thread(target=server.run, daemon=True)
        master = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=245,
                                            source_component=191)
        thread.start()
        started.append((server, thread, master))
        assert master.wait_heartbeat(timeout=5), "no HEARTBEAT from the sim"
        return world, master

    yield start
    for server, thread, master in started:
        server.stop()
        thread.join(5.0)
        master.close()


def wait(master, type_, condition=lambda m: True, timeout_s=10.0, on_poll=None):
    """Bounded wait for a message; `on_poll` runs between reads (one thread only:
    pymavlink connections are not thread-safe)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if on_poll is not None:
            on_poll()
        msg = master.recv_match(type=type_, blocking=True, timeout=0.01 if on_poll else 0.2)
        if msg is not None and condition(msg):
            return msg
    return None


class Streamer:
    """Sends a position setpoint whenever 50 ms of sim time (20 Hz) have passed."""

    def __init__(self, master, target):
        self.master, self.target, self.last = master, target, 0.0

    def __call__(self):
        if time.monotonic() - self.last >= 0.05 / SPEED:
            self.last = time.monotonic()
            self.master.mav.set_position_target_local_ned_send(
                0, self.master.target_system, self.master.target_component,
                mavutil.mavlink.MAV_FRAME_LOCAL_NED, 3576, *self.target, 0, 0, 0, 0, 0, 0, 0, 0)


def command(master, cmd, *params, on_poll=None):
    p = list(params) + [0.0] * (7 - len(params))
    master.mav.command_long_send(master.target_system, master.target_component, cmd, 0, *p)
    ack = wait(master, "COMMAND_ACK", lambda m: m.command == cmd, 5.0, on_poll)
    assert ack is not None, f"no COMMAND_ACK for {cmd}"
    assert (ack.target_system, ack.target_component) == (245, 191)
    return ack.result


def retry_until_accepted(master, cmd, *params, timeout_s=5.0, on_poll=None):
    """Commands refused while the estimator settles are retried, like a real client does."""
    deadline = time.monotonic() + timeout_s
    result = None
    while time.monotonic() < deadline:
        result = command(master, cmd, *params, on_poll=on_poll)
        if result == mavutil.mavlink.MAV_RESULT_ACCEPTED:
            return result
        wait(master, "NONE", timeout_s=0.1, on_poll=on_poll)
    return result


def test_pymavlink_flies_px4_offboard(connect):
    """The MAVROS-style order: stream setpoints, switch to OFFBOARD, then arm."""
    # Given a pymavlink connection to the PX4 sim
    world, master = connect("px4")
    assert master.messages["HEARTBEAT"].autopilot == mavutil.mavlink.MAV_AUTOPILOT_PX4

    # When it streams a setpoint, switches to OFFBOARD, then arms, each accepted
    target = (10.0, 5.0, -6.0)
    stream = Streamer(master, target)
    wait(master, "NONE", timeout_s=0.4, on_poll=stream)   # stream before the switch
    assert retry_until_accepted(master, mavutil.mavlink.MAV_CMD_DO_SET_MODE,
                                mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 6, 0, on_poll=stream) == 0
    assert wait(master, "HEARTBEAT", lambda m: m.custom_mode == 6 << 16, 3.0, stream)
    assert retry_until_accepted(master, mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, on_poll=stream) == 0

    # Then the vehicle flies to the setpoint
    assert wait(master, "LOCAL_POSITION_NED", lambda m: math.dist((m.x, m.y, m.z), target) < 0.5,
                10.0, stream)

    # And when the stream stops, PX4 leaves OFFBOARD (failsafe hold, then return)
    assert wait(master, "HEARTBEAT", lambda m: m.custom_mode != 6 << 16, 5.0)


def test_pymavlink_flies_ardupilot_guided(connect):
    # Given a pymavlink connection to the ArduPilot sim
    world, master = connect("ardupilot")
    assert master.messages["HEARTBEAT"].autopilot == mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA

    # When it asks for positions, then the origin is announced
    master.mav.request_data_stream_send(master.target_system, master.target_component,
                                        mavutil.mavlink.MAV_DATA_STREAM_POSITION, 10, 1)
    assert wait(master, "GPS_GLOBAL_ORIGIN", timeout_s=5.0)

    # When it selects GUIDED, arms and takes off to 8 m, each accepted, then the vehicle climbs
    assert command(master, mavutil.mavlink.MAV_CMD_DO_SET_MODE, 1, 4) == 0
    assert retry_until_accepted(master, mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == 0
    assert command(master, mavutil.mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 8.0) == 0
    assert wait(master, "LOCAL_POSITION_NED", lambda m: m.z < -7.7, 10.0)

    # When it sends one position target, then the vehicle flies there, 8 m above home
    master.mav.set_position_target_local_ned_send(
        0, master.target_system, master.target_component, mavutil.mavlink.MAV_FRAME_LOCAL_NED,
        3576, 12.0, -6.0, -8.0, 0, 0, 0, 0, 0, 0, 0, 0)
    assert wait(master, "LOCAL_POSITION_NED", lambda m: math.dist((m.x, m.y), (12.0, -6.0)) < 0.5, 10.0)
    assert wait(master, "GLOBAL_POSITION_INT", lambda m: abs(m.relative_alt - 8000) < 500, 3.0)

    # When it lands, then the vehicle disarms
    assert command(master, mavutil.mavlink.MAV_CMD_NAV_LAND) == 0
    assert wait(master, "HEARTBEAT",
                lambda m: not m.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED, 15.0)
