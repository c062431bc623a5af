"""Where each job of a sweep stands, read from its run directory alone, so it works whatever executor ran it.

A job is finished when its run wrote DONE, running while a live process holds its lock (or one on another host,
which cannot be checked from here), failed when its last attempt exited with an error, and pending otherwise (not
started, or stopped by Ctrl-C and waiting to resume).
"""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass
from pathlib import Path

import yaml

from embody import runlock
from embody.rundir import RunDir
from embody.sweep.grid import Job

STOPPED = {0, 130, -2}  # exit codes of a run that did not fail: done, or stopped by Ctrl-C to resume later


@dataclass(frozen=True)
class JobStatus:
    """One row of the status table."""

    label: str
    state: str
    steps: int
    budget: int | None
    last_return: float | None
    host: str
    log: Path | None


def _last_attempt(run: RunDir) -> dict | None:
    if not run.attempts.exists():
        return None
    lines = [line for line in run.attempts.read_text().splitlines() if line.strip()]
    return json.loads(lines[-1]) if lines else None


def _last_row(run: RunDir) -> dict[str, str] | None:
    if not run.metrics.exists():
        return None
    with run.metrics.open() as f:
        rows = list(csv.DictReader(f))
    return rows[-1] if rows else None


def _budget(run: RunDir, planned: int | None) -> int | None:
    if run.recipe.exists():
        steps = (yaml.safe_load(run.recipe.read_text()) or {}).get("train", {}).get("steps")
        if steps is not None:
            return int(steps)
    return planned


def job_status(job: Job, out: str | Path, planned_budget: int | None = None) -> JobStatus:
    """The status of `job` under `out`; `planned_budget` stands in for the budget of a run not yet started."""
    run = job.run_dir(out)
    row, attempt, held = _last_row(run), _last_attempt(run), runlock.holder(run.lock)
    if run.is_finished():
        state = "finished"
    elif held is not None and held.alive() is not False:
        state = "running"
    elif attempt is not None and attempt["rc"] not in STOPPED:
        state = "failed"
    else:
        state = "pending"
    host = held.host if state == "running" and held else (attempt or {}).get("host", "")
    return JobStatus(
        label=job.label,
        state=state,
        steps=int(row["env_step"]) if row else 0,
        budget=_budget(run, planned_budget),
        last_return=float(row["return"]) if row and row.get("return") not in (None, "") else None,
        host=host or "-",
        log=run.log if run.log.exists() else None,
    )


def _shown(path: Path | None) -> str:
    if path is None:
        return "-"
    relative = os.path.relpath(path)
    return relative if not relative.startswith("..") else str(path)


def table(rows: list[JobStatus]) -> str:
    """The rows as an aligned text table with a header and a count of jobs in each state."""
    header = ("job", "state", "env steps", "last return", "host", "log")
    lines = [
        (
            r.label,
            r.state,
            f"{r.steps:,} / {r.budget:,}" if r.budget else f"{r.steps:,}",
            "-" if r.last_return is None else f"{r.last_return:.2f}",
            r.host,
            _shown(r.log),
        )
        for r in rows
    ]
    widths = [max(len(c) for c in column) for column in zip(header, *lines, strict=True)]
    text = ["  ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)).rstrip() for line in [header, *lines]]
    counts = {s: sum(r.state == s for r in rows) for s in ("finished", "running", "failed", "pending")}
    text.append(", ".join(f"{n} {s}" for s, n in counts.items()) + f" of {len(rows)} jobs")
    return "\n".join(text)
