"""`embody analyze --joint-speeds`: each joint's speed in the evaluated gait against its servo's τ / c."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
from synthetic_runs import make_run

from embody.cli import main


def test_joint_speeds_view_prints_the_gaits_rates_and_the_servo_limits(tmp_path: Path, capsys) -> None:
    run = make_run(tmp_path, "torque", 1.5, 0, 0.5, 100.0, n_episodes=3, media=False)
    t = np.arange(500) * 0.05  # the synthetic episodes are 500 steps of 50 ms
    for ep in (0, 1):  # every joint turns at 2 rad/s: p95 and max are both 2 in its one direction
        episode = dict(np.load(run / "eval" / "slope+0" / f"ep{ep:03d}.npz"))
        episode["joint_angles"] = np.repeat(2.0 * t[:, None], episode["joint_angles"].shape[1], axis=1)
        np.savez(run / "eval" / "slope+0" / f"ep{ep:03d}.npz", **episode)
    assert main(["analyze", str(run), "--joint-speeds"]) == 0
    rows = {
        tuple(m[:2]): m[2:]
        for m in re.findall(r"^\| (\w+) \| (\w+) \| (.+?) \| (.+?) \| (.+?) \|$", capsys.readouterr().out, flags=re.M)
        if m[0] != "side"
    }
    assert len(rows) == 8  # 2 sides × the planar biped's 4 joints
    for up, down, _ in rows.values():
        assert sorted([up, down]) == ["2.00 / 2.00", "—"]
    # presets/torque_walk.yaml: hip ±753, knee 502 / −251, ankle 251 / 0 N·m, servo damping 100 N·m·s/rad
    assert rows["r", "hip"][2] == rows["l", "hip"][2] == "7.53, 7.53"
    assert rows["r", "knee"][2] == "5.02, 2.51" and rows["r", "ankle"][2] == "2.51, 0.00"


def test_joint_speeds_without_an_evaluation_is_one_line(tmp_path: Path, capsys) -> None:
    run = make_run(tmp_path, "torque", 1.5, 0, 0.5, 100.0, n_episodes=3, media=False)
    shutil.rmtree(run / "eval" / "slope+0")
    assert main(["analyze", str(run), "--joint-speeds"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no level-ground evaluation" in err and "embody eval" in err


def test_analyze_needs_a_report_dir_or_a_view(tmp_path: Path, capsys) -> None:
    run = make_run(tmp_path, "torque", 1.5, 0, 0.5, 100.0, n_episodes=3, media=False)
    assert main(["analyze", str(run)]) == 2
    assert "-o REPORT_DIR is required" in capsys.readouterr().err
