"""A sweep on a university cluster's batch queue: SLURM or PBS through dask-jobqueue.

    cluster = batch_cluster(BatchSpec("slurm", jobs=8, cores=16, memory="32GB", walltime="04:00:00"))

Each batch job is one node's worth of Dask workers: `cores` single-threaded
worker processes (a flight holds the GIL, threads would not help), sharing
`memory`. The scheduler runs here, on the login node that starts the sweep;
the jobs connect back to it, so they need this package (the same Python
environment, at the same path) and the family files at the same paths, as
with `--scheduler`. `job_script()` shows what would be submitted
(`companion sweep --cluster slurm --dry-run` prints it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from companion.core.errors import InvalidInput

KINDS = ("slurm", "pbs")


@dataclass(frozen=True)
class BatchSpec:
    kind: str                      # "slurm" | "pbs"
    jobs: int = 1                  # batch jobs to keep running
    cores: int = 1                 # per job: worker processes
    memory: str = "4GB"            # per job
    walltime: str = "02:00:00"
    queue: str | None = None       # SLURM partition / PBS queue
    account: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InvalidInput("--cluster", self.kind, f"must be one of {', '.join(KINDS)}")
        for name in ("jobs", "cores"):
            if getattr(self, name) < 1:
                raise InvalidInput(f"--job-{name}" if name == "cores" else "--jobs", getattr(self, name),
                                   "must be >= 1")


def batch_cluster(spec: BatchSpec, scheduler_host: str | None = None) -> Any:
    """The dask-jobqueue cluster for `spec`, not yet scaled (`cluster.scale(jobs=spec.jobs)` submits)."""
    from dask_jobqueue import PBSCluster, SLURMCluster  # only when a batch sweep runs

    scheduler: dict[str, Any] = {"dashboard_address": ":0"}
    if scheduler_host is not None:
        scheduler["host"] = scheduler_host
    kind = SLURMCluster if spec.kind == "slurm" else PBSCluster
    return kind(cores=spec.cores, processes=spec.cores, memory=spec.memory, walltime=spec.walltime,
                queue=spec.queue, account=spec.account, scheduler_options=scheduler)
