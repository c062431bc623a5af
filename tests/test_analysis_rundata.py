"""Classifying runs from their resolved recipes, and rejecting directories that are not runs."""

import pytest
import yaml

from embody.analysis.rundata import RunError, body_kind, find_runs, target_speed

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


def test_servo_actuator_makes_a_torque_body_whatever_the_name():
    recipe = yaml.safe_load(PASSIVE)
    assert body_kind(recipe) == "passive"
    recipe["actuators"]["knee"] = {"type": "servo", "mount": "knee"}
    assert body_kind(recipe) == "torque"
    assert target_speed(recipe) == 1.5


def test_name_is_the_fallback_and_unknown_is_an_error():
    assert body_kind({"name": "torque_run_ablation"}) == "torque"
    with pytest.raises(RunError):
        body_kind({"name": "mystery"})
    with pytest.raises(RunError, match="forward_velocity.target"):
        target_speed({"name": "x", "rewards": {}})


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
