"""Human reference gait curves: the packaged Fukuchi et al. tables and user CSVs of the same format.

Format: a `#` comment block (provenance), then a header `cycle_pct,<joint>_mean,<joint>_std,...` and 101 rows,
degrees, hip flexion +, knee flexion +, ankle dorsiflexion +. Joints without a reference are reported as missing;
no curve is ever synthesised.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

HUMAN_JOINTS = ("hip", "knee", "ankle")

# The packaged tables by gait; their citations travel with them (CC BY 4.0), see embody/data/PROVENANCE.md.
BUILTIN_FILES = {
    "walking": "human_walking_ankle_fukuchi2018.csv",
    "running": "human_running_fukuchi2017.csv",
}
SHORT_CITATIONS = {"walking": "Fukuchi et al. 2018", "running": "Fukuchi et al. 2017"}
CITATIONS = {
    "walking": "Fukuchi CA, Fukuchi RK, Duarte M. A public dataset of overground and treadmill walking kinematics "
    "and kinetics in healthy individuals. PeerJ 2018;6:e4640. doi:10.7717/peerj.4640 (CC BY 4.0)",
    "running": "Fukuchi RK, Fukuchi CA, Duarte M. A public dataset of running biomechanics and the effects of "
    "running speed on lower extremity kinematics and kinetics. PeerJ 2017;5:e3298. doi:10.7717/peerj.3298 "
    "(CC BY 4.0)",
}


@dataclass
class HumanReference:
    """Mean and sd curves (degrees, 101 points) per joint, with where each joint's curve came from."""

    curves: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    sources: dict[str, str] = field(default_factory=dict)

    def missing(self) -> list[str]:
        """Joints among hip, knee and ankle that have no reference curve."""
        return [j for j in HUMAN_JOINTS if j not in self.curves]

    def merged_with(self, other: HumanReference) -> HumanReference:
        """A copy in which `other`'s joints replace this reference's joints of the same name."""
        return HumanReference({**self.curves, **other.curves}, {**self.sources, **other.sources})


def parse_reference(text: str, source: str) -> HumanReference:
    """Parse a reference table; raises ValueError naming `source` for a malformed table."""
    rows = list(csv.DictReader(io.StringIO("\n".join(ln for ln in text.splitlines() if not ln.startswith("#")))))
    if not rows or "cycle_pct" not in rows[0]:
        raise ValueError(f"{source}: expected a 'cycle_pct' column after the '#' comment block")
    pct = np.array([float(r["cycle_pct"]) for r in rows])
    grid = np.linspace(0.0, 100.0, 101)
    ref = HumanReference()
    for column in rows[0]:
        if not column.endswith("_mean"):
            continue
        joint = column.removesuffix("_mean")
        if f"{joint}_std" not in rows[0]:
            raise ValueError(f"{source}: column {column} has no matching {joint}_std")
        mean = np.array([float(r[column]) for r in rows])
        sd = np.array([float(r[f"{joint}_std"]) for r in rows])
        # Resample so that a table with other cycle points still lines up with the model's 101 points.
        ref.curves[joint] = (np.interp(grid, pct, mean), np.interp(grid, pct, sd))
        ref.sources[joint] = source
    if not ref.curves:
        raise ValueError(f"{source}: no '<joint>_mean' / '<joint>_std' columns")
    return ref


def load_reference(path: str | Path) -> HumanReference:
    """Load a user's reference CSV."""
    path = Path(path)
    return parse_reference(path.read_text(encoding="utf-8"), str(path))


def builtin_reference(gait: str) -> HumanReference:
    """The packaged reference for 'walking' (ankle only) or 'running' (hip, knee, ankle); empty for others."""
    name = BUILTIN_FILES.get(gait)
    if name is None:
        return HumanReference()
    text = resources.files("embody").joinpath("data", name).read_text(encoding="utf-8")
    return parse_reference(text, f"{name} ({SHORT_CITATIONS[gait]})")


def gait_of_speed(speed: float) -> str:
    """'walking' below 2 m/s target speed, else 'running' (the paper's 1.5 and 2.5 m/s)."""
    return "walking" if speed < 2.0 else "running"
