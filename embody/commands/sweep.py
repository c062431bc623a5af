"""Run a sweep over body x speed x seed: `embody sweep presets/sweeps/paper.yaml`, one `embody run` per job.

Each job is an `embody run` in its own process, so a finished run is skipped and an unfinished one resumes:
rerunning the sweep picks up where it stopped. Pass recipes instead of a sweep file with --seeds and --grid.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import yaml

from embody.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """FILE..., --seeds, --grid, --set, and the run flags passed through."""
    parser.add_argument("files", nargs="+", type=Path, metavar="FILE", help="a sweep YAML, or recipe YAMLs")
    parser.add_argument("--seeds", type=int, nargs="+", help="seeds (overrides the sweep file's)")
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="e.g. rewards.forward_velocity.target=1.5,2.5",
    )
    parser.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override for every job"
    )
    parser.add_argument("--size", choices=["tiny", "dmc", "paper"])
    parser.add_argument("--steps", type=int)
    parser.add_argument("--device", choices=["auto", "cpu", "cuda"], default="auto")
    parser.add_argument("--out", default="runs")
    parser.add_argument("--dry-run", action="store_true", help="print the jobs without running them")


def _grid(items: list[str]) -> dict[str, list]:
    grid = {}
    for item in items:
        key, sep, values = item.partition("=")
        if not sep or not values:
            raise UserError(f"--grid {item!r}: expected KEY=V1,V2")
        grid[key] = [yaml.safe_load(v) for v in values.split(",")]
    return grid


def run(args: argparse.Namespace) -> int:
    """Plan the jobs, then run them one after another."""
    from embody.sweep import plan, read_sweep

    recipes, seeds, grid, common = [], args.seeds, _grid(args.grid), list(args.set)
    for path in args.files:
        if not path.is_file():
            raise UserError(f"{path}: file not found")
        if "recipes" in (yaml.safe_load(path.read_text()) or {}):
            sweep = read_sweep(path)
            recipes += [Path(r) for r in sweep.recipes]
            seeds = seeds or sweep.seeds
            grid = {**sweep.grid, **grid}
            common = [*sweep.set, *common]
        else:
            recipes.append(path)
    jobs = plan(recipes, seeds or [0], grid, common)
    extra = ["--out", args.out, "--device", args.device, "--no-progress"]
    extra += ["--size", args.size] if args.size else []
    extra += ["--steps", str(args.steps)] if args.steps is not None else []
    failed = []
    for i, job in enumerate(jobs, 1):
        argv = job.argv(extra)
        done = (job.run_dir(args.out) / "DONE").exists()
        print(f"[{i}/{len(jobs)}] {'finished, skipped: ' if done else ''}embody {' '.join(argv)}", flush=True)
        if args.dry_run or done:
            continue
        if subprocess.run([sys.executable, "-m", "embody", *argv]).returncode != 0:
            failed.append(i)
    if failed:
        raise UserError(f"jobs {failed} failed; rerun the sweep to resume them")
    return 0
