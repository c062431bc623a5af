"""Run a sweep over body x speed x seed: `embody sweep presets/sweeps/paper.yaml --executor local|ray|slurm`.

Each job is an `embody run` in its own process, which holds its run directory's lock, so a finished run is
skipped, an unfinished one resumes from its checkpoint, and two sweeps never train one run at once: rerunning
the sweep picks up where it stopped. `--executor local` (the default) runs `--jobs N` at once here, `ray` runs
each job as a Ray task (extra `ray`), `slurm` submits one array job through submitit (extra `slurm`).
`--status` prints where every job stands, read from the run directories. Pass recipes instead of a sweep file
with --seeds and --grid.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import yaml

from embody.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """FILE..., the plan's flags, the run flags passed through, and each executor's flags."""
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE", help="a sweep YAML, or recipe YAMLs")
    parser.add_argument("--seeds", type=int, nargs="+", help="seeds (overrides the sweep file's)")
    parser.add_argument(
        "--grid", action="append", default=[], metavar="KEY=V1,V2", help="e.g. rewards.forward_velocity.target=1.5,2.5"
    )
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override for every job")
    parser.add_argument("--size", choices=["tiny", "dmc", "paper"])
    parser.add_argument("--steps", type=int)
    parser.add_argument("--device", choices=["auto", "cpu", "cuda"], default="auto")
    parser.add_argument("--out", default="runs")
    parser.add_argument("--dry-run", action="store_true", help="print the jobs and their commands, run nothing")
    parser.add_argument("--status", action="store_true", help="print where every job stands, run nothing")
    parser.add_argument("--executor", choices=["local", "ray", "slurm"], default="local")
    parser.add_argument("--retries", type=int, default=1, help="reruns of a failed job (default 1)")
    parser.add_argument("--jobs", type=int, default=1, help="jobs at once (local; SLURM array parallelism)")
    parser.add_argument("--threads-per-job", type=int, help="CPU threads of each job (default 1; ray: --cpus-per-job)")
    parser.add_argument(
        "--cpus-per-job", type=float, help="ray: CPUs per task (default: --threads-per-job); slurm: --cpus-per-task"
    )
    parser.add_argument(
        "--gpus-per-job", type=float, help="ray: GPUs per task (0.5 packs two runs on a GPU); slurm: --gpus-per-node"
    )
    parser.add_argument("--address", help="ray: the cluster to join (default: a Ray started here)")
    parser.add_argument("--partition", help="slurm: partition (else the sweep file's slurm: section)")
    parser.add_argument("--time", type=int, metavar="MIN", help="slurm: wall-clock limit of each job in minutes")
    parser.add_argument("--slurm-folder", type=Path, help="slurm: submitit's logs (default: OUT/.submitit)")
    parser.add_argument(
        "--slurm-cluster",
        choices=["slurm", "local"],
        default="slurm",
        help="slurm: 'local' runs the array here through submitit's local executor (testing)",
    )
    parser.add_argument("--wait", action="store_true", help="slurm: wait for the array to end")


def _grid(items: list[str]) -> dict[str, list]:
    grid = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not values:
            raise UserError(f"--grid {item!r}: expected KEY=V1,V2")
        grid[key] = [yaml.safe_load(v) for v in values.split(",")]
    return grid


def _plan(args: argparse.Namespace) -> tuple[list, object]:
    from embody.sweep import SlurmSection, plan, read_sweep

    recipes, seeds, grid, common, slurm = [], args.seeds, _grid(args.grid), list(args.set), SlurmSection()
    for path in args.files:
        if not path.is_file():
            raise UserError(f"{path}: file not found")
        if "recipes" in (yaml.safe_load(path.read_text()) or {}):
            sweep = read_sweep(path)
            recipes += [Path(r) for r in sweep.recipes]
            seeds = seeds or sweep.seeds
            grid = {**sweep.grid, **grid}
            common = [*sweep.set, *common]
            slurm = sweep.slurm
        else:
            recipes.append(path.resolve())
    return plan(recipes, seeds or [0], grid, common), slurm


def _report(total: int) -> object:
    count = [0]

    def report(outcome) -> None:
        count[0] += 1
        tries = f"{outcome.attempts} attempt{'s' if outcome.attempts > 1 else ''}"
        if outcome.ok:
            how = outcome.message or f"{tries}, {outcome.host}"
            print(f"[{count[0]}/{total}] {outcome.label}: finished ({how})", flush=True)
        elif outcome.in_use:
            print(
                f"[{count[0]}/{total}] {outcome.label}: left to another process: {outcome.message}",
                flush=True,
            )
        else:
            print(
                f"[{count[0]}/{total}] {outcome.label}: FAILED, exit {outcome.returncode} after {tries}: "
                f"{outcome.message} (log: {outcome.log})",
                flush=True,
            )

    return report


def run(args: argparse.Namespace) -> int:
    """Plan the jobs, then print them (--dry-run), their status (--status), or run the unfinished ones."""
    from embody import runlock
    from embody.sweep import planned_steps

    jobs, slurm = _plan(args)
    out = str(Path(args.out).resolve())
    if args.status:
        from embody.sweep.status import job_status, table

        print(
            table(
                [
                    job_status(j, out, None if j.run_dir(out).recipe.exists() else planned_steps(j, args.steps))
                    for j in jobs
                ]
            )
        )
        return 0
    extra = ["--out", out, "--device", args.device, "--no-progress"]
    extra += ["--size", args.size] if args.size else []
    extra += ["--steps", str(args.steps)] if args.steps is not None else []
    todo = []
    for i, job in enumerate(jobs, 1):
        run_dir = job.run_dir(out)
        held = runlock.holder(run_dir.lock)
        if run_dir.is_finished():
            why = "finished, skipped: "
        elif held is not None and held.alive() is not False:
            why = f"running as {held}, skipped: "
        else:
            why = "resume: " if run_dir.is_run() else ""
            todo.append(job)
        print(f"[{i}/{len(jobs)}] {why}embody {' '.join(job.argv(extra))}", flush=True)
    if args.dry_run or not todo:
        return 0
    print(f"{len(todo)} of {len(jobs)} jobs to run on {args.executor}", flush=True)
    try:
        outcomes = _execute(args, todo, out, extra, slurm)
    except KeyboardInterrupt:
        print("\ninterrupted: the running jobs saved a checkpoint; rerun the sweep to resume them", flush=True)
        return 130
    if outcomes is None:
        return 0
    failed = [o.label for o in outcomes if not o.ok and not o.in_use]
    if failed:
        raise UserError(f"{len(failed)} jobs failed ({', '.join(failed)}); rerun the sweep to resume them")
    return 0


def _execute(args: argparse.Namespace, todo: list, out: str, extra: list[str], slurm) -> list | None:
    """Hand the jobs to the chosen executor; the outcomes, or None when SLURM took them and we do not wait."""
    report = _report(len(todo))
    if args.executor == "local":
        from embody.sweep import local

        return local.run(
            todo, out, extra, parallel=args.jobs, threads=args.threads_per_job or 1, retries=args.retries, report=report
        )
    if args.executor == "ray":
        from embody.sweep import ray_tasks

        cpus = args.cpus_per_job or args.threads_per_job or 1
        return ray_tasks.run(
            todo,
            out,
            extra,
            address=args.address,
            cpus=cpus,
            gpus=args.gpus_per_job or 0,
            threads=args.threads_per_job or max(1, int(cpus)),
            retries=args.retries,
            report=report,
        )
    from embody.sweep import slurm as on_slurm

    if args.gpus_per_job is not None and args.gpus_per_job != int(args.gpus_per_job):
        raise UserError(f"--gpus-per-job {args.gpus_per_job}: SLURM gives whole GPUs (use --executor ray to share)")
    section = slurm.model_copy(
        update={
            k: v
            for k, v in {
                "partition": args.partition,
                "time": args.time,
                "gpus_per_job": None if args.gpus_per_job is None else int(args.gpus_per_job),
                "cpus_per_job": None if args.cpus_per_job is None else int(args.cpus_per_job),
            }.items()
            if v is not None
        }
    )
    folder = args.slurm_folder or Path(out) / ".submitit"
    submitted = on_slurm.submit(
        todo,
        out,
        extra,
        section=section,
        parallel=args.jobs,
        retries=args.retries,
        folder=folder,
        cluster=args.slurm_cluster,
    )
    array = str(submitted[0].job_id).split("_")[0] if submitted else "?"
    print(
        f"submitted {len(submitted)} tasks as job {array} (submitit logs: {folder}); "
        f"watch them with: embody sweep {' '.join(map(str, args.files))} --status --out {args.out}",
        flush=True,
    )
    if args.wait or args.slurm_cluster == "local":
        return on_slurm.wait(submitted, todo, out, report)
    return None
