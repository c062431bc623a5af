"""Shared fixtures: headless rendering, and the paper's presets loaded and composed once per session."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
PRESETS = ROOT / "presets"
PAPER_PRESETS = ["passive_walk", "passive_run", "torque_walk", "torque_run"]


@cache
def preset(name: str, *overrides: str):
    """A loaded preset recipe (cached; treat as read-only)."""
    from embody.recipe import load

    return load(PRESETS / f"{name}.yaml", list(overrides))


@cache
def composed(name: str, *overrides: str):
    """A composed preset (cached; do not mutate its model)."""
    from embody.sim.compose import build

    return build(preset(name, *overrides))
