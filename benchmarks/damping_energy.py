"""How much of each model's actuator work its dampers absorb, and how the servo damping moves the energy ratio.

Random-action episodes (the same action sequence for every model) of 25 s: Σ|P|·dt over every actuator, and
the energy dissipated in joint and wire dampers. The torque model is run with several servo dampings.

    python benchmarks/damping_energy.py [--episodes 3]
"""

from __future__ import annotations

import argparse

import numpy as np
from contact_survey import simulation

from embody.analysis.energy import damping_share


def episodes(preset: str, n: int, sets: tuple[str, ...] = ()) -> tuple[float, float, float]:
    """Mean actuator energy [kJ] and the shares damped in joints and in wires over n random episodes."""
    sim = simulation(preset, sets)
    energy, joint, wire = [], [], []
    for seed in range(n):
        sim.seed(seed)
        sim.reset()
        rng = np.random.default_rng(seed)
        work, damped = [], []
        for _ in range(sim.episode_steps):
            step = sim.step(int(rng.integers(sim.num_actions)))
            work.append(step.diagnostics["work_abs"])
            damped.append(step.diagnostics["damping_work"])
        share = damping_share(np.array(work), np.array(damped))
        energy.append(float(np.sum(work)) / 1000.0)
        joint.append(share.joint_share)
        wire.append(share.wire_share)
    sim.close()
    return float(np.mean(energy)), float(np.mean(joint)), float(np.mean(wire))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3)
    args = parser.parse_args()
    passive = episodes("passive_walk", args.episodes)
    print(
        f"passive_walk: {passive[0]:7.2f} kJ, damped in joints {passive[1]:4.0%}, in wires {passive[2]:4.0%}"
    )
    for damping in (50.0, 100.0, 300.0, 600.0):
        sets = tuple(f"actuators.{joint}.damping={damping}" for joint in ("hip", "knee", "ankle"))
        torque = episodes("torque_walk", args.episodes, sets)
        print(
            f"torque_walk, servo damping {damping:5.0f} N·m·s/rad: {torque[0]:7.2f} kJ, damped in joints "
            f"{torque[1]:4.0%}; passive/torque ratio {passive[0] / torque[0]:.3f} (paper 17.0/63.6 = 0.267)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
