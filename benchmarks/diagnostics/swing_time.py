"""How fast can each body fold a joint and bring it back, with its own action table? The hung swing
(embody.check.swing): the pelvis held in the air, the right leg's joint driven out by the row that turns it
soonest and back by the row that returns it soonest; the times against a walking step at 1.5 m/s (0.3–0.4 s
of swing) say whether a gait can clear the ground by bending that joint.

    python benchmarks/diagnostics/swing_time.py [RECIPE ...] [--set actuators.knee.damping=30 ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.check.diagnostic_sim import diagnostic_simulation
from embody.check.swing import hung_swing
from embody.sim.simulation import Simulation

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = [ROOT / "presets" / "state" / "passive_walk.yaml", ROOT / "presets" / "state" / "torque_walk.yaml"]
# The swing's motions: the hip forward, the knee folding, and the ankle's push-off, which must come back before
# the foot swings through. Angles [rad] within the joints' ranges (hip −30° … +50°, ankle −50° … +40°).
JOINTS = {("hip", "flexion"): [0.3, 0.6], ("knee", "flexion"): [0.3, 0.6, 1.0], ("ankle", "plantarflexion"): [0.1, 0.3]}


def _row(sim: Simulation, action: int) -> str:
    """The right leg's levels of an action-table row, e.g. `hip 753, knee -251, ankle 0`."""
    row = sim.composed.actions.rows()[action]
    return ", ".join(f"{a.name} {row[f'{a.name}_r']:g}" for a in sim.composed.actions.actuators)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recipes", nargs="*", type=Path, default=DEFAULT)
    parser.add_argument("--set", action="append", default=[], help="a recipe override, e.g. another damping")
    args = parser.parse_args(argv)
    print("| recipe | joint | angle (rad) | out (s) | out and back (s) | row out (right leg) | row back (right leg) |")
    print("|---|---|---|---|---|---|---|")
    for path in args.recipes:
        sim = diagnostic_simulation(path, args.set)
        for (mount, direction), angles in JOINTS.items():
            for angle in angles:
                swing = hung_swing(sim, mount, direction, angle)
                what = f"| {path.stem} | {mount} {direction} | {angle:.1f} |"
                if swing is None:
                    print(f"{what} not within 2 s | — | — | — |")
                elif swing.back_action is None:
                    print(f"{what} {swing.out_s:.3f} | not back within 2 s | {_row(sim, swing.out_action)} | — |")
                else:
                    out, back = _row(sim, swing.out_action), _row(sim, swing.back_action)
                    print(f"{what} {swing.out_s:.3f} | {swing.total_s:.3f} | {out} | {back} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
