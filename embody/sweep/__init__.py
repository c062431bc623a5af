"""Sweeps: a sweep file (or recipes and flags) in, one run directory per job out, on the compute you have.

`grid` turns a sweep file into jobs (recipe x grid point x seed, each an `embody run` command line). `job` runs
one job as an `embody run` subprocess with its log, attempt records and retries; `local`, `ray_tasks` and
`slurm` are the executors that place those jobs (processes on this machine, Ray tasks, one SLURM array through
submitit). Every executor writes the same `runs/<name>/seed<k>/`, and `status` reads only those directories.
Nothing here imports Ray or submitit until its executor is asked for.
"""

from embody.sweep.grid import Job, SlurmSection, SweepFile, plan, planned_steps, read_sweep

__all__ = ["Job", "SlurmSection", "SweepFile", "plan", "planned_steps", "read_sweep"]
