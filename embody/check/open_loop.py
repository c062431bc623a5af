"""Open-loop gaits: can a body move with its own action set, without any learning?

Each mirrored action pair (an action and the one with the legs swapped) is alternated, each held for `hold`
seconds, from the standing pose without reset noise. A change to the body, the ground or the actuators that
leaves a body unable to walk shows here before any training.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from embody.analysis.gait import UPRIGHT_Z, gait_metrics
from embody.sim.simulation import Simulation


@dataclass(frozen=True)
class Gait:
    """One open-loop gait and what it did."""

    pair: tuple[int, int]
    hold: float
    distance: float  # forward [m]
    upright: float  # share of control steps with the pelvis at or above UPRIGHT_Z
    energy_kj: float  # Σ|P|·dt over every actuator
    label: str  # embody.analysis.gait's label of the episode


def mirrored_pairs(sim: Simulation) -> list[tuple[int, int]]:
    """Each action with its mirror: every actuator's level i swapped for n-1-i (the legs exchange roles)."""
    table = sim.composed.actions
    index = {choice: k for k, choice in enumerate(table.choices)}
    pairs = set()
    for k, choice in enumerate(table.choices):
        mirror = tuple(len(a.levels) - 1 - i for a, i in zip(table.actuators, choice, strict=True))
        pairs.add(tuple(sorted((k, index[mirror]))))
    return sorted(pairs)


def run_gait(sim: Simulation, pair: tuple[int, int], hold: float, duration: float = 10.0) -> Gait:
    """Alternate the pair from the standing pose for `duration` seconds."""
    sim.seed(0)
    sim.reset()
    steps_per_hold = max(1, round(hold / sim.control_dt))
    n = round(duration / sim.control_dt)
    record: dict[str, list[np.ndarray]] = {"foot_load": [], "flight": [], "grf": [], "root": []}
    energy = 0.0
    for t in range(n):
        step = sim.step(pair[(t // steps_per_hold) % 2])
        for key, values in record.items():
            values.append(step.diagnostics[key])
        energy += float(step.diagnostics["work_abs"].sum())
    arrays = {k: np.stack(v) for k, v in record.items()}
    root = arrays["root"]
    metrics = gait_metrics(arrays["foot_load"], arrays["flight"], arrays["grf"], root, sim.control_dt)
    upright = float((root[:, 1] >= UPRIGHT_Z).mean())
    return Gait(pair, hold, float(root[-1, 0] - root[0, 0]), upright, energy / 1000.0, metrics.label)
