"""Screening: a ground whose push on the whole body is capped, against the contact bars (10 mm, p99 3 mm, 20 ×
body weight).

MuJoCo caps no contact force, and a cap per contact lets several contacts sum past it (docs/physics.md). This
script tries a cap on the sum: the ground is a light plate on a slide joint along its normal, pushed up against
a hard stop by a nearly constant force (a soft spring preloaded from far away). The plate stays put while the
body's contacts push it down with less than the preload, and yields at that force beyond it, whichever of its
geoms touch. The foot's depth is counted below the plate's rest surface (the plate's sink plus the contact's
depth), so a yielding ground is not a hidden penetration. Nothing of this is shipped: the script replaces the
``slope`` terrain in its own process only, with the same recipe fields.

    python benchmarks/capped_ground.py [--cap 18] [--mass 0.005] [--damping 2] [--episodes 3] [PRESET ...]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator
from contextlib import contextmanager

import mujoco
import numpy as np
from contact_survey import ALL_PRESETS, random_substeps, simulation

from embody.registry import Component, registry
from embody.sim.contacts import ground_contacts, normal_forces
from embody.terrains.slope import Slope, SlopeConfig

PRELOAD_FROM = 10.0  # [m]: the preload spring's rest length above the plate (0.1 % less force 10 mm down)
STANDING_WEIGHT = 62.6  # [N]: the bodies' weight (6.3-6.4 kg), for the preload before the model exists


class PlateSlope(Slope):
    """The slope's ground as a plate on a preloaded slide joint (see the module docstring)."""

    cap, mass, damping = 18.0, 0.005, 2.0  # preload [× body weight], plate mass [kg], joint damping [N·s/m]

    def build(self, spec: mujoco.MjSpec) -> None:
        """The plate, its slide joint along the normal, and the ground geom on it."""
        half = -math.radians(self.config.angle) / 2
        plate = spec.worldbody.add_body(
            name="ground_plate", quat=[math.cos(half), 0, math.sin(half), 0], mass=self.mass,
            inertia=[1e-4, 1e-4, 1e-4],
        )  # fmt: skip
        preload = self.cap * STANDING_WEIGHT
        plate.add_joint(
            name="ground_sink", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1], range=[-0.2, 0.0],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE, stiffness=preload / PRELOAD_FROM,
            springref=PRELOAD_FROM, damping=self.damping, solref_limit=[-1e5, -2e3],
            solimp_limit=[0.9999, 0.9999, 0.001, 0.5, 2.0],
        )  # fmt: skip
        plate.add_geom(
            name="ground", type=mujoco.mjtGeom.mjGEOM_BOX, size=[300, 2, 0.05], pos=[0, 0, -0.05],
            friction=[self.config.friction, 0.005, 0.0001], contype=1, conaffinity=1, material="grid",
            density=0,
        )  # fmt: skip

    def after_compile(self, spec: mujoco.MjSpec, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """The slope's absolute contact law, with the plate's inverse weight added to each contact's."""
        plate_w = float(model.body_invweight0[model.body("ground_plate").id, 0])
        saved = model.body_invweight0.copy()
        model.body_invweight0[:, 0] += plate_w
        try:
            super().after_compile(spec, model, data)
        finally:
            model.body_invweight0[:] = saved


@contextmanager
def plate_ground(cap: float, mass: float, damping: float) -> Iterator[None]:
    """Within the block, recipes in this process build the plate instead of the slope's fixed ground."""
    slope = registry().get("terrain", "slope")
    PlateSlope.cap, PlateSlope.mass, PlateSlope.damping = cap, mass, damping
    registry().add(Component("terrain", "slope", SlopeConfig, PlateSlope, slope.dist, slope.version))
    try:
        yield
    finally:
        registry().add(slope)


def survey(name: str, episodes: int) -> str:
    """One preset's row: foot depth below the rest surface max / p99 [mm], plate sink max [mm], summed peak."""
    sim = simulation(name)
    m, d, c = sim.model, sim.data, sim.composed
    ground, sink_adr = m.geom("ground").id, m.jnt_qposadr[m.joint("ground_sink").id]
    feet = [m.geom(g).id for side in c.parts.feet.values() for g in side]
    weight = float(m.body_subtreemass[0] - m.body_mass[m.body("ground_plate").id]) * -float(m.opt.gravity[2])
    depth, sink_max, peak, warnings = [], 0.0, 0.0, 0
    for episode_end in random_substeps(sim, episodes, 500):
        if episode_end:
            warnings += sum(int(w.number) for w in d.warning)
        sink = -float(d.qpos[sink_adr])
        sink_max = max(sink_max, sink)
        contacts, other = ground_contacts(d, ground)
        if not len(contacts):
            continue
        foot = np.isin(other, feet)
        if foot.any():
            depth.append(sink - float(d.contact.dist[contacts[foot]].min()))
        peak = max(peak, float(normal_forces(m, d, contacts).sum()))
    mm = np.asarray(depth) * 1000
    finite = bool(np.isfinite(d.qpos).all())
    return (f"| {name} | {mm.max():.1f} / {np.percentile(mm, 99):.2f} | {sink_max * 1000:.1f} | "
            f"{peak / weight:.0f} | {warnings}, {'finite' if finite else 'NaN'} |")  # fmt: skip


def main() -> None:
    """Print the table, with the plate in place of the slope's ground."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("presets", nargs="*", default=ALL_PRESETS)
    p.add_argument("--cap", type=float, default=PlateSlope.cap, help="preload [× body weight]")
    p.add_argument("--mass", type=float, default=PlateSlope.mass, help="plate mass [kg]")
    p.add_argument("--damping", type=float, default=PlateSlope.damping, help="plate damping [N·s/m]")
    p.add_argument("--episodes", type=int, default=3)
    a = p.parse_args()
    print(f"Plate preloaded with {a.cap:g} × body weight, {a.mass:g} kg, {a.damping:g} N·s/m; "
          f"{a.episodes} seeds × 500 random actions")  # fmt: skip
    print("| preset | foot depth below the rest surface, max / p99 (mm) | plate sink max (mm) | "
          "peak ground force, summed (× body weight) | warnings |")  # fmt: skip
    print("|---|---|---|---|---|")
    with plate_ground(a.cap, a.mass, a.damping):
        for name in a.presets:
            print(survey(name, a.episodes), flush=True)


if __name__ == "__main__":
    main()
