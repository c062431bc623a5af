"""One job of a sweep, run wherever an executor puts it: `embody run` in a subprocess, logged, retried.

Every executor calls `run_job` (in a thread, a Ray task or a SLURM array task), so every executor writes the
same files: the run's output goes to its run directory's `run.log`, and each attempt adds a line to its
`attempts.jsonl` (host, PID, the launching process, start and end times, exit code). `embody run` itself holds the
run's lock.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from embody.rundir import RunDir
from embody.runlock import IN_USE
from embody.sweep.grid import Job

# Exit codes that a retry cannot change: 2 is a user error (a bad recipe, or a run dir in use), 130 Ctrl-C.
FINAL = {0, 2, 130}
PASSED_ON = ("PYTHONPATH", "MUJOCO_GL")  # what a job's process needs from the sweep's environment


@dataclass(frozen=True)
class Outcome:
    """How a job ended: the last exit code, how many attempts it took, and the last line of its log."""

    label: str
    returncode: int
    attempts: int
    host: str
    log: Path
    message: str = ""

    @property
    def ok(self) -> bool:
        """Whether the run finished."""
        return self.returncode == 0

    @property
    def in_use(self) -> bool:
        """Whether `embody run` found another process training this run (another sweep has the job)."""
        return self.returncode == 2 and IN_USE in self.message


def job_env(threads: int, **extra: str) -> dict[str, str]:
    """The environment a job adds to its worker's: CPU threads, what `embody` needs from here, and `extra`."""
    env = {k: os.environ[k] for k in PASSED_ON if k in os.environ}
    env.update(OMP_NUM_THREADS=str(threads), MKL_NUM_THREADS=str(threads))
    return {**env, **extra}


def command(job: Job, extra: list[str]) -> list[str]:
    """The process a job runs: this Python's `embody run` with the job's arguments."""
    return [sys.executable, "-m", "embody", *job.argv(extra)]


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def _last_line(path: Path) -> str:
    lines = [line for line in path.read_text(errors="replace").splitlines() if line.strip()]
    return lines[-1].strip() if lines else ""


def run_job(job: Job, out: str, extra: list[str], env: dict[str, str], retries: int) -> Outcome:
    """Run `embody run` for `job` until it exits 0, a final code, or `retries` more attempts have failed."""
    run: RunDir = job.run_dir(out)
    run.path.mkdir(parents=True, exist_ok=True)
    argv, host = command(job, extra), socket.gethostname()
    rc, attempt = -1, 0
    for attempt in range(1, retries + 2):
        start = time.time()
        with run.log.open("a") as log:
            log.write(f"== attempt {attempt} on {host} at {time.strftime('%Y-%m-%d %H:%M:%S')}: {' '.join(argv)}\n")
            log.flush()
            proc = subprocess.Popen(
                argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env={**os.environ, **env}
            )
            rc = proc.wait()
        record = {
            "attempt": attempt,
            "host": host,
            "pid": proc.pid,
            "launcher": os.getpid(),
            "start": start,
            "end": time.time(),
            "rc": rc,
        }
        with run.attempts.open("a") as f:
            f.write(json.dumps(record) + "\n")
        if rc in FINAL:
            break
    message = "" if rc == 0 else f"killed by {_signal_name(-rc)}" if rc < 0 else _last_line(run.log)
    if rc == 2 and run.is_finished() and IN_USE not in message:
        rc, message = 0, "finished by another process"  # e.g. a second sweep, between our check and our start
    return Outcome(job.label, rc, attempt, host, run.log, message)
