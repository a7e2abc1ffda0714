"""`companion run`: the daemon's command line. A bad config fails at start,
before any link is opened, with one line naming the file and the key, and
exit code 2; --help documents the options an operator needs."""

import subprocess
import sys

import pytest

from companion.cli.main import main
from tests.net import free_udp_port


def test_help_lists_the_daemon_options(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for option in ("--config", "--mavlink", "--detector", "--log-dir", "--duration", "--log-level"):
        assert option in text
    assert "udpin:0.0.0.0:14540" in text


def test_top_level_help_lists_run_and_demo(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "run" in text and "demo" in text and "paper" in text


def test_unknown_key_exits_2_naming_file_and_dotted_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("planner:\n  cel_m: 2.0\n")
    assert main(["run", "--config", str(bad), "--mavlink", f"udpin:127.0.0.1:{free_udp_port()}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(bad) in err[0] and "planner.cel_m" in err[0] and "unknown key" in err[0]


def test_out_of_range_value_exits_2_naming_the_key(tmp_path, capsys):
    bad = tmp_path / "rate.yaml"
    bad.write_text("stream:\n  setpoint_rate_hz: 2\n")
    assert main(["run", "--config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "stream.setpoint_rate_hz" in err


def test_missing_config_file_exits_2_naming_it(tmp_path, capsys):
    missing = tmp_path / "nope.yaml"
    assert main(["run", "--config", str(missing)]) == 2
    assert str(missing) in capsys.readouterr().err


@pytest.mark.udp
def test_unopenable_link_exits_2_naming_the_connection_and_leaves_no_empty_log(tmp_path, capsys):
    good = tmp_path / "ok.yaml"
    good.write_text("mission: {waypoints: [{north_m: 0, east_m: 10}]}\n")
    logs = tmp_path / "logs"
    assert main(["run", "--config", str(good), "--mavlink", "udpin:999.1.1.1:14540", "--log-dir", str(logs)]) == 2
    assert "udpin:999.1.1.1:14540" in capsys.readouterr().err
    assert list(logs.glob("*.tlog")) == []


def test_console_entry_point_reports_a_bad_config_without_a_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("mission:\n  final_action: crash\n")
    proc = subprocess.run([sys.executable, "-m", "companion", "run", "--config", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "mission.final_action" in proc.stderr and str(bad) in proc.stderr


@pytest.mark.udp
def test_duration_runs_the_daemon_and_logs_levels_to_stderr(tmp_path):
    """No autopilot at all: it serves for --duration, records its own
    HEARTBEATs and exits 0, logging with level names and no colour codes."""
    cfg = tmp_path / "c.yaml"
    cfg.write_text("mission: {waypoints: [{north_m: 0, east_m: 10}]}\n")
    proc = subprocess.run([sys.executable, "-m", "companion", "run", "--config", str(cfg),
                           "--mavlink", f"udpin:127.0.0.1:{free_udp_port()}", "--log-dir", str(tmp_path / "logs"),
                           "--duration", "1.5"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert any(line.startswith("INFO companion.runtime.daemon: companion running") for line in lines), lines
    assert "\x1b[" not in proc.stderr
    logs = list((tmp_path / "logs").glob("*.tlog"))
    assert len(logs) == 1 and logs[0].stat().st_size > 0


@pytest.mark.udp
def test_under_systemd_journal_each_line_carries_its_syslog_priority(tmp_path):
    """With stderr connected to the journal ($JOURNAL_STREAM = its dev:inode),
    lines start with the sd-daemon(3) prefix the journal turns into a priority."""
    import os
    cfg = tmp_path / "c.yaml"
    cfg.write_text("recording: {enabled: false}\nmission: {waypoints: [{north_m: 0, east_m: 10}]}\n")
    err_path = tmp_path / "stderr"
    with open(err_path, "wb") as err:
        st = os.fstat(err.fileno())
        env = dict(os.environ, JOURNAL_STREAM=f"{st.st_dev}:{st.st_ino}")
        proc = subprocess.run([sys.executable, "-m", "companion", "run", "--config", str(cfg),
                               "--mavlink", f"udpin:127.0.0.1:{free_udp_port()}", "--duration", "0.5"],
                              stderr=err, env=env, timeout=60)
    assert proc.returncode == 0
    lines = err_path.read_text().splitlines()
    assert lines and all(line.startswith(("<6>INFO ", "<4>WARNING ", "<3>ERROR ")) for line in lines), lines
    assert any(line.startswith("<6>INFO companion.runtime.daemon: companion running") for line in lines)


@pytest.mark.parametrize("content,words", [(None, "no such file"), (b"0123", "4 bytes")])
def test_a_missing_or_malformed_signing_key_exits_2_naming_config_key_and_key_file(tmp_path, capsys,
                                                                                  content, words):
    key = tmp_path / "signing.key"
    if content is not None:
        key.write_bytes(content)
    cfg = tmp_path / "signed.yaml"
    cfg.write_text("link:\n  signing_key_file: signing.key\n")
    assert main(["run", "--config", str(cfg), "--mavlink", f"udpin:127.0.0.1:{free_udp_port()}",
                 "--log-dir", str(tmp_path / "logs")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(cfg) in err[0] and "link.signing_key_file" in err[0] and str(key) in err[0] and words in err[0]
    assert not (tmp_path / "logs").exists()


@pytest.mark.udp
def test_a_signed_run_logs_that_signing_is_on(tmp_path):
    (tmp_path / "signing.key").write_text(bytes(range(1, 33)).hex() + "\n")
    (tmp_path / "signing.key").chmod(0o600)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("link: {signing_key_file: signing.key, signing_link_id: 4}\nrecording: {enabled: false}\n"
                   "mission: {waypoints: [{north_m: 0, east_m: 10}]}\n")
    proc = subprocess.run([sys.executable, "-m", "companion", "run", "--config", str(cfg),
                           "--mavlink", f"udpin:127.0.0.1:{free_udp_port()}", "--duration", "0.5"],
                          capture_output=True, text=True, timeout=60, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert "MAVLink 2 signing on: link id 4, unsigned packets rejected" in proc.stderr
    assert bytes(range(1, 33)).hex() not in proc.stderr


@pytest.mark.parametrize("conn, words", [
    ("udpin:127.0.0.1:99999", ["udpin:127.0.0.1:99999", "port must be 1-65535"]),
    ("foo:bar", ["foo:bar", "unknown scheme 'foo'", "udpin:HOST:PORT", "udpout:HOST:PORT", "tcp:HOST:PORT",
                 "tcpin:HOST:PORT", "DEVICE[,BAUD]"]),
    ("", ["empty connection string"]),
])
def test_a_bad_connection_string_exits_2_with_one_line_naming_it(tmp_path, capsys, conn, words):
    # Given a config that could fly, and a malformed --mavlink
    assert main(["run", "--mavlink", conn, "--log-dir", str(tmp_path / "logs"), "--duration", "0.5"]) == 2
    # Then one line says which string and what is wrong, and nothing was opened or recorded
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("companion run: ") and all(w in line for w in words), line
    assert not (tmp_path / "logs").exists()


@pytest.mark.udp
def test_a_port_already_in_use_exits_2_naming_the_endpoint(tmp_path, capsys):
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as pymavlink's own listener does
        taken.bind(("127.0.0.1", 0))
        port = taken.getsockname()[1]
        assert main(["run", "--mavlink", f"udpin:127.0.0.1:{port}", "--log-dir", str(tmp_path / "logs"),
                     "--duration", "0.5"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert f"127.0.0.1:{port} is already in use" in line


def test_an_empty_config_file_is_refused_before_flight_for_want_of_waypoints(tmp_path, capsys):
    # Given an empty config file (every default: no mission waypoints)
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    # When the daemon is started with it, Then it refuses to fly a mission of 0 waypoints
    assert main(["run", "--config", str(empty), "--log-dir", str(tmp_path / "logs"), "--duration", "0.5"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert str(empty) in line and "mission.waypoints" in line and "no mission waypoints" in line
    assert not (tmp_path / "logs").exists()


def test_a_waypoint_outside_the_geofence_is_refused_naming_file_key_and_value(tmp_path, capsys):
    cfg = tmp_path / "far.yaml"
    cfg.write_text("mission:\n  waypoints:\n    - {north_m: 0, east_m: 100}\n    - {north_m: 0, east_m: 1500}\n")
    assert main(["run", "--config", str(cfg), "--log-dir", str(tmp_path / "logs"), "--duration", "0.5"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert str(cfg) in line and "mission.waypoints[1]" in line and "1500" in line and "geofence" in line


@pytest.mark.parametrize("command", ["plan", "paper", "replay", "run", "demo", "sweep"])
def test_every_subcommand_help_ends_with_its_exit_codes(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = capsys.readouterr().out
    epilog = text[text.index("exit codes:"):]
    assert [line.split()[0] for line in epilog.splitlines()[1:] if line[:3].strip().isdigit()] == ["0", "1", "2",
                                                                                                  "130"]


def test_top_level_help_and_the_readme_document_the_exit_codes(capsys):
    from pathlib import Path
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "exit codes" in capsys.readouterr().out
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "### Exit codes" in readme and "| 1 | the mission failed or animals were disturbed" in readme


def test_ctrl_c_outside_a_flight_exits_130_without_a_traceback(monkeypatch, capsys):
    import companion.cli.plan as plan

    # Given a command the user interrupts (Ctrl-C) while it works
    def interrupted(_args):
        raise KeyboardInterrupt

    monkeypatch.setattr(plan, "run", interrupted)

    # When it runs, then it exits 130, the shell's code for SIGINT, and prints no traceback
    assert main(["plan"]) == 130
    assert "Traceback" not in capsys.readouterr().err
