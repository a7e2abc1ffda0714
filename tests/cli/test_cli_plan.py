"""The command line: `companion plan` (scenario and MovingAI), `paper`,
and errors as one line on stderr with exit code 2."""

import json
import shutil
from pathlib import Path

import pytest

from companion.cli.main import COMMANDS, main
from tests.shared_data import MOVINGAI

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "configs" / "plans" / "paper_14x10.yaml"
DATA = MOVINGAI
needs_arena = pytest.mark.skipif(not (DATA / "arena.map").exists(), reason="MovingAI data not present")


def test_every_registered_command_is_listed_in_help(capsys):
    # When help is asked for
    with pytest.raises(SystemExit):
        main(["--help"])

    # Then it lists every registered command
    out = capsys.readouterr().out
    for name, _ in COMMANDS:
        assert name in out


def test_plan_prints_path_waypoints_length_clearance_expansions_time(capsys):
    # When `companion plan` runs on the paper's scenario
    assert main(["plan", str(PAPER)]) == 0

    # Then it prints the path, its length, waypoints, clearance to each animal, expansions and time
    out = capsys.readouterr().out
    for word in ("path:", "length", "waypoints", "clearance", "expanded", "µs", "A1", "A2"):
        assert word in out


def test_plan_json_is_one_object(capsys):
    # When `companion plan --json` runs on the paper's scenario
    assert main(["plan", str(PAPER), "--json"]) == 0

    # Then it prints one JSON object with the start, goal, expansions and clearances
    (line,) = capsys.readouterr().out.strip().splitlines()
    d = json.loads(line)
    assert d["start"] == [3, 2] and d["goal"] == [4, 9] and d["expanded"] > 0 and len(d["clearance"]) == 2


def test_plan_png_is_written(tmp_path, capsys):
    # When `companion plan --png` runs
    png = tmp_path / "plan.png"
    assert main(["plan", str(PAPER), "--png", str(png)]) == 0

    # Then the PNG is written
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scenario_typo_is_one_line_on_stderr_and_exit_2(tmp_path, capsys):
    # Given a scenario with a misspelt animal key
    f = tmp_path / "bad.yaml"
    f.write_text("grid: {rows: 5, cols: 5}\nstart: [0, 0]\ngoal: [4, 4]\nanimals:\n  - {specis: koala, at: [1, 1]}\n")

    # When `companion plan` runs on it
    # Then it exits 2 with one line on stderr naming the file (its full path), the key and the keys allowed
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"companion plan: {f}: animals[0].specis: unknown key 'specis' "
                   "(expected one of ['at', 'confidence', 'name', 'radius_m', 'species'])"]


def test_missing_file_and_bad_arguments_exit_2(tmp_path, capsys):
    # When `companion plan` gets a missing file, no scenario, a scenario and a map, or half a map
    # Then each exits 2 and writes one line on stderr, never a traceback
    assert main(["plan", str(tmp_path / "none.yaml")]) == 2
    assert main(["plan"]) == 2
    assert main(["plan", str(PAPER), "--map", "x.map", "--scen", "x.scen"]) == 2
    assert main(["plan", "--map", "x.map"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 4


def test_no_path_is_one_line_and_exit_1(tmp_path, capsys):
    # Given a scenario whose goal is walled off
    f = tmp_path / "walled.yaml"
    f.write_text("grid: {rows: 5, cols: 5}\nstart: [0, 0]\ngoal: [0, 4]\nobstacles:\n  - rect: [[0, 2], [4, 2]]\n")

    # When `companion plan` runs on it
    # Then it exits 1 and says there is no path
    assert main(["plan", str(f)]) == 1
    assert "no path" in capsys.readouterr().err


@needs_arena
def test_movingai_prints_one_json_line_per_problem_then_a_summary(capsys):
    # When `companion plan` runs on the MovingAI arena with --json
    # Then it prints one JSON line per problem, each solved at its optimum, then a summary with no mismatch
    assert main(["plan", "--map", str(DATA / "arena.map"), "--scen", str(DATA / "arena.map.scen"), "--json"]) == 0
    lines = [json.loads(line) for line in capsys.readouterr().out.strip().splitlines()]
    problems, summary = lines[:-1], lines[-1]
    assert len(problems) == 130
    assert all({"length", "optimal", "seconds"} <= p.keys() and p["ok"] for p in problems)
    assert summary["summary"] and summary["mismatches"] == 0


@needs_arena
def test_movingai_length_mismatch_exits_non_zero(tmp_path, capsys):
    # Given the arena with a scenario that claims a wrong optimum
    shutil.copy(DATA / "arena.map", tmp_path / "arena.map")
    lines = (DATA / "arena.map.scen").read_text().splitlines()
    fields = lines[1].split("\t")
    fields[8] = f"{float(fields[8]) + 0.01:.8f}"            # claim a wrong optimum
    (tmp_path / "arena.map.scen").write_text("\n".join([lines[0], "\t".join(fields)]) + "\n")

    # When `companion plan` runs on it
    # Then it exits 1 and reports the mismatch
    assert main(["plan", "--map", str(tmp_path / "arena.map"), "--scen", str(tmp_path / "arena.map.scen")]) == 1
    out = capsys.readouterr().out
    assert "MISMATCH" in out and "1 mismatches" in out


def test_paper_writes_the_figures_and_table(tmp_path, capsys):
    # When `companion paper` runs
    # Then it prints the table with the paper's times and writes the three figures
    assert main(["paper", "--out", str(tmp_path), "--runs", "2"]) == 0
    out = capsys.readouterr().out
    assert "3.687" in out and "7.829" in out
    assert {p.name for p in tmp_path.iterdir()} == {"fig8_n0.png", "fig9_n1.png", "fig10_n2.png"}
