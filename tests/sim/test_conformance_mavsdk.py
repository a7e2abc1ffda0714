"""Conformance with a real client: MAVSDK (the `mavsdk` 4.x wheel, its native
C++ library in-process) flies the PX4 flavor over real UDP, exactly as it
would fly PX4 SITL: udpin://0.0.0.0:PORT, health, arm, takeoff, offboard
position setpoints, land.

REAL UDP, SLOW-ish (~10 s wall): the sim runs at 5x in a thread; MAVSDK's own
timeouts are wall-clock, so the speed-up is kept modest. A random free port is
used, never 14540.
"""

import threading
import time

import pytest

mavsdk = pytest.importorskip("mavsdk")
from mavsdk import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.plugins.action import Action  # noqa: E402
from mavsdk.plugins.offboard import Offboard, PositionNedYaw  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, Telemetry  # noqa: E402

from companion.core.frames import GeoOrigin  # noqa: E402
from sim.server import SimServer, parse_endpoint  # noqa: E402
from sim.world import World  # noqa: E402
from tests.net import free_udp_port, wait_for  # noqa: E402

pytestmark = pytest.mark.udp      # real sockets on loopback

SPEED = 5.0


@pytest.fixture
def px4_sim():
    port = free_udp_port()
    world = World("px4", GeoOrigin(47.397742, 8.545594, 488.0), param_overrides={"SIM_EKF_READY_T": 3.0})
    server = SimServer(world, [parse_endpoint(f"udpout:127.0.0.1:{port}")], speed=SPEED, duration_s=600)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    yield world, port
    server.stop()
    thread.join(5.0)
    assert not thread.is_alive()


@pytest.fixture
def drone(px4_sim):
    world, port = px4_sim
    mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    mav.add_any_connection(f"udpin://0.0.0.0:{port}")
    system = mav.first_autopilot(10.0)
    assert system is not None, "MAVSDK never discovered the sim's autopilot"
    yield world, system
    mav.destroy()


def test_mavsdk_arms_takes_off_flies_offboard_to_a_point_and_lands(drone):
    # Given MAVSDK connected to the PX4 sim over UDP
    world, system = drone
    telemetry, action, offboard = Telemetry(system), Action(system), Offboard(system)

    # When it waits for health, then the sim reports every check MAVSDK needs to arm
    def healthy():
        h = telemetry.health()
        return h.is_global_position_ok and h.is_home_position_ok and h.is_local_position_ok and h.is_armable
    assert wait_for(healthy, 15.0), vars(telemetry.health())

    # When it arms and takes off, then the vehicle climbs and holds
    action.arm()
    assert wait_for(telemetry.armed, 3.0)
    action.takeoff()
    assert wait_for(lambda: telemetry.position_velocity_ned().position.down_m < -2.0, 15.0)
    assert wait_for(lambda: telemetry.flight_mode() == FlightMode.HOLD, 5.0)

    # When it streams a position and starts offboard, then PX4 switches to OFFBOARD
    offboard.set_position_ned(PositionNedYaw(0.0, 0.0, -5.0, 0.0))
    time.sleep(0.6)       # PX4 wants the stream flowing (> SIM_OFB_WARM_T of sim time) before the switch
    offboard.start()
    assert wait_for(lambda: telemetry.flight_mode() == FlightMode.OFFBOARD, 3.0)

    # When it sends a point 15 m north, 10 m east, 8 m up, then the vehicle flies there
    offboard.set_position_ned(PositionNedYaw(15.0, 10.0, -8.0, 90.0))

    def arrived():
        p = telemetry.position_velocity_ned().position
        return abs(p.north_m - 15.0) < 0.7 and abs(p.east_m - 10.0) < 0.7 and abs(p.down_m + 8.0) < 0.7
    assert wait_for(arrived, 20.0), telemetry.position_velocity_ned().position.__dict__
    velocity = telemetry.position_velocity_ned().velocity
    assert abs(velocity.north_m_s) < 2.0     # velocity NED is read too

    # When it lands, then the vehicle disarms on the ground where it was, and no command went unsupported
    action.land()
    assert wait_for(lambda: not telemetry.armed(), 25.0)
    assert world.state.on_ground
    assert (world.state.north_m, world.state.east_m) == pytest.approx((15.0, 10.0), abs=1.0)
    counters = world.counters()
    assert counters.get("unsupported_command", 0) == 0, counters


def test_mavsdk_sees_arming_refused_before_the_estimator_is_ready(drone):
    # Given MAVSDK connected to the PX4 sim, with the estimator held back
    world, system = drone
    action = Action(system)
    world.params.set("SIM_EKF_READY_T", 600.0)      # a live parameter: the estimator is not ready

    # When it asks to arm
    # Then it sees the refusal, and the vehicle stays disarmed
    with pytest.raises(mavsdk.plugins.action.ActionError):
        action.arm()
    assert not world.autopilot.logic.armed
