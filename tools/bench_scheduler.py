#!/usr/bin/env python3
"""Dask's cost per sweep task: what `companion sweep` pays per flight on top of the flight.

Submits N tasks that do no work and return a record the size of a sweep
record (about 1 KB of JSON-able values), exactly as companion.sweep.engine
submits flights (one task each, retries=2, pure=False, results through
as_completed), on a LocalCluster of single-threaded worker processes.
Prints the wall time per task and the worker core-seconds per task; the
scale estimate in the README (flights per core-hour, 100,000 flights on 64
and 512 cores) adds this to the measured core-seconds of a flight.

    .venv/bin/python tools/bench_scheduler.py [--tasks 2000] [--workers 2]
"""

from __future__ import annotations

import argparse
import logging
import time

from distributed import Client, LocalCluster, as_completed

RECORD_KEYS = 40            # a flight record has about this many flat fields


def empty_flight(family: str, seed: int, config: str) -> dict[str, object]:
    """A record-sized result and no work: only the scheduler is measured."""
    record: dict[str, object] = {"family": family, "seed": seed, "config": config}
    record.update({f"field_{i}": float(i) * seed for i in range(RECORD_KEYS)})
    return record


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    logging.getLogger("distributed").setLevel(logging.WARNING)
    started = time.perf_counter()
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.WARNING) as cluster, Client(cluster) as client:
        up_s = time.perf_counter() - started
        t0 = time.perf_counter()
        futures = [client.submit(empty_flight, "family", seed, "ours", key=f"fly-family-{seed}-ours",
                                 retries=2, pure=False) for seed in range(args.tasks)]
        landed = sum(1 for future in as_completed(futures) if future.result()["seed"] is not None)
        wall_s = time.perf_counter() - t0
    per_task_ms = 1e3 * wall_s / landed
    print(f"cluster start: {up_s:.2f} s ({args.workers} worker processes)")
    print(f"{landed} empty tasks in {wall_s:.2f} s: {per_task_ms:.2f} ms wall per task, "
          f"{per_task_ms * args.workers:.2f} ms of worker time per task, "
          f"{landed / wall_s:.0f} tasks/s through one scheduler")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
