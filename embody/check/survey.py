"""Random-action episodes measured at every physics substep: what the ground saw.

Each episode resets as training does (the standing keyframe plus the recipe's reset noise), then holds one random
action per control step. Nothing renders: the survey runs the recipe with state observations.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import mujoco
import numpy as np

from embody.sim.contacts import body_weight, ground_contacts
from embody.sim.simulation import Simulation

UPRIGHT_HEIGHT = 0.5  # [m] of pelvis above the ground under it: above it, only feet may touch


@dataclass
class Survey:
    """What the ground saw over all episodes of one recipe."""

    weight: float  # body weight [N]
    foot_penetration: list[float] = field(default_factory=list)  # deepest foot contact per substep in contact [m]
    peak_force: float = 0.0  # largest summed vertical force of the ground on the body in one substep [N]
    upright_non_foot: list[str] = field(default_factory=list)  # other geoms touching while upright
    warnings: int = 0
    nan_step: int | None = None  # the first control step whose qpos was not finite, counted over all episodes


def random_substeps(sim: Simulation, episodes: int, steps: int) -> Iterator[tuple[int, bool]]:
    """Seeds 0..episodes-1 with the reset noise, each `steps` random actions (the same sequence for every caller).

    Yields (control step counted over all episodes, whether it was an episode's last substep) after every substep.
    """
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
                yield seed * steps + step, step == steps - 1 and sub == sim.substeps - 1


def survey(sim: Simulation, episodes: int = 10, steps: int = 500) -> Survey:
    """Seeds 0..episodes-1, each `steps` random actions."""
    m, d, c = sim.model, sim.data, sim.composed
    ground = m.geom(c.terrain.ground).id
    is_foot = np.zeros(m.ngeom, dtype=bool)  # a lookup per substep, cheaper than np.isin
    is_foot[[m.geom(g).id for side in c.parts.feet.values() for g in side]] = True
    root = m.body(c.parts.root).id
    x = m.jnt_qposadr[m.joint(c.parts.root_x).id]
    force_z = c.ground_force[c.parts.root][0] + 2  # the contact sensor's force on the ground; the body's is -z
    out = Survey(weight=body_weight(m))
    last = -1
    for step, episode_end in random_substeps(sim, episodes, steps):
        if step != last:  # once a control step: NaN spreads, so the first step with one is found all the same
            last = step
            if not np.isfinite(d.qpos).all():
                out.nan_step = step
                return out
        if episode_end:  # before the next reset clears them
            out.warnings += sum(int(w.number) for w in d.warning)
        if d.ncon == 0:
            continue
        contacts, other = ground_contacts(d, ground)
        if not len(contacts):
            continue
        foot = is_foot[other]
        if foot.any():
            out.foot_penetration.append(float(-d.contact.dist[contacts[foot]].min()))
        out.peak_force = max(out.peak_force, -float(d.sensordata[force_z]))
        if not foot.all() and d.xpos[root, 2] - c.terrain.height(float(d.qpos[x])) > UPRIGHT_HEIGHT:
            out.upright_non_foot += [m.geom(g).name for g in other[~foot]]
    return out
