"""Real UDP: Ctrl-C on `companion demo --udp` reaches the demo and its SITL
subprocess (one process group, as a terminal sends it): both stop cleanly,
and the demo writes the partial report, map and tlog and says it was
interrupted. ~10 s wall (two processes at 4x; the udp mark deselects it)."""

import json
import os
import signal
import subprocess
import sys

import pytest

from companion.mavlink.tlog import read_tlog
from tests.udp.test_run_udp import SCENARIO, wait_for_line

pytestmark = pytest.mark.udp


def test_ctrl_c_on_the_udp_demo_writes_the_partial_report_map_and_tlog_and_says_interrupted(tmp_path):
    # Given the UDP demo flying the short survey at 4x, in its own process group like a terminal job
    report, png, tlog, err = tmp_path / "r.json", tmp_path / "m.png", tmp_path / "f.tlog", tmp_path / "err.txt"
    with open(err, "w") as stderr:
        proc = subprocess.Popen([sys.executable, "-m", "companion", "demo", "--udp", "--speed", "4",
                                 "--scenario", str(SCENARIO), "--report", str(report), "--png", str(png),
                                 "--record", str(tlog)],
                                stdout=subprocess.PIPE, stderr=stderr, text=True, start_new_session=True)
    try:
        assert wait_for_line(err, "[demo udp", 40.0, [proc]), err.read_text()[-2000:]

        # When the user presses Ctrl-C (SIGINT to the whole foreground group)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=40)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()

    # Then it exits 1 (the mission did not complete) without a traceback, saying it was interrupted
    text = err.read_text()
    assert proc.returncode == 1 and "Traceback" not in text, text[-2000:]
    assert "INTERRUPTED" in out and "interrupted)" in out
    # And the partial report (with the SITL's ground truth), map and tlog are written
    data = json.loads(report.read_text())
    assert data["interrupted"] is True and data["mission_complete"] is False
    assert data["sim_time_s"] is not None and data["path"]["landing_t_s"] is None
    assert png.stat().st_size > 0
    assert any(m.get_type() == "HEARTBEAT" for _, m in read_tlog(tlog))
