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
    """Check the run dir and the slopes, then evaluate."""
    import math

    from embody.evaluate import evaluate
    from embody.rundir import open_run
    from embody.training.checkpoint import latest_checkpoint

    run_dir = open_run(args.run_dir)
    if latest_checkpoint(run_dir.checkpoints) is None:
        raise UserError(f"{args.run_dir}: no checkpoint in {run_dir.checkpoints} (has the run started training?)")
    if args.episodes < 1:
        raise UserError(f"--episodes must be at least 1, got {args.episodes}")
    bad = [a for a in args.slopes if not math.isfinite(a)]
    if bad:
        raise UserError(f"--slopes: {bad[0]} is not a finite angle in degrees")
    out = evaluate(args.run_dir, args.slopes, args.episodes, args.video, args.device, args.seed)
    for line in (out / "summary.csv").read_text().splitlines():
        print(line)
    print(f"wrote {out}")
    return 0
