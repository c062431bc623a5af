"""Shared fixtures: headless rendering, the paper's presets loaded and composed once per session, and a
subprocess runner that leaves nothing running."""

from __future__ import annotations

import os
import signal
import subprocess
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


def run_group(cmd: list[str], timeout: float, **kwargs) -> subprocess.CompletedProcess[str]:
    """subprocess.run in a session of its own: on a timeout the whole process group is killed, so a sweep's
    `embody run` children do not outlive the test and take the cores from the rest of the suite."""
    with subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True, **kwargs
    ) as proc:
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            raise
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)
