"""How fast a run's learned gait moves each joint, against the speed its actuator allows.

Reads the level-ground evaluation episodes of each run (``embody eval``; joint angles every control step) and
prints per joint and direction (the sign of the actuator's convention) the 95th percentile and the largest
|Δθ / Δt| over all of them, beside a servo joint's viscous speed limit τ / c in that direction (its largest torque
level of that sign over the servo damping: the speed at which the damper alone takes the whole torque). A gait
whose joints sit at that limit is shaped by the damping, not by the task.

    python benchmarks/joint_speeds.py runs/walk_from_state/torque_walk_state/seed0 [RUN_DIR ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from embody.analysis.rundata import load_npz
from embody.components import SIDES
from embody.recipe import load
from embody.rundir import open_run
from embody.sim.compose import build


def speed_limits(recipe: Any) -> dict[str, tuple[float, float]]:
    """Per servo-driven joint, its viscous speed limits (positive, negative direction) τ / c [rad/s]."""
    limits = {}
    for actuator in recipe.actuators.values():
        if actuator.type == "servo" and actuator.damping > 0:
            up = max((lv for lv in actuator.levels if lv > 0), default=0.0)
            down = max((-lv for lv in actuator.levels if lv < 0), default=0.0)
            limits[actuator.mount] = (up / actuator.damping, down / actuator.damping)
    return limits


def _both(rates: np.ndarray) -> str:
    """p95 / max of the positive and of the negative rates."""
    out = []
    for part in (rates[rates > 0], -rates[rates < 0]):
        out.append(f"{np.percentile(part, 95):5.2f} / {part.max():5.2f}" if part.size else "    — /   —  ")
    return "   ".join(out)


def main() -> None:
    """One table per run."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path)
    args = p.parse_args()
    for path in args.runs:
        run = open_run(path)
        recipe = load(run.recipe)
        parts = build(recipe).parts
        joints, directions = parts.joints, parts.mounts.directions
        episodes = [load_npz(f) for f in run.eval_slopes().get(0.0, [])]
        if not episodes:
            raise SystemExit(f"{path}: no level-ground evaluation; run `embody eval {path}` first")
        rate = np.concatenate([np.diff(e["joint_angles"], axis=0) / float(e["dt"]) for e in episodes])
        # in each actuator's own convention: + is the direction its positive levels drive
        flip = {a.mount for a in recipe.actuators.values()
                if getattr(a, "positive", None) and a.positive != directions[a.mount][0]}  # fmt: skip
        rate *= np.array([-1.0 if j in flip else 1.0 for _ in SIDES for j in joints])
        limits = speed_limits(recipe)
        print(f"{path} ({len(episodes)} level-ground episodes), dθ/dt in rad/s, p95 / max in the + and in the − "
              "direction (the servo's limits τ/c)")  # fmt: skip
        for i, (side, joint) in enumerate((s, j) for s in SIDES for j in joints):
            limit = f"  ({limits[joint][0]:.2f}, {limits[joint][1]:.2f})" if joint in limits else ""
            print(f"  {side:>5} {joint:<6} {_both(rate[:, i])}{limit}")


if __name__ == "__main__":
    main()
