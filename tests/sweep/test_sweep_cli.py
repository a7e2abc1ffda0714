"""`companion sweep`: argument parsing, bad input exits 2, and one tiny
end-to-end sweep on a one-worker local Dask cluster (the paper's n = 1 among
its configs, the worst flights' maps drawn) that a rerun leaves alone."""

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
from companion.sweep.flight import TIMING_FIELDS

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
    assert parse_configs("classic,paper1,paper2") == ["classic", "paper1", "paper2"]
    with pytest.raises(InvalidInput):
        parse_configs("ours,paper3")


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


def test_a_tiny_sweep_stores_every_flight_once_and_maps_the_worst(tmp_path):
    # Given the tiny family, 2 seeds x ours/classic/paper1, a 30 s time limit
    configs = ["ours", "classic", "paper1"]
    # When swept on a one-worker local cluster
    first = run_sweep([TINY], [1, 2], configs, tmp_path, workers=1, time_limit_s=30.0)
    # Then six records land, one per triple, and a summary is written
    records = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert (first.flown, first.skipped, first.failed) == (6, 0, 0)
    assert sorted((r["seed"], r["config"]) for r in records) == [
        (s, c) for s in (1, 2) for c in ("classic", "ours", "paper1")]
    assert all(r["family"] == "tiny" and r["disturbances"] == 0 and r["flight_time_s"] > 0 for r in records)
    assert all(r["plan_median_ms"] > 0 for r in records)
    summary = (tmp_path / "summary.md").read_text()
    assert "| tiny | ours | 2 |" in summary and "| tiny | paper1 | 2 |" in summary
    assert (tmp_path / "rates.png").stat().st_size > 0 and "rates.png" in summary
    assert (tmp_path / "times.png").stat().st_size > 0 and "times.png" in summary
    # And the paper's trend is compared paired on the seeds, classic (n = 0) against paper1 (n = 1)
    assert "| classic (n = 0) | paper1 (n = 1) | 2 |" in summary
    # And each config's worst flight (none completed in 30 s: the lower seed) has its map, linked
    assert first.maps_drawn == 3
    for config in configs:
        assert (tmp_path / "worst" / f"tiny-1-{config}.png").stat().st_size > 0
        assert f"(worst/tiny-1-{config}.png)" in summary
    # When run again
    second = run_sweep([TINY], [1, 2], configs, tmp_path, workers=1, time_limit_s=30.0)
    # Then nothing is flown, drawn or added
    assert (second.flown, second.skipped, second.maps_drawn) == (0, 6, 0)
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == 6


def test_two_family_files_of_one_name_are_refused(tmp_path):
    twin = tmp_path / "twin.yaml"
    twin.write_text(TINY.read_text())          # same `name: tiny`
    assert main(["sweep", str(TINY), str(twin), "--out", str(tmp_path / "out")]) == 2



def _results(out_dir: Path) -> dict[tuple, dict]:
    records = [json.loads(line) for line in (out_dir / "results.jsonl").read_text().splitlines()]
    return {(r["family"], r["seed"], r["config"]): {k: v for k, v in r.items() if k not in TIMING_FIELDS}
            for r in records}


def test_two_workers_give_the_same_results_as_one_and_a_killed_worker_costs_no_flight(tmp_path):
    from distributed import Client, LocalCluster

    # Given the tiny family swept on one worker
    seeds, configs = [1, 2, 3], ["ours", "classic"]
    run_sweep([TINY], seeds, configs, tmp_path / "one", workers=1, time_limit_s=20.0, worst_maps=False)

    # When the same sweep runs on two workers, one of which is killed once the first flight has landed
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, \
            Client(cluster) as client:
        out = tmp_path / "two"
        results = out / "results.jsonl"
        done: list = []
        sweep = threading.Thread(target=lambda: done.append(
            run_sweep([TINY], seeds, configs, out, client=client, time_limit_s=20.0, worst_maps=False)))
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
