"""One episode's summary numbers: the row that metrics.csv and eval/summary.csv hold for it."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from embody.analysis.energy import energy_from_work
from embody.analysis.slopes import distance


def episode_summary(episode: Mapping[str, np.ndarray]) -> dict[str, float]:
    """distance (m), energy_kj (Σ|P|dt), positive_work_kj and return of an episode in the run-dir format."""
    energy = energy_from_work(episode["work_abs"], episode["work_pos"])
    return {
        "distance": distance(episode["root"]),
        "energy_kj": energy.abs_kj,
        "positive_work_kj": energy.positive_kj,
        "return": float(np.sum(episode["reward"])),
    }
