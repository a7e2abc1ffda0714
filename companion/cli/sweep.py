"""`companion sweep FAMILY.yaml ... --seeds 1-20 --configs ours,classic --out DIR`

Flies every (family, seed, config) in lockstep on Dask (a local cluster of
--workers processes, --scheduler tcp://HOST:8786, or batch jobs on a SLURM or
PBS queue: --cluster slurm|pbs --jobs N --job-cores C --job-memory M
--walltime HH:MM:SS [--queue Q] [--account A]; --dry-run prints the job
script and submits nothing), appends each result to
DIR/results.jsonl as it lands (a rerun skips what is there), flies the worst
flight of each (family, config) again for its map in DIR/worst/ (unless
--no-worst-maps; a rerun draws only the missing ones), and writes
DIR/summary.md. Configs: ours, classic (the paper's n = 0), paper1, paper2
(its n = 1, 2). Bad input (seeds, config names, a missing family file) is
exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from companion.core.errors import InvalidInput
from companion.sweep.batch import KINDS, BatchSpec, batch_cluster
from companion.sweep.flight import CONFIGS

HELP = "fly scenario families over many seeds and planner configs (Dask), results.jsonl + summary.md"
EXIT_CODES = """exit codes:
  0  every flight ran and is on file (disturbances are results in summary.md, not failures)
  1  a flight raised even after its retries
  2  bad input: family files, seeds, configs, arguments
  130  interrupted (Ctrl-C); the flights already on file stay there"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("families", nargs="+", metavar="FAMILY.yaml", help="scenario family files")
    parser.add_argument("--seeds", default="1-20", help="seeds: 'A-B' (inclusive), 'N', or a comma list of both")
    parser.add_argument("--configs", default="ours,classic", help=f"comma list of {', '.join(CONFIGS)}")
    parser.add_argument("--out", required=True, type=Path, help="output folder (results.jsonl, summary.md)")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    parser.add_argument("--worst-maps", action=argparse.BooleanOptionalAction, default=True,
                        help="fly each (family, config)'s worst flight again for a map in OUT/worst/ (default on)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", default=None, help="a running Dask scheduler, e.g. tcp://HOST:8786")
    where.add_argument("--cluster", choices=KINDS, help="submit workers as batch jobs (dask-jobqueue); the "
                       "jobs need this environment and the family files at the same paths")
    batch = parser.add_argument_group("batch jobs (--cluster)")
    batch.add_argument("--jobs", type=int, default=1, help="batch jobs to run (default 1)")
    batch.add_argument("--job-cores", type=int, default=1, help="worker processes per job (default 1)")
    batch.add_argument("--job-memory", default="4GB", help="memory per job (default 4GB)")
    batch.add_argument("--walltime", default="02:00:00", help="per job (default 02:00:00)")
    batch.add_argument("--queue", help="SLURM partition / PBS queue")
    batch.add_argument("--account", help="account to charge")
    batch.add_argument("--dry-run", action="store_true", help="print the job script, submit nothing")


def parse_seeds(text: str) -> list[int]:
    """'1-20' -> 1..20; '3' -> [3]; '1-3,7' -> [1, 2, 3, 7] (order kept, no repeats)."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        low, sep, high = part.partition("-")
        try:
            first = int(low)
            last = int(high) if sep else first
        except ValueError:
            raise InvalidInput("--seeds", text,
                               "expected A-B, N or a comma list of them (non-negative integers)") from None
        if first < 0 or last < first:
            raise InvalidInput("--seeds", text, f"range {part!r} is empty or negative")
        seeds.extend(s for s in range(first, last + 1) if s not in seeds)
    return seeds


def parse_configs(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    unknown = [n for n in names if n not in CONFIGS]
    if not names or unknown:
        raise InvalidInput("--configs", text, f"unknown config(s) {unknown}; known: {', '.join(CONFIGS)}")
    return list(dict.fromkeys(names))


def run(args: argparse.Namespace) -> int:
    seeds = parse_seeds(args.seeds)
    configs = parse_configs(args.configs)
    for family in args.families:
        if not Path(family).is_file():
            raise InvalidInput("FAMILY.yaml", family, "no such file")
    if args.workers < 1:
        raise InvalidInput("--workers", args.workers, "must be >= 1")
    batch = None
    if args.cluster is not None:
        batch = BatchSpec(args.cluster, jobs=args.jobs, cores=args.job_cores, memory=args.job_memory,
                          walltime=args.walltime, queue=args.queue, account=args.account)
        if args.dry_run:
            cluster = batch_cluster(batch)
            print(cluster.job_script())
            cluster.close()
            return 0
    # Dask only when a sweep really runs (not for `companion --help`).
    from companion.sweep.engine import run_sweep
    outcome = run_sweep(args.families, seeds, configs, args.out, workers=args.workers, scheduler=args.scheduler,
                        batch=batch, worst_maps=args.worst_maps)
    print(f"sweep: {outcome.flown} flown, {outcome.skipped} already on file, {outcome.failed} failed, "
          f"{outcome.maps_drawn} worst-flight maps drawn; {outcome.summary_path}", file=sys.stderr)
    return 0 if outcome.failed == 0 else 1
