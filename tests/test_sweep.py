"""Sweeps: the job plan of body x speed x seed, grid renaming, and the command's dry run."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import PRESETS

from embody.cli import main
from embody.sweep import plan, read_sweep


def test_paper_sweep_is_4_presets_by_10_seeds() -> None:
    sweep = read_sweep(PRESETS / "sweeps" / "paper.yaml")
    jobs = plan([Path(r) for r in sweep.recipes], sweep.seeds, sweep.grid, sweep.set)
    assert len(jobs) == 40
    assert {j.name for j in jobs} == {"passive_walk", "passive_run", "torque_walk", "torque_run"}
    assert sorted({j.seed for j in jobs}) == list(range(10))


def test_grid_points_rename_the_runs() -> None:
    jobs = plan([PRESETS / "torque_walk.yaml"], [0, 1], {"rewards.forward_velocity.target": [1.5, 2.5]}, [])
    assert [j.name for j in jobs] == ["torque_walk_target1.5"] * 2 + ["torque_walk_target2.5"] * 2
    assert "rewards.forward_velocity.target=2.5" in jobs[-1].overrides
    assert jobs[-1].argv(["--out", "x"])[:4] == ["run", str(PRESETS / "torque_walk.yaml"), "--seed", "1"]


def test_dry_run_and_bad_grid(capsys: pytest.CaptureFixture[str]) -> None:
    sweep = str(PRESETS / "sweeps" / "ablations.yaml")
    assert main(["sweep", sweep, "--seeds", "0", "--dry-run"]) == 0
    assert capsys.readouterr().out.count("embody run") == 12  # 6 ablations x 2 target speeds
    assert main(["sweep", sweep, "--grid", "rewards.forward_velocity.target"]) == 2
    assert "expected KEY=V1,V2" in capsys.readouterr().err
