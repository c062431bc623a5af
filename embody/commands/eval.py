"""Evaluate a trained run's final policy on slopes: `embody eval RUN_DIR --slopes -5 -3 0 3`.

Writes RUN_DIR/eval/ with per-slope trajectories, summary.csv (distance, energy in kJ as Σ|P|·dt and as
positive work, return), snapshot frames, the world model's open-loop predictions, and mp4s with --video.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.errors import UserError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """RUN_DIR, --slopes, --episodes, --video, --device, --seed."""
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR")
    parser.add_argument("--slopes", type=float, nargs="+", default=[-5.0, -3.0, 0.0, 3.0], help="[deg]")
    parser.add_argument("--episodes", type=int, default=1, help="episodes per slope")
    parser.add_argument("--video", action="store_true", help="also write an mp4 per slope")
    parser.add_argument("--device", choices=["cpu", "cuda"], default="cpu")
    parser.add_argument("--seed", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    """Check the run dir, then evaluate."""
    from embody.evaluate import evaluate
    from embody.rundir import RunDir

    run_dir = RunDir(args.run_dir)
    if not run_dir.is_run() or not (run_dir.checkpoints / "latest").is_file():
        raise UserError(f"{args.run_dir}: not a run directory with a checkpoint "
                        f"(expected {run_dir.recipe.name} and {run_dir.checkpoints.name}/)")  # fmt: skip
    if args.episodes < 1:
        raise UserError(f"--episodes must be at least 1, got {args.episodes}")
    out = evaluate(args.run_dir, args.slopes, args.episodes, args.video, args.device, args.seed)
    for line in (out / "summary.csv").read_text().splitlines():
        print(line)
    print(f"wrote {out}")
    return 0
