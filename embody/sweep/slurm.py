"""The SLURM executor: one array job through submitit, a task per job, with partition, time, GPU and CPU requests.

The requests come from flags, else from the sweep file's `slurm:` section. Each array task runs the same
`run_job` as the other executors, so it writes the same run directory files and retries the same way; watch
the array with `embody sweep FILE --status`. `cluster="local"` runs the array as subprocesses of this machine
through submitit's local executor (what the tests use). Needs the `slurm` extra.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from embody.errors import UserError
from embody.sweep.grid import Job, SlurmSection
from embody.sweep.job import Outcome, job_env, run_job


def parameters(section: SlurmSection, *, parallel: int, name: str) -> dict[str, Any]:
    """submitit's parameters for the array: the `slurm:` section (flags already merged in) and `parallel`."""
    params: dict[str, Any] = {
        "name": name,
        "slurm_array_parallelism": parallel,
        "timeout_min": section.time or 60,
    }
    if section.partition:
        params["slurm_partition"] = section.partition
    if section.gpus_per_job is not None:
        params["gpus_per_node"] = section.gpus_per_job
    params["cpus_per_task"] = section.cpus_per_job or 1
    return params


def submit(
    jobs: list[Job],
    out: str,
    extra: list[str],
    *,
    section: SlurmSection,
    parallel: int,
    retries: int,
    folder: Path,
    cluster: str = "slurm",
    name: str = "embody",
) -> list[Any]:
    """Submit `jobs` as one array job (its logs and pickles in `folder`); the submitit jobs, one per task."""
    try:
        import submitit
    except ImportError:
        raise UserError('--executor slurm needs submitit: pip install -e ".[slurm]"') from None
    try:
        executor = submitit.AutoExecutor(folder=folder, cluster=cluster)
    except RuntimeError as exc:  # no srun here
        raise UserError(f"--executor slurm: {exc}") from None
    executor.update_parameters(**parameters(section, parallel=parallel, name=name))
    env = job_env(section.cpus_per_job or 1)
    n = len(jobs)
    return executor.map_array(run_job, jobs, [out] * n, [extra] * n, [env] * n, [retries] * n)


def wait(submitted: list[Any], jobs: list[Job], out: str, report: Any = print) -> list[Outcome]:
    """Wait for every task of the array; a task that died outright becomes a failed Outcome."""
    outcomes = []
    for task, job in zip(submitted, jobs, strict=True):
        try:
            outcomes.append(task.result())
        except Exception as exc:  # noqa: BLE001 (submitit re-raises whatever killed the task)
            outcomes.append(Outcome(job.label, -1, 1, "?", job.run_dir(out).log, str(exc).splitlines()[-1]))
        report(outcomes[-1])
    return outcomes
