"""The action table: 24 actions per paper model, exact antiphase, clear errors for bad indices."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import PAPER_PRESETS, PRESETS, composed

from embody.cli import main


@pytest.mark.parametrize("name", PAPER_PRESETS)
def test_24_actions_with_exact_antiphase(name: str) -> None:
    c = composed(name)
    table, m = c.actions, c.model
    assert len(table) == 24
    rows = table.rows()
    assert len({tuple(r.values())[1:] for r in rows}) == 24  # all distinct
    for k, row in enumerate(rows):
        ctrl = table.control(k)
        for act in table.actuators:
            n = len(act.levels)
            i = act.levels.index(row[f"{act.name}_r"])
            assert row[f"{act.name}_l"] == act.levels[n - 1 - i]  # the left leg mirrors the right
            assert ctrl[act.ids[0]] == row[f"{act.name}_r"] and ctrl[act.ids[1]] == row[f"{act.name}_l"]
            assert m.actuator(act.ids[0]).name == f"{act.name}_r"
    # Every ctrl is within its actuator's range, so MuJoCo never clamps a level.
    lo, hi = m.actuator_ctrlrange.T
    assert np.all((table.ctrl >= lo) & (table.ctrl <= hi))


def test_paper_examples() -> None:
    rows = composed("passive_walk").actions.rows()
    hip = {(r["hip_r"], r["hip_l"]) for r in rows}
    assert (24, -24) in hip and (18, -18) in hip
    assert {(r["gas_r"], r["gas_l"]) for r in rows} == {(0, -400), (-400, 0)}


@pytest.mark.parametrize("bad", [-1, 24, 100, 2.5, "3"])
def test_bad_index_is_rejected(bad: object) -> None:
    with pytest.raises(IndexError, match=r"valid actions are 0\.\.23"):
        composed("torque_walk").actions.control(bad)


def test_actions_command_prints_the_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["actions", str(PRESETS / "torque_walk.yaml")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["action", "hip_r", "hip_l", "knee_r", "knee_l", "ankle_r", "ankle_l"]
    assert len(lines) == 25
    # Each value with its direction in words; Table 4's signs: + extends the knee and plantarflexes the ankle.
    cells = [c.strip() for c in re.split(r"(?<=\))\s+|^\d+\s+", lines[1]) if c.strip()]
    assert cells == [
        "753 (hip flexion)",
        "-753 (hip extension)",
        "502 (knee extension)",
        "-251 (knee flexion)",
        "251 (ankle plantarflexion)",
        "0 (off)",
    ]


def test_actions_command_names_the_muscle_pulls(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["actions", str(PRESETS / "passive_walk.yaml")]) == 0
    out = capsys.readouterr().out
    assert "-400 (pull: knee extension)" in out  # VAS
    assert "-400 (pull: ankle plantarflexion, knee flexion)" in out  # GAS
    assert "400 (push: wire slack)" in out
