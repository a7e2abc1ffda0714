"""A ground station watches while the companion flies: MAVSDK-Python (4.x,
its C++ library in-process) connects to the same SITL on a second UDP
endpoint — the SITL sends to it like PX4 SITL sends to QGroundControl on
14550 — and reads position and flight mode while `companion run`, a separate
process on the first endpoint, arms, takes off and flies the survey in
OFFBOARD. The second client must neither disturb the companion nor be
disturbed by it.

REAL UDP, SLOW-ish (~15 s wall); random free ports, never 14540/14550.
"""

import signal
import subprocess
import sys
from pathlib import Path

import pytest

mavsdk = pytest.importorskip("mavsdk")
from mavsdk import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode, Telemetry  # noqa: E402

from tests.net import free_udp_port, wait_for  # noqa: E402

pytestmark = pytest.mark.udp      # real sockets on loopback

DATA = Path(__file__).resolve().parents[1] / "data"
SCENARIO = DATA / "short_survey.yaml"
CONFIG = DATA / "short_survey_companion.yaml"
SPEED = 4.0


@pytest.fixture
def watched_flight(tmp_path):
    companion_port, gcs_port = free_udp_port(), free_udp_port()
    err = tmp_path / "companion.stderr"
    with open(err, "wb") as cerr:
        companion = subprocess.Popen(
            [sys.executable, "-m", "companion", "run", "--config", str(CONFIG),
             "--mavlink", f"udpin:127.0.0.1:{companion_port}", "--log-dir", str(tmp_path), "--speed", str(SPEED)],
            stdout=subprocess.DEVNULL, stderr=cerr)
        sim = subprocess.Popen(
            [sys.executable, "-m", "sim", "--scenario", str(SCENARIO), "--flavor", "px4", "--speed", str(SPEED),
             "--endpoint", f"udpout:127.0.0.1:{companion_port}",
             "--endpoint", f"udpout:127.0.0.1:{gcs_port},normal", "--duration", "300", "--log-level", "WARNING"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        try:
            mav.add_any_connection(f"udpin://0.0.0.0:{gcs_port}")
            system = mav.first_autopilot(20.0)
            assert system is not None, "MAVSDK never discovered the sim's autopilot"
            yield Telemetry(system), companion, err
        finally:
            mav.destroy()
            for proc in (companion, sim):
                if proc.poll() is None:
                    proc.send_signal(signal.SIGTERM)
                    try:
                        proc.wait(10)
                    except subprocess.TimeoutExpired:
                        proc.kill()
                        proc.wait()


def test_mavsdk_watches_position_and_offboard_mode_while_the_companion_flies(watched_flight):
    telemetry, companion, err = watched_flight
    samples = []

    def flying_the_line():
        mode = telemetry.flight_mode()
        pos = telemetry.position_velocity_ned().position
        samples.append((mode, pos.north_m, pos.east_m, pos.down_m))
        return mode == FlightMode.OFFBOARD and pos.east_m > 40.0

    assert wait_for(flying_the_line, 45.0, poll_s=0.1), (samples[-5:], err.read_text()[-2000:])
    assert telemetry.armed()
    mode, north, east, down = samples[-1]
    assert down == pytest.approx(-20.0, abs=2.0)       # the survey altitude, as a GCS sees it
    assert abs(north) < 10.0                           # on the survey line (north 0)
    offboard = [s for s in samples if s[0] == FlightMode.OFFBOARD]
    assert offboard[0][2] < offboard[-1][2]            # seen moving east along the line
    assert companion.poll() is None                     # the companion kept flying
    assert "companion stopped" not in err.read_text()
