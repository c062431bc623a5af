"""Random-action episodes measured at every physics substep: the ground contacts that the physics tests check.

Each episode resets like training does (the standing keyframe plus the recipe's reset noise), then holds one
random action per control step. Nothing renders: the survey builds the simulation with state observations.
The table of docs/physics.md: python benchmarks/contact_survey.py [PRESET [a.b=value ...]]
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
from pydantic import BaseModel

from embody.recipe import load
from embody.sim.contacts import body_weight, ground_contacts, normal_forces
from embody.sim.simulation import Simulation

PRESETS = Path(__file__).resolve().parents[1] / "presets"
PAPER_PRESETS = ["passive_walk", "passive_run", "torque_walk", "torque_run"]
ALL_PRESETS = [
    *PAPER_PRESETS,
    "ablations/backdrivable_no_springs",
    "ablations/passive_no_joint_springs",
    "ablations/springs_servo_hip",
]


@dataclass
class Survey:
    """What the ground saw over all episodes of one preset."""

    weight: float  # body weight [N]
    foot_penetration: list[float] = field(
        default_factory=list
    )  # deepest foot contact per substep in contact [m]
    peak_force: float = 0.0  # largest total normal force of the ground on the body in one substep [N]
    peak_contact: float = 0.0  # largest normal force of any one ground contact [N]
    upright_non_foot: list[str] = field(
        default_factory=list
    )  # geoms other than feet touching, pelvis > 0.5 m
    warnings: int = 0
    finite: bool = True


def state_recipe(name: str, sets: tuple[str, ...] | list[str] = ()) -> BaseModel:
    """The preset with state observations (the same physics, nothing rendered) and `a.b=value` overrides."""
    return load(PRESETS / f"{name}.yaml", ["observation.type=state", *sets])


def simulation(name: str, sets: tuple[str, ...] | list[str] = ()) -> Simulation:
    """The preset's simulation with state observations."""
    return Simulation(state_recipe(name, sets))


def random_substeps(sim: Simulation, episodes: int, steps: int) -> Iterator[bool]:
    """Seeds 0..episodes-1 with the reset noise, each `steps` random actions (the same sequence for every caller):
    yields after every physics substep, True after an episode's last one."""
    d, c = sim.data, sim.composed
    for seed in range(episodes):
        sim.seed(seed)
        sim.reset()
        rng = np.random.default_rng(1000 + seed)
        for step in range(steps):
            d.ctrl[:] = c.actions.control(int(rng.integers(len(c.actions))))
            for sub in range(sim.substeps):
                c.before_substep(d)
                mujoco.mj_step(sim.model, d)
                yield step == steps - 1 and sub == sim.substeps - 1


@cache
def survey(name: str, episodes: int = 10, steps: int = 500, sets: tuple[str, ...] = ()) -> Survey:
    """Seeds 0..episodes-1, each `steps` random actions, on the preset with `sets` overrides; cached, so several
    tests share one run."""
    sim = simulation(name, sets)
    m, d, c = sim.model, sim.data, sim.composed
    ground = m.geom("ground").id
    is_foot = np.zeros(m.ngeom, dtype=bool)  # a lookup per substep, cheaper than np.isin
    is_foot[[m.geom(g).id for side in c.parts.feet.values() for g in side]] = True
    pelvis = m.body("pelvis").id
    out = Survey(weight=body_weight(m))
    for episode_end in random_substeps(sim, episodes, steps):
        if not np.isfinite(d.qpos).all():
            out.finite = False
            return out
        if episode_end:  # before the next reset clears them
            out.warnings += sum(int(w.number) for w in d.warning)
        contacts, other = ground_contacts(d, ground)
        if not len(contacts):
            continue
        foot = is_foot[other]
        if foot.any():
            out.foot_penetration.append(float(-d.contact.dist[contacts[foot]].min()))
        forces = normal_forces(m, d, contacts)
        out.peak_force = max(out.peak_force, float(forces.sum()))  # all of the ground's push at once
        out.peak_contact = max(out.peak_contact, float(forces.max()))
        if d.xpos[pelvis, 2] > 0.5:
            out.upright_non_foot += [m.geom(g).name for g in other[~foot]]
    return out


def main(argv: list[str]) -> None:
    """Print the table for every preset, or for one preset with overrides."""
    names, overrides = (argv[:1], tuple(argv[1:])) if argv else (ALL_PRESETS, ())
    print("| preset | foot penetration max / p99 (mm) | peak ground force, summed / one contact (× body weight) |")
    print("|---|---|---|")
    for preset_name in names:
        s = survey(preset_name, sets=overrides)
        pen = np.asarray(s.foot_penetration) * 1000
        flag = "" if s.finite and s.warnings == 0 else f" ({s.warnings} warnings, finite {s.finite})"
        print(
            f"| {preset_name} | {pen.max():.1f} / {np.percentile(pen, 99):.2f} | "
            f"{s.peak_force / s.weight:.0f} / {s.peak_contact / s.weight:.0f}{flag} |"
        )


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
