"""The tracking camera shows the state after the step: a robot moving at 1.5 m/s stays at the same pixel
column in every frame, whether the frame is the pixel observation or a render of a state-observation run.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from conftest import PRESETS

from embody.recipe import validate
from embody.recipe_source import read_raw
from embody.sim.compose import CAMERA
from embody.sim.simulation import Simulation

SIZE = 64


def _pelvis_column(sim: Simulation, seg: mujoco.Renderer) -> float:
    """Mean pixel column of the pelvis in what the camera shows for the data as the simulation left it."""
    seg.update_scene(sim.data, camera=CAMERA)
    ids = seg.render()[..., 0]  # geom id per pixel
    cols = np.nonzero(ids == sim.model.geom("pelvis").id)[1]
    assert cols.size > 5, "the pelvis is out of the frame"
    return float(cols.mean())


@pytest.mark.parametrize("observation", ["pixels", "state"])
def test_the_pelvis_keeps_its_pixel_column_at_1_5_m_per_s(observation: str) -> None:
    raw = read_raw(PRESETS / "passive_walk.yaml")
    if observation == "state":
        raw["observation"] = {"type": "state"}
    sim = Simulation(validate(raw, "passive_walk"))
    m, d = sim.model, sim.data
    m.opt.gravity[:] = 0.0  # a robot gliding in the air at constant speed: only the camera must follow it
    sim.reset()
    d.qpos[m.jnt_qposadr[m.joint("pelvis_z").id]] += 0.3
    d.qvel[m.jnt_dofadr[m.joint("pelvis_x").id]] = 1.5
    mujoco.mj_forward(m, d)
    seg = mujoco.Renderer(m, SIZE, SIZE)
    seg.enable_segmentation_rendering()
    columns = []
    try:
        for _ in range(20):
            sim.step(0)
            if observation == "state":
                sim.render(SIZE, SIZE)  # a sparse render, e.g. a snapshot or a video frame
            columns.append(_pelvis_column(sim, seg))
    finally:
        seg.close()
        sim.close()
    x = d.qpos[m.jnt_qposadr[m.joint("pelvis_x").id]]
    assert x > 1.3  # it did move 1.5 m in 1 s
    assert max(columns) - min(columns) <= 1.0, np.round(columns, 2)
