"""The local executor: up to N `embody run` processes at once on this machine, GPUs shared out among them.

No extra dependency: a thread per running job waits on its process. Each job gets `threads` CPU threads and,
where GPUs exist, the GPU with the fewest jobs on it (`CUDA_VISIBLE_DEVICES`), which is round-robin while
every job lasts as long as the others.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager

from embody.sweep.grid import Job
from embody.sweep.job import Outcome, job_env, run_job


def visible_gpus() -> list[str]:
    """The GPUs jobs may use: `CUDA_VISIBLE_DEVICES` when set, else what `nvidia-smi -L` lists, else none."""
    if "CUDA_VISIBLE_DEVICES" in os.environ:
        return [g for g in os.environ["CUDA_VISIBLE_DEVICES"].split(",") if g.strip() and g.strip() != "-1"]
    if shutil.which("nvidia-smi") is None:
        return []
    listing = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, check=False).stdout
    return [str(i) for i, line in enumerate(listing.splitlines()) if line.startswith("GPU ")]


class GpuPool:
    """Hands each starting job the GPU that has the fewest running jobs."""

    def __init__(self, gpus: list[str]) -> None:
        self.load = dict.fromkeys(gpus, 0)
        self.mutex = threading.Lock()

    @contextmanager
    def take(self) -> Iterator[dict[str, str]]:
        """The environment variables that pin one job to a GPU (none without GPUs)."""
        if not self.load:
            yield {}
            return
        with self.mutex:
            gpu = min(self.load, key=self.load.__getitem__)
            self.load[gpu] += 1
        try:
            yield {"CUDA_VISIBLE_DEVICES": gpu}
        finally:
            with self.mutex:
                self.load[gpu] -= 1


def run(
    jobs: list[Job],
    out: str,
    extra: list[str],
    *,
    parallel: int,
    threads: int,
    retries: int,
    gpus: list[str] | None = None,
    report: Callable[[Outcome], None] = print,
) -> list[Outcome]:
    """Run `jobs`, `parallel` at a time; call `report` as each ends; return the outcomes in the order they end."""
    pool = GpuPool(visible_gpus() if gpus is None else gpus)

    def one(job: Job) -> Outcome:
        with pool.take() as gpu_env:
            return run_job(job, out, extra, job_env(threads, **gpu_env), retries)

    outcomes = []
    with ThreadPoolExecutor(max_workers=max(1, parallel)) as executor:
        futures = [executor.submit(one, job) for job in jobs]
        try:
            for future in as_completed(futures):
                outcomes.append(future.result())
                report(outcomes[-1])
        except KeyboardInterrupt:
            for future in futures:
                future.cancel()  # the running jobs got the Ctrl-C too and save a checkpoint
            raise
    return outcomes
