"""The Ray executor: each job a Ray task with its CPU and GPU request, on a cluster or a local Ray instance.

Ray places the tasks and sets each one's `CUDA_VISIBLE_DEVICES`; a fractional GPU request (0.5) packs two
runs on one GPU. A task whose worker or node dies is run again by Ray (up to `retries` times), and a job whose
`embody run` fails is retried inside its task, as with every executor. Needs the `ray` extra.
"""

from __future__ import annotations

from collections.abc import Callable

from embody.errors import UserError
from embody.sweep.grid import Job
from embody.sweep.job import Outcome, job_env, run_job


def run(
    jobs: list[Job],
    out: str,
    extra: list[str],
    *,
    address: str | None,
    cpus: float,
    gpus: float,
    threads: int,
    retries: int,
    report: Callable[[Outcome], None] = print,
) -> list[Outcome]:
    """Run `jobs` as Ray tasks on the cluster at `address` (a Ray already started here, or a new local one)."""
    try:
        import ray
    except ImportError:
        raise UserError('--executor ray needs Ray: pip install -e ".[ray]"') from None
    if not ray.is_initialized():
        try:
            ray.init(address=address, log_to_driver=False)
        except ConnectionError as exc:
            raise UserError(f"--address {address}: no Ray cluster there ({exc})") from None
    task = ray.remote(run_job).options(num_cpus=cpus, num_gpus=gpus, max_retries=retries)
    env = job_env(threads)
    pending = {task.remote(job, out, extra, env, retries): job for job in jobs}
    outcomes = []
    while pending:
        (ref,), _ = ray.wait(list(pending), num_returns=1)
        job = pending.pop(ref)
        try:
            outcomes.append(ray.get(ref))
        except ray.exceptions.RayError as exc:  # the task itself failed: its worker or node died
            run = job.run_dir(out)
            outcomes.append(Outcome(job.label, -1, retries + 1, "?", run.log, str(exc).splitlines()[0]))
        report(outcomes[-1])
    return outcomes
