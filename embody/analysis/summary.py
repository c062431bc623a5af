"""One episode's summary numbers: the row that metrics.csv and eval/summary.csv hold for it."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from embody.analysis.energy import damping_share, energy_from_work
from embody.analysis.slopes import distance


def episode_summary(episode: Mapping[str, np.ndarray]) -> dict[str, float | str]:
    """distance (m), energy_kj (Σ|P|dt), positive_work_kj and return of an episode in the run-dir format.

    An env without embody's diagnostics (a plain Gymnasium task) gets '' in those columns."""
    out: dict[str, float | str] = {"distance": "", "energy_kj": "", "positive_work_kj": ""}
    if "root" in episode and len(episode["root"]):
        out["distance"] = distance(episode["root"])
    if "work_abs" in episode:
        energy = energy_from_work(episode["work_abs"], episode["work_pos"])
        out.update(energy_kj=energy.abs_kj, positive_work_kj=energy.positive_kj)
    out["return"] = float(np.sum(episode["reward"]))
    if "damping_work" in episode:  # episodes recorded before the damper diagnostic have none
        damped = damping_share(episode["work_abs"], episode["damping_work"])
        out.update(damped_joint_kj=damped.joint_kj, damped_wire_kj=damped.wire_kj)
    return out
