"""`companion sweep --cluster slurm|pbs`: workers as batch jobs through dask-jobqueue.
No queue here, so the job scripts are checked, not submitted."""

import subprocess
import sys

import pytest

from companion.core.errors import InvalidInput
from companion.sweep.batch import BatchSpec, batch_cluster


@pytest.mark.parametrize("kind, directives", [
    ("slurm", ["#SBATCH -p savanna", "#SBATCH -A wildlife", "#SBATCH --cpus-per-task=16", "#SBATCH --mem=30G",   # 32 GB = 29.8 GiB
               "#SBATCH -t 04:00:00"]),
    ("pbs", ["#PBS -q savanna", "#PBS -A wildlife", "ncpus=16", "#PBS -l walltime=04:00:00"]),
])
def test_a_batch_job_is_one_node_of_single_threaded_flight_workers(kind, directives):
    # Given a sweep asking for 16-core jobs with 32 GB each on a named queue and account
    spec = BatchSpec(kind, jobs=8, cores=16, memory="32GB", walltime="04:00:00", queue="savanna", account="wildlife")

    # When the cluster is made (not scaled: nothing is submitted)
    cluster = batch_cluster(spec, scheduler_host="127.0.0.1")
    try:
        script = cluster.job_script()
    finally:
        cluster.close()

    # Then its job script asks the queue for that, and starts 16 one-thread workers connecting back here
    for directive in directives:
        assert directive in script
    assert "--nworkers 16" in script and "--nthreads 1" in script and "tcp://127.0.0.1:" in script


def test_a_batch_spec_refuses_nonsense_naming_the_option():
    with pytest.raises(InvalidInput, match="--cluster"):
        BatchSpec("lsf")
    with pytest.raises(InvalidInput, match="--jobs"):
        BatchSpec("slurm", jobs=0)


def test_the_dry_run_prints_the_job_script_and_flies_nothing(tmp_path):
    # When the sweep is asked for SLURM jobs as a dry run
    proc = subprocess.run([sys.executable, "-m", "companion", "sweep", "configs/families/charging.yaml",
                           "--seeds", "1-3", "--out", str(tmp_path / "out"), "--cluster", "slurm",
                           "--job-cores", "4", "--dry-run"], capture_output=True, text=True, timeout=120)

    # Then it prints the script it would submit, and no flight is flown or stored
    assert proc.returncode == 0, proc.stderr
    assert "#SBATCH --cpus-per-task=4" in proc.stdout
    assert not (tmp_path / "out" / "results.jsonl").exists()


def test_cluster_and_scheduler_exclude_each_other(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "companion", "sweep", "configs/families/charging.yaml",
                           "--out", str(tmp_path), "--cluster", "pbs", "--scheduler", "tcp://127.0.0.1:8786"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "not allowed with argument" in proc.stderr
