"""How hard does each body land, whatever its gait? The articulated drop (embody.check.articulated_drop): the robot at
its standing pose, every actuator off, dropped flat from a few mm to 3 cm; the peak 10 ms vertical ground force
against the touchdown speed, and the share of the touchdown momentum the ground takes back within those 10 ms.

A share near 1 means the legs do not give within the window, so any gait on the body lands at about
1 + 10.2 BW per m/s of downward speed, and the walking bar's 2.5 BW asks for touchdowns slower than about
0.15 m/s (docs/physics.md).

    python benchmarks/diagnostics/landing_stiffness.py [RECIPE ...] [--set terrain.timeconst=0.01 ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.check.articulated_drop import articulated_drops
from embody.check.diagnostic_sim import diagnostic_simulation

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = [ROOT / "presets" / "state" / "passive_walk.yaml", ROOT / "presets" / "state" / "torque_walk.yaml"]
HEIGHTS = [0.0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.03]  # [m] above the standing pose


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("recipes", nargs="*", type=Path, default=DEFAULT)
    parser.add_argument("--set", action="append", default=[], help="a recipe override, e.g. a softer ground")
    args = parser.parse_args(argv)
    print("| recipe | drop (mm) | touchdown speed (m/s) | peak 10 ms vGRF (BW) | momentum stopped in 10 ms |")
    print("|---|---|---|---|---|")
    for path in args.recipes:
        sim = diagnostic_simulation(path, args.set)
        for row in articulated_drops(sim, HEIGHTS):
            share = f"{row.stopped:.2f}" if row.touchdown_speed else "—"
            print(f"| {path.stem} | {row.height * 1e3:.0f} | {row.touchdown_speed:.2f} | {row.peak_bw:.2f} | {share} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
