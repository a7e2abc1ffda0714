"""`companion sweep`: argument parsing, bad input exits 2, and one tiny
end-to-end sweep on a one-worker local Dask cluster that a rerun leaves alone."""

from __future__ import annotations

import json
import os
import signal
import threading
from pathlib import Path

import pytest

from companion.cli.main import main
from companion.cli.sweep import parse_configs, parse_seeds
from companion.core.errors import InvalidInput
from companion.sweep.engine import run_sweep

TINY = Path(__file__).with_name("tiny_family.yaml")


def test_seeds_ranges_singles_and_lists():
    assert parse_seeds("1-20") == list(range(1, 21))
    assert parse_seeds("7") == [7]
    assert parse_seeds("1-3, 7, 2") == [1, 2, 3, 7]


@pytest.mark.parametrize("text", ["5-2", "a-b", "", "1-", "-3"])
def test_bad_seeds_are_refused(text):
    with pytest.raises(InvalidInput):
        parse_seeds(text)


def test_configs_known_names_only():
    assert parse_configs("ours,classic,ours") == ["ours", "classic"]
    with pytest.raises(InvalidInput):
        parse_configs("ours,paper1")


@pytest.mark.parametrize("argv", [
    [str(TINY), "--seeds", "9-1"],
    [str(TINY), "--configs", "nope"],
    ["no_such_family.yaml"],
])
def test_bad_input_exits_2_and_names_the_problem(argv, tmp_path, capsys):
    assert main(["sweep", *argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "companion sweep:" in err
    assert not (tmp_path / "results.jsonl").exists()
    if argv[0] == "no_such_family.yaml":
        assert "no_such_family.yaml" in err


def test_a_tiny_sweep_stores_every_flight_once(tmp_path):
    # Given the tiny family, 2 seeds x ours/classic, a 30 s time limit
    # When swept on a one-worker local cluster
    first = run_sweep([TINY], [1, 2], ["ours", "classic"], tmp_path, workers=1, time_limit_s=30.0)
    # Then four records land, one per triple, and a summary is written
    records = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert (first.flown, first.skipped, first.failed) == (4, 0, 0)
    assert sorted((r["seed"], r["config"]) for r in records) == [
        (1, "classic"), (1, "ours"), (2, "classic"), (2, "ours")]
    assert all(r["family"] == "tiny" and r["disturbances"] == 0 and r["flight_time_s"] > 0 for r in records)
    assert "| tiny | ours | 2 |" in (tmp_path / "summary.md").read_text()
    assert (tmp_path / "rates.png").stat().st_size > 0 and "rates.png" in (tmp_path / "summary.md").read_text()
    # When run again
    second = run_sweep([TINY], [1, 2], ["ours", "classic"], tmp_path, workers=1, time_limit_s=30.0)
    # Then nothing is flown and nothing added
    assert (second.flown, second.skipped) == (0, 4)
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == 4


def test_two_family_files_of_one_name_are_refused(tmp_path):
    twin = tmp_path / "twin.yaml"
    twin.write_text(TINY.read_text())          # same `name: tiny`
    assert main(["sweep", str(TINY), str(twin), "--out", str(tmp_path / "out")]) == 2


# What a flight's record may differ in from run to run: wall-clock timings.
TIMING_FIELDS = ("wall_s", "plan_p99_ms")


def _results(out_dir: Path) -> dict[tuple, dict]:
    records = [json.loads(line) for line in (out_dir / "results.jsonl").read_text().splitlines()]
    return {(r["family"], r["seed"], r["config"]): {k: v for k, v in r.items() if k not in TIMING_FIELDS}
            for r in records}


def test_two_workers_give_the_same_results_as_one_and_a_killed_worker_costs_no_flight(tmp_path):
    from distributed import Client, LocalCluster

    # Given the tiny family swept on one worker
    seeds, configs = [1, 2, 3], ["ours", "classic"]
    run_sweep([TINY], seeds, configs, tmp_path / "one", workers=1, time_limit_s=20.0)

    # When the same sweep runs on two workers, one of which is killed once the first flight has landed
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        out = tmp_path / "two"
        results = out / "results.jsonl"
        done: list = []
        sweep = threading.Thread(target=lambda: done.append(
            run_sweep([TINY], seeds, configs, out, client=client, time_limit_s=20.0)))
        sweep.start()
        while sweep.is_alive() and not (results.exists() and results.read_text().strip()):
            sweep.join(0.05)
        pids = client.run(os.getpid)
        os.kill(pids[sorted(pids)[0]], signal.SIGKILL)       # no shutdown at all: its running flight is lost
        sweep.join(120)

    # Then it completes with every flight once, and every record is identical to the one-worker sweep's
    assert done and done[0].failed == 0
    assert len(results.read_text().splitlines()) == len(seeds) * len(configs)
    assert _results(out) == _results(tmp_path / "one")
