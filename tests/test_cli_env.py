"""The compose and rollout commands end to end."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import mujoco
import pytest
from conftest import PRESETS

from embody.cli import main


def test_compose_writes_loadable_mjcf(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "model.xml"
    assert main(["compose", str(PRESETS / "passive_walk.yaml"), "-o", str(out)]) == 0
    assert "6 actuators" in capsys.readouterr().out
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 6 and model.ntendon == 4 and model.nkey == 1
    assert round(float(model.body_subtreemass[0]), 2) == 6.38
    assert model.tendon_lengthspring[:, 1].min() > 0  # the wires' rest lengths survive the export


def test_rollout_prints_return_and_distance_and_writes_video(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    video = tmp_path / "out.mp4"
    args = [
        "rollout",
        str(PRESETS / "torque_walk.yaml"),
        "--episodes",
        "2",
        "--steps",
        "30",
        "--video",
        str(video),
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if line.startswith("episode")]
    assert len(lines) == 2 and all("return" in line and "distance" in line for line in lines)
    frames = iio.imread(video)
    assert frames.shape[0] == 30 and frames.shape[-1] == 3
    assert frames.std() > 5
