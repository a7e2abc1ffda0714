"""Run a sweep's pending flights on Dask and store each as it lands.

    run_sweep(["configs/families/charging.yaml"], range(1, 21), ["ours", "classic"], "out/")

Local by default: a `distributed.LocalCluster` of `workers` single-threaded
processes (the planner and the World hold the GIL; threads would not help).
`scheduler="tcp://HOST:8786"` uses a running cluster instead; its workers
need this package and the family files at the same paths. `batch=BatchSpec(
"slurm" | "pbs", ...)` submits batch jobs of workers to a cluster's queue
(companion.sweep.batch, dask-jobqueue) and runs the scheduler here. Each flight is
one task with `retries=2`, so a worker that dies costs a retry, not the
sweep. Results stream back through `as_completed` into the ResultStore, and
a tqdm bar (with ETA) on stderr counts them.

Then, unless `worst_maps=False`, the worst flight of each (family, config)
(companion.sweep.worst) whose map is not yet in OUT/worst/ is flown again on
the same cluster, watched for its map, and drawn here (the workers need not
share OUT). A map that fails is said on stderr and left out; the flights stand.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from distributed import Client, LocalCluster, as_completed
from tqdm import tqdm

from companion.core.errors import InvalidInput
from companion.reports.demo_map import draw_map
from companion.sweep.batch import BatchSpec, batch_cluster
from companion.sweep.family import load_family
from companion.sweep.flight import TIMING_FIELDS, fly_flight, fly_one
from companion.sweep.stats import write_summary
from companion.sweep.store import ResultStore, Triple
from companion.sweep.worst import map_path, worst_flights

TASK_RETRIES = 2


@dataclass(frozen=True)
class SweepOutcome:
    flown: int          # flights finished and stored by this run
    skipped: int        # already on file from an earlier run
    failed: int         # raised even after the retries
    summary_path: Path
    maps_drawn: int = 0  # worst flights' maps drawn by this run


def run_sweep(family_paths: Sequence[str | Path], seeds: Iterable[int], configs: Sequence[str],
              out_dir: str | Path, *, workers: int = 2, scheduler: str | None = None,
              batch: BatchSpec | None = None, time_limit_s: float | None = None,
              client: Client | None = None, worst_maps: bool = True) -> SweepOutcome:
    """Fly every (family, seed, config) not yet in `out_dir`/results.jsonl,
    then draw the worst flights' maps (`worst_maps`, see the module docstring).
    `client`: an existing Dask client (tests); else `scheduler`, else `batch`
    jobs, else a LocalCluster."""
    store = ResultStore(out_dir)
    by_name: dict[str, str] = {}
    for p in family_paths:
        name = load_family(p).name
        if by_name.setdefault(name, str(Path(p))) != str(Path(p)):
            # results.jsonl keys flights by family name: two files of one name would mix.
            raise InvalidInput("FAMILY.yaml", str(p), f"family name {name!r} is also {by_name[name]}'s")
    seeds = list(seeds)
    wanted: list[Triple] = [(name, s, c) for name in by_name for s in seeds for c in configs]
    todo = store.pending(wanted)
    skipped = len(wanted) - len(todo)
    failed = drawn = 0
    if todo or (worst_maps and _missing_maps(store.records, by_name, out_dir)):
        with _client(client, scheduler, workers, batch) as dask:
            failed = _fly_pending(dask, todo, by_name, store, time_limit_s)
            if worst_maps:
                drawn = _draw_worst_maps(dask, _missing_maps(store.records, by_name, out_dir), by_name, out_dir,
                                         time_limit_s)
    summary = write_summary(store.records, out_dir)
    return SweepOutcome(flown=len(todo) - failed, skipped=skipped, failed=failed, summary_path=summary,
                        maps_drawn=drawn)


def _fly_pending(dask: Client, todo: list[Triple], by_name: dict[str, str], store: ResultStore,
                 time_limit_s: float | None) -> int:
    """Fly `todo`, storing each record as it lands; how many failed."""
    failed = 0
    futures = {dask.submit(fly_one, by_name[f], s, c, time_limit_s, key=f"fly-{f}-{s}-{c}",
                           retries=TASK_RETRIES, pure=False): (f, s, c) for f, s, c in todo}
    with tqdm(total=len(todo), desc="sweep", unit="flight", file=sys.stderr, disable=not todo) as bar:
        for future in as_completed(futures):
            if future.status == "error":
                failed += 1
                bar.write(f"sweep: {futures[future]} failed: {future.exception()!r}", file=sys.stderr)
            else:
                store.append(future.result())
            bar.update(1)
    return failed


def _missing_maps(records: list[dict[str, Any]], by_name: dict[str, str], out_dir: str | Path) -> list[dict[str, Any]]:
    """The worst flights of this run's families whose map is not drawn yet."""
    return [r for r in worst_flights(records).values()
            if r["family"] in by_name and not map_path(out_dir, r).exists()]


def _draw_worst_maps(dask: Client, worst: list[dict[str, Any]], by_name: dict[str, str], out_dir: str | Path,
                     time_limit_s: float | None) -> int:
    """Fly each of `worst` again, watched, and draw its map; how many were drawn."""
    futures = {dask.submit(fly_flight, by_name[r["family"]], r["seed"], r["config"], time_limit_s, with_map=True,
                           key=f"map-{r['family']}-{r['seed']}-{r['config']}", retries=TASK_RETRIES,
                           pure=False): r for r in worst}
    drawn = 0
    with tqdm(total=len(worst), desc="worst maps", unit="map", file=sys.stderr, disable=not worst) as bar:
        for future in as_completed(futures):
            r = futures[future]
            if future.status == "error":
                bar.write(f"sweep: the map of {map_path(out_dir, r).name} failed: {future.exception()!r}",
                          file=sys.stderr)
            else:
                flight = future.result()
                if _untimed(flight.record) != _untimed(r):
                    bar.write(f"sweep: {map_path(out_dir, r).name}: the flight flown again differs from its "
                              "record (another time limit or code?); drawn as flown now", file=sys.stderr)
                draw_map(flight.map_report, map_path(out_dir, r))
                drawn += 1
            bar.update(1)
    return drawn


def _untimed(record: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in record.items() if k not in TIMING_FIELDS}


class _client:
    """The given client (left open), or one this sweep opens and closes."""

    def __init__(self, given: Client | None, scheduler: str | None, workers: int,
                 batch: BatchSpec | None = None) -> None:
        self.given, self.scheduler, self.workers, self.batch = given, scheduler, workers, batch
        self.opened: list[Any] = []

    def __enter__(self) -> Client:
        if self.given is not None:
            return self.given
        # dask configures its own handlers at INFO; the in-process scheduler and nanny say only problems
        # (`companion -v sweep` still lowers the root level, not these).
        logging.getLogger("distributed").setLevel(logging.WARNING)
        if self.scheduler is not None:
            client = Client(self.scheduler)
        elif self.batch is not None:
            cluster = batch_cluster(self.batch)
            cluster.scale(jobs=self.batch.jobs)
            self.opened.append(cluster)
            client = Client(cluster)
        else:
            cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=logging.WARNING)   # any free port
            self.opened.append(cluster)
            client = Client(cluster)
        self.opened.insert(0, client)
        return client

    def __exit__(self, *_exc: object) -> None:
        for thing in self.opened:
            thing.close()
