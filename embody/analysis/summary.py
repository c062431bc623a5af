"""One episode's summary numbers: the row that metrics.csv and eval/summary.csv hold for it."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from embody.analysis.energy import damping_share, energy_from_work
from embody.analysis.slopes import distance


def episode_summary(episode: Mapping[str, np.ndarray]) -> dict[str, float]:
    """distance (m), energy_kj (Σ|P|dt), positive_work_kj and return of an episode in the run-dir format."""
    energy = energy_from_work(episode["work_abs"], episode["work_pos"])
    out = {
        "distance": distance(episode["root"]),
        "energy_kj": energy.abs_kj,
        "positive_work_kj": energy.positive_kj,
        "return": float(np.sum(episode["reward"])),
    }
    if "damping_work" in episode:  # episodes recorded before the damper diagnostic have none
        damped = damping_share(episode["work_abs"], episode["damping_work"])
        out.update(damped_joint_kj=damped.joint_kj, damped_wire_kj=damped.wire_kj)
    return out
