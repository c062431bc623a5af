"""Open-loop gaits: can each body walk with its paper's action set, without any learning?

For each preset, each of the 12 mirrored action pairs (an action and the one with the legs swapped) is
alternated, each held for 0.05-0.5 s (a gait period of 0.1-1 s), for 10 s from the standing pose. Prints the
best pairs by forward distance among those upright (pelvis at or above z0 = 0.7 m) at least 80 % of the time,
with the actuator work and the gait label (embody.check.open_loop does the work).
Exits 1 if one of the paper's four presets has no such gait moving 2 m forward (the ablations are reported only).

    python benchmarks/open_loop_gait.py [PRESET ...] [--top 3]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.check.open_loop import Gait, mirrored_pairs, run_gait
from embody.recipe import load
from embody.sim.simulation import Simulation

PRESETS = Path(__file__).resolve().parents[1] / "presets"
PAPER_PRESETS = ["passive_walk", "passive_run", "torque_walk", "torque_run"]
ALL_PRESETS = [*PAPER_PRESETS, *(f"ablations/{p.stem}" for p in sorted((PRESETS / "ablations").glob("*.yaml")))]
HOLDS = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5]  # seconds each action of the pair is held
UPRIGHT = 0.8


def state_simulation(name: str, reset_noise: float | None = 0.0) -> Simulation:
    """A preset's simulation with state observations (nothing renders) and no fall termination;
    ``reset_noise`` None keeps the preset's."""
    sets = ["control.terminate_on_fall=false"]
    if reset_noise is not None:
        sets.append(f"control.reset_noise={reset_noise}")
    return Simulation(load(PRESETS / f"{name}.yaml", ["observation.type=state", *sets]))


def survey(name: str) -> list[Gait]:
    """Every pair at every hold for one preset, from the standing pose without reset noise."""
    sim = state_simulation(name)
    try:
        return [run_gait(sim, pair, hold) for pair in mirrored_pairs(sim) for hold in HOLDS]
    finally:
        sim.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("presets", nargs="*", default=ALL_PRESETS)
    parser.add_argument("--top", type=int, default=3)
    args = parser.parse_args()
    failed = []
    for name in args.presets:
        gaits = survey(name)
        upright = sorted((g for g in gaits if g.upright >= UPRIGHT), key=lambda g: -g.distance)
        print(f"{name}: {len(gaits)} gaits, {len(upright)} upright >= {UPRIGHT:.0%}")
        # With no upright gait, show the most upright ones instead, so a falling body is visible as such.
        shown = upright[: args.top] or sorted(gaits, key=lambda g: (-g.upright, -g.distance))[: args.top]
        for g in shown:
            print(
                f"  actions {g.pair[0]:2d}/{g.pair[1]:2d} held {g.hold:.2f} s: {g.distance:6.2f} m forward, "
                f"upright {g.upright:4.0%}, energy {g.energy_kj:6.2f} kJ, gait {g.label}"
            )
        # The bar is for the paper's bodies; an ablation that cannot walk open-loop is a finding, not a failure.
        if name in PAPER_PRESETS and (not upright or upright[0].distance < 2.0):
            failed.append(name)
    if failed:
        print("paper presets with no upright gait moving 2 m forward in 10 s:", ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
