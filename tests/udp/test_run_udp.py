"""Real UDP: the SITL (`python -m sim`) and the daemon (`companion run`) as
SEPARATE processes over loopback, PX4 flavor, on random free ports, both
clocks at SPEED x real time. The companion arms, takes off, flies the short
survey of tests/data (a 150 m line, one resting koala tracked 140 m off it) and holds; SIGTERM
then stops it cleanly: it hands the vehicle to the autopilot's own hold (no
offboard-loss failsafe), says so, exits 0, and its .tlog reads in pymavlink.

SLOW-ish (~15 s wall each). SPEED is modest on purpose: both clocks are wall
clocks, so a process starved for 1/SPEED s of wall time misses a second of
sim time, which is PX4's offboard-loss timeout (COM_OF_LOSS_T = 1 s).
"""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pymavlink import mavutil

from tests.net import free_udp_port

pytestmark = pytest.mark.udp      # real sockets on loopback

DATA = Path(__file__).resolve().parents[1] / "data"
SCENARIO = DATA / "short_survey.yaml"
CONFIG = DATA / "short_survey_companion.yaml"
SPEED = 4.0
MISSION_TIMEOUT_S = 45.0        # wall clock; the survey needs ~60 s sim = ~15 s wall


def wait_for_line(path: Path, text: str, timeout_s: float, procs=()) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if text in path.read_text(errors="replace"):
            return True
        if any(p.poll() is not None for p in procs):
            return text in path.read_text(errors="replace")
        time.sleep(0.1)
    return False


def stop(proc: subprocess.Popen, timeout_s: float = 15.0) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        raise


@pytest.fixture
def flight(tmp_path):
    """companion run + python -m sim, wired over loopback; yields paths and procs."""
    port = free_udp_port()
    logs = tmp_path / "logs"
    companion_err = tmp_path / "companion.stderr"
    sim_report = tmp_path / "sim_report.json"
    with open(companion_err, "wb") as cerr, open(tmp_path / "sim.stderr", "wb") as serr:
        companion = subprocess.Popen(
            [sys.executable, "-m", "companion", "run", "--config", str(CONFIG),
             "--mavlink", f"udpin:127.0.0.1:{port}", "--log-dir", str(logs), "--speed", str(SPEED)],
            stdout=subprocess.DEVNULL, stderr=cerr)
        assert wait_for_line(companion_err, "companion running", 20.0, [companion]), companion_err.read_text()
        sim = subprocess.Popen(
            [sys.executable, "-m", "sim", "--scenario", str(SCENARIO), "--flavor", "px4", "--speed", str(SPEED),
             "--endpoint", f"udpout:127.0.0.1:{port}", "--report", str(sim_report), "--duration", "300",
             "--log-level", "WARNING"],
            stdout=subprocess.DEVNULL, stderr=serr)
        try:
            yield {"companion": companion, "sim": sim, "stderr": companion_err, "logs": logs,
                   "sim_report": sim_report, "tmp": tmp_path}
        finally:
            for proc in (companion, sim):
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()


def test_separate_processes_fly_the_short_survey_and_sigterm_stops_cleanly(flight):
    companion, sim, err = flight["companion"], flight["sim"], flight["stderr"]
    assert wait_for_line(err, "Companion: mission complete", MISSION_TIMEOUT_S, [companion, sim]), \
        err.read_text()[-3000:] + (flight["tmp"] / "sim.stderr").read_text()[-2000:]
    time.sleep(1.0)                                       # a few seconds of sim time holding station

    assert stop(companion) == 0
    log = err.read_text()
    assert "SIGTERM received: stopping" in log
    assert "Companion shutting down: stopped" in log
    assert "log closed:" in log
    for line in log.splitlines():                          # journal-friendly: LEVEL name: message
        assert line.split(" ", 1)[0] in ("DEBUG", "INFO", "WARNING", "ERROR", "CRITICAL"), line
    time.sleep(2.0 / SPEED + 0.5)                          # > COM_OF_LOSS_T of sim time without setpoints
    assert stop(sim) == 0
    report = json.loads(flight["sim_report"].read_text())
    assert report["disturbances"] == 0
    assert report["failsafes"] == 0, report["events"]["failsafes"]     # handed over, not lost
    assert report["autopilot"]["armed"] is True and report["autopilot"]["mode"] == "hold"
    assert report["path"]["bounding_box"]["east_max_m"] > 140

    (tlog,) = flight["logs"].glob("*.tlog")
    reader = mavutil.mavlink_connection(str(tlog), dialect="common")
    kinds, texts, own_heartbeats, stamps = {}, [], 0, []
    while True:
        msg = reader.recv_match(blocking=False)
        if msg is None:
            break
        kind = msg.get_type()
        kinds[kind] = kinds.get(kind, 0) + 1
        stamps.append(msg._timestamp)
        if kind == "STATUSTEXT":
            texts.append(msg.text)
        if kind == "HEARTBEAT" and msg.get_srcComponent() == 191:
            own_heartbeats += 1
            assert msg.type == mavutil.mavlink.MAV_TYPE_ONBOARD_CONTROLLER
    assert kinds.get("SET_POSITION_TARGET_LOCAL_NED", 0) > 200
    assert kinds.get("LOCAL_POSITION_NED", 0) > 500
    assert own_heartbeats >= 10
    assert "Companion shutting down: stopped" in texts
    assert stamps == sorted(stamps)


def test_demo_udp_mode_flies_the_short_survey_over_loopback_and_reports(tmp_path):
    """`companion demo --udp`: the SITL as a subprocess, the daemon in-process."""
    report_path, png = tmp_path / "r.json", tmp_path / "m.png"
    proc = subprocess.run([sys.executable, "-m", "companion", "demo", "--udp", "--speed", str(SPEED),
                           "--scenario", str(SCENARIO), "--report", str(report_path), "--png", str(png)],
                          capture_output=True, text=True, timeout=90)
    assert proc.returncode == 0, proc.stdout + proc.stderr[-3000:]
    report = json.loads(report_path.read_text())
    assert report["mission_complete"] is True and report["disturbances"] == 0
    assert report["demo"]["mode"] == "udp" and report["demo"]["speed_x"] == SPEED
    assert report["failsafes"] == 0
    assert report["setpoint_rate_hz"] > 15.0
    assert report["path"]["landing_t_s"] is not None       # landed at the end of the line
    assert "[demo udp" in proc.stderr and "waypoint" in proc.stderr   # progress lines
    assert "mission complete   yes" in proc.stdout
    assert png.stat().st_size > 0
    assert Path(report["demo"]["tlog"]).stat().st_size > 0
