"""Closed-loop walking without learning: can a one-line feedback rule walk each body with its paper's actions?

For each mirrored action pair (a, b) the rule plays a until the right hip leads the left by more than θ degrees,
then b until the left leads by θ, and so on: the swing-leg switch of classic limit-cycle walkers. Each pair and
threshold runs full 25 s episodes from the standing pose with the training's reset noise, over several seeds,
and scores them with the paper's reward. Prints the best rules: they show what return a body can reach by
feedback alone, the yardstick for a learned policy (benchmarks/walk_from_state.py).

    python benchmarks/hip_switch_gait.py [PRESET ...] [--seeds 4] [--top 3]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np
from open_loop_gait import PAPER, Z0, mirrored_pairs, state_simulation

from embody.components import SIDES
from embody.sim.simulation import Simulation

THRESHOLDS = [30.0, 40.0, 50.0, 60.0, 70.0]  # hip lead that triggers the switch [deg]


@dataclass(frozen=True)
class Rule:
    """One switching rule and what it did, as means over the seeds."""

    pair: tuple[int, int]
    threshold: float
    ret: float  # the paper's reward summed over the episode
    distance: float  # forward [m]
    upright: float  # fraction of control steps with the pelvis at or above Z0


def episode(
    sim: Simulation, pair: tuple[int, int], threshold: float, seed: int
) -> tuple[float, float, float]:
    """One episode of the rule: (return, distance, upright fraction)."""
    hip = list(sim.parts.angles).index("hip")
    # The angles diagnostic lists each side's angles in SIDES order; level i drives the right leg.
    right, left = (SIDES.index(side) * len(sim.parts.angles) + hip for side in ("r", "l"))
    sim.seed(seed)
    sim.reset()
    x0 = float(sim.data.qpos[sim._x])
    lead, action, ret, upright = 0.0, pair[0], 0.0, 0
    n = sim.recipe.control.episode_steps
    for _ in range(n):
        if action == pair[0] and lead > threshold:
            action = pair[1]
        elif action == pair[1] and -lead > threshold:
            action = pair[0]
        step = sim.step(action)
        angles = np.rad2deg(step.diagnostics["angles"])
        lead = float(angles[right] - angles[left])
        ret += step.reward
        upright += step.diagnostics["root"][1] >= Z0
    return ret, float(sim.data.qpos[sim._x]) - x0, upright / n


def survey(name: str, seeds: int) -> list[Rule]:
    sim = state_simulation(name, reset_noise=None)  # the training's reset noise
    rules = []
    try:
        for pair in mirrored_pairs(sim):
            for threshold in THRESHOLDS:
                runs = np.array([episode(sim, pair, threshold, s) for s in range(seeds)])
                rules.append(Rule(pair, threshold, *runs.mean(0)))
    finally:
        sim.close()
    return rules


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("presets", nargs="*", default=PAPER)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--top", type=int, default=3)
    args = parser.parse_args()
    for name in args.presets:
        rules = sorted(survey(name, args.seeds), key=lambda r: -r.ret)
        print(f"{name}: best switching rules over {args.seeds} seeds with reset noise (25 s episodes)")
        for r in rules[: args.top]:
            print(
                f"  actions {r.pair[0]:2d}/{r.pair[1]:2d}, switch at a {r.threshold:.0f} deg hip lead: "
                f"return {r.ret:7.1f}, {r.distance:6.1f} m forward, upright {r.upright:4.0%}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
