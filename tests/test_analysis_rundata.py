"""Classifying runs from their resolved recipes, and rejecting directories that are not runs."""

import pytest
import yaml

from embody.analysis.rundata import RunError, find_runs, paper_model, target_speed
from embody.analysis.style import group_colours

PASSIVE = """
name: passive_walk
actuators:
  vas: {type: pneumatic_spring, levels: [400, 0, -400]}
  hip: {type: quasi_direct_drive, mount: hip, levels: [24, 18, -18, -24]}
passive:
  ankle_spring: {type: joint_spring, mount: ankle}
rewards:
  forward_velocity: {target: 1.5, v0: 0.2, weight: auto}
"""


def test_runs_are_the_papers_only_for_the_papers_presets():
    assert paper_model(yaml.safe_load(PASSIVE)) == "passive"
    assert paper_model({"name": "torque_run"}) == "torque"
    assert paper_model({"name": "torque_walk_state"}) == "torque"
    # An ablation with servos is its own group, not "the torque model" (it has passive springs too).
    assert paper_model({"name": "springs_servo_hip_walk", "actuators": {"hip": {"type": "servo"}}}) is None
    assert paper_model({"name": "passive_no_joint_springs_walk"}) is None
    with pytest.raises(RunError, match="forward_velocity.target"):
        target_speed({"name": "x", "rewards": {}})


def test_group_colours_keep_the_papers_and_give_every_other_group_its_own():
    colours = group_colours([("passive_walk", "passive"), ("a", None), ("torque_walk", "torque"), ("b", None)])
    assert colours["passive_walk"] == "tab:red" and colours["torque_walk"] == "tab:blue"
    assert len({colours["a"], colours["b"], "tab:red", "tab:blue"}) == 4


def test_folder_of_runs_expands_and_duplicates_count_once(tmp_path):
    for seed in (0, 1):
        run = tmp_path / "passive_walk" / f"seed{seed}"
        run.mkdir(parents=True)
        (run / "recipe.resolved.yaml").write_text(PASSIVE)
        (run / "metrics.csv").write_text("env_step,episode,return\n500,0,1.0\n")
    runs = find_runs([tmp_path / "passive_walk", tmp_path / "passive_walk" / "seed0"])
    assert [r.path.name for r in runs] == ["seed0", "seed1"]
    assert runs[0].name == "passive_walk" and runs[0].dt == 0.05
    (tmp_path / "passive_walk" / "seed1" / "metrics.csv").unlink()
    with pytest.raises(RunError, match="no metrics.csv"):
        find_runs([tmp_path / "passive_walk" / "seed1"])
