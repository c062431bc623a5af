"""How the feet meet the ground, physics substep by substep (the eval files only sample the end of a step).

RUN_DIR ...: the run's final policy for one greedy episode on level ground. Per foot: the share of substeps in
which the ground pushes it with more than 5 % of body weight, the share of control steps in which it has such a
contact, and its lift-offs per control step in those; then the share of control steps with neither foot
pushed, and a strip of 100 control steps (# = some contact in that step).

--drop PRESET,...: the standing robot, actuators off, dropped from 3 cm (0.77 m/s at touchdown), for each
--law k,c (ground stiffness N/m, damping N·s/m): the pelvis's speed at touchdown and its largest upward speed
in the next 100 ms, their ratio (a restitution), lift-offs of the whole robot within 0.4 s, and the peak
ground force in body weights.

    python benchmarks/foot_contacts.py runs/walk_from_state/torque_walk_state/seed0 [RUN_DIR ...]
    python benchmarks/foot_contacts.py --drop passive_walk,torque_walk [--law 1e6,800 --law 1e6,2000]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np
import torch
from contact_survey import simulation

from embody.sim.contacts import body_weight, ground_contacts, normal_forces
from embody.terrains.slope import DAMPING, STIFFNESS

SHARE = 0.05  # of body weight: a contact that carries load, not a geom grazing the surface
DROP = 0.03  # [m]


def foot_table(model: mujoco.MjModel, feet: dict[str, tuple[str, ...]]) -> np.ndarray:
    """(sides, ngeom): True where the geom belongs to that side's foot."""
    table = np.zeros((len(feet), model.ngeom), dtype=bool)
    for k, geoms in enumerate(feet.values()):
        for g in geoms:
            table[k, model.geom(g).id] = True
    return table


def ground_push(model: mujoco.MjModel, data: mujoco.MjData, ground: int, owners: np.ndarray) -> np.ndarray:
    """The ground's normal force on each row of ``owners`` (a geom mask per row) [N]."""
    contacts, others = ground_contacts(data, ground)
    return owners[:, others].astype(float) @ normal_forces(model, data, contacts)


def learned_gait(run_dir: Path) -> None:
    """One greedy level-ground episode of the run's final policy, its foot contacts at every substep."""
    from embody.envs.keys import observation_key
    from embody.envs.torchrl import make_env
    from embody.evaluate import load_agent
    from embody.rundir import open_run
    from embody.training.episode import run_episode

    run = open_run(run_dir)
    torch.manual_seed(0)
    env = make_env(run.recipe, ["terrain.angle=0"], seed=0)
    agent = load_agent(run, env)
    sim = env.sim
    m, comp = sim.model, sim.composed
    ground, feet = m.geom("ground").id, foot_table(m, comp.parts.feet)
    weight = body_weight(m)
    pushed: list[np.ndarray] = []
    before = comp.before_substep

    # before_substep is the simulation's only per-substep hook; it sees the previous substep's contacts
    def record(data: mujoco.MjData) -> None:
        pushed.append(ground_push(m, data, ground, feet) > SHARE * weight)
        before(data)

    comp.before_substep = record
    run_episode(env, agent, observation_key(env.observation_spec), explore=False)
    steps = len(pushed) // sim.substeps
    on = np.array(pushed[: steps * sim.substeps]).reshape(steps, sim.substeps, -1)
    touched = on.any(1)  # (steps, sides)
    lift_offs = (np.diff(on.astype(int), axis=1) == -1).sum(1)
    print(f"{run_dir}: {steps} control steps, {sim.substeps} substeps each")
    for k, side in enumerate(comp.parts.feet):
        print(f"  {side}: pushed in {100 * on[..., k].mean():.0f} % of substeps and {100 * touched[:, k].mean():.0f} % "
              f"of control steps, {lift_offs[touched[:, k], k].mean() if touched[:, k].any() else 0:.1f} "
              f"lift-offs per such step")  # fmt: skip
    print(f"  neither foot pushed: {100 * (~touched.any(1)).mean():.0f} % of control steps")
    for k, side in enumerate(comp.parts.feet):
        print(f"  {side:>5} " + "".join("#" if x else "." for x in touched[100:200, k]))


def drop(preset: str, stiffness: float, damping: float) -> str:
    """Drop the standing robot from DROP with its actuators off, on a ground of the given law."""
    laws = [f"terrain.stiffness={stiffness}", f"terrain.damping={damping}"]
    sim = simulation(preset, laws)
    m, d, comp = sim.model, sim.data, sim.composed
    ground = m.geom("ground").id
    everything = np.ones((1, m.ngeom), dtype=bool)
    sim.seed(0)
    sim.reset()
    z = m.joint("pelvis_z")
    d.qvel[:] = 0.0
    d.qpos[m.jnt_qposadr[z.id]] += DROP
    d.ctrl[:] = 0.0
    dt = m.opt.timestep
    force, vz = np.zeros(int(0.4 / dt)), np.zeros(int(0.4 / dt))
    for i in range(len(force)):
        comp.before_substep(d)
        mujoco.mj_step(m, d)
        force[i] = ground_push(m, d, ground, everything)[0]
        vz[i] = d.qvel[m.jnt_dofadr[z.id]]
    weight = body_weight(m)
    on = force > SHARE * weight
    first = int(np.flatnonzero(on)[0])
    v_in, v_out = vz[first - 1], vz[first : first + int(0.1 / dt)].max()
    lifts = int((np.diff(on.astype(int)) == -1).sum())
    return (f"{preset:>36} k {stiffness:.0e} c {damping:6.0f}: touchdown {v_in:+.2f} m/s, rebound {v_out:+.2f} m/s "
            f"(ratio {max(v_out, 0.0) / -v_in:.2f}), lift-offs in 0.4 s {lifts}, peak {force.max() / weight:.0f} × body weight")  # fmt: skip


def main() -> None:
    """Learned gaits of the given runs, or drop tests of the given presets."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="*", type=Path)
    p.add_argument("--drop", default="", help="presets, comma-separated")
    p.add_argument("--law", action="append", default=[], help="k,c; default the shipped ground")
    args = p.parse_args()
    for run in args.runs:
        learned_gait(run)
    laws = [tuple(float(x) for x in law.split(",")) for law in args.law] or [(STIFFNESS, DAMPING)]
    for preset in filter(None, args.drop.split(",")):
        for k, c in laws:
            print(drop(preset, k, c), flush=True)


if __name__ == "__main__":
    main()
