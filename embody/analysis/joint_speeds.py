"""How fast a run's learned gait moves each joint, against the speed its actuator allows (`embody analyze
--joint-speeds`).

From the level-ground evaluation episodes (`embody eval`; joint angles every control step): per joint and
direction (the sign of the actuator's own convention), the 95th percentile and the largest |Δθ / Δt|, beside a
servo joint's viscous speed limit τ / c in that direction (its largest torque level of that sign over the servo
damping: the speed at which the damper alone takes the whole torque). A gait whose joints sit at that limit is
shaped by the damping, not by the task.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from embody.analysis.rundata import load_npz
from embody.components import SIDES
from embody.errors import RunError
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


def percentile_and_max(rates: np.ndarray) -> tuple[tuple[float, float] | None, tuple[float, float] | None]:
    """(p95, max) of the positive rates and of the negated negative ones; None where a direction has none."""
    out = []
    for part in (rates[rates > 0], -rates[rates < 0]):
        out.append((float(np.percentile(part, 95)), float(part.max())) if part.size else None)
    return out[0], out[1]


def joint_speed_table(path: Path) -> str:
    """The joint-speed table of one run directory (Markdown), or a RunError naming the missing evaluation."""
    run = open_run(path)
    recipe = load(run.recipe)
    parts = build(recipe).parts
    joints, directions = parts.joints, parts.mounts.directions
    episodes = [load_npz(f) for f in run.eval_slopes().get(0.0, [])]
    if not episodes:
        raise RunError(f"{path}: no level-ground evaluation; run `embody eval {path}` first")
    rate = np.concatenate([np.diff(e["joint_angles"], axis=0) / float(e["dt"]) for e in episodes])
    # in each actuator's own convention: + is the direction its positive levels drive
    flip = {
        a.mount
        for a in recipe.actuators.values()
        if getattr(a, "positive", None) and a.positive != directions[a.mount][0]
    }
    rate *= np.array([-1.0 if j in flip else 1.0 for _ in SIDES for j in joints])
    limits = speed_limits(recipe)

    def cell(pm: tuple[float, float] | None) -> str:
        return f"{pm[0]:.2f} / {pm[1]:.2f}" if pm else "—"

    lines = [
        f"{path}: {len(episodes)} level-ground episodes, dθ/dt in rad/s (p95 / max)",
        "",
        "| side | joint | + direction | − direction | servo limit τ/c (+, −) |",
        "|---|---|---|---|---|",
    ]
    for i, (side, joint) in enumerate((s, j) for s in SIDES for j in joints):
        up, down = percentile_and_max(rate[:, i])
        limit = f"{limits[joint][0]:.2f}, {limits[joint][1]:.2f}" if joint in limits else "—"
        lines.append(f"| {side} | {joint} | {cell(up)} | {cell(down)} | {limit} |")
    return "\n".join(lines)
