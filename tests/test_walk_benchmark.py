"""The walking benchmark end to end at a tiny budget: both bodies trained through `embody sweep`, evaluated on
level ground and the slopes, analysed, and the page's table read from those evaluations; and a check that the
benchmark passes nothing but the budget, the seed, the jobs and the folder to the runs.

The real budget (3 seeds x 100,000 env steps per body) is `python benchmarks/walk_from_state.py`."""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml
from conftest import ROOT, run_group

from embody.sweep.benchmark import set_flags

SMALL = [
    "--steps",
    "300",
    "--seeds",
    "0",
    "--running-seeds",
    "--ablation-seeds",
    "--ppo-seeds",
    "--shaping-seeds",
    "--sole-seeds",
    *set_flags(
        "train.train_ratio=8",
        "control.episode_steps=50",
        "train.prefill_episodes=1",
        "agent.batch_size=4",
        "agent.batch_length=16",
        "train.checkpoint_every=300",
        "train.eval_every=300",
        "agent.compile=false",
    ),
]


def test_the_benchmark_passes_no_agent_or_train_override() -> None:
    """Three walking seeds and two running seeds, each one sweep of both bodies, then the ablation grid's state twins
    (the SEA-hip plugin recipe among them) in sweeps of at most two, then PPO on both bodies at DreamerV2's budget,
    then the shaping plugin's recipes, one sweep per term on both bodies, then both bodies on sole pads; each with
    the budget and nothing else."""
    proc = subprocess.run(
        [sys.executable, "benchmarks/walk_from_state.py", "--dry-run", "--jobs", "2"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    commands = [line.split() for line in proc.stdout.splitlines()]
    seeds = [cmd[cmd.index("--seeds") + 1] for cmd in commands]
    assert seeds == ["0", "1", "2", "0", "1"] + ["0"] * 8
    recipes = [[a for a in cmd if a.endswith(".yaml")] for cmd in commands]
    assert (
        recipes[:5]
        == [["presets/state/passive_walk.yaml", "presets/state/torque_walk.yaml"]] * 3
        + [["presets/state/passive_run.yaml", "presets/state/torque_run.yaml"]] * 2
    )
    ablations = (ROOT / "presets" / "ablations").glob("*.yaml")
    twins = {f"presets/state/ablations/{p.name}" for p in ablations if not p.stem.endswith("_sole_pad")}
    assert [len(r) for r in recipes[5:8]] == [2, 2, 1]
    grid = {*recipes[5], *recipes[6], *recipes[7]}
    assert grid == twins | {"plugins/embody-sea/recipes/passive_sea_hip_state.yaml"}
    assert recipes[8] == ["presets/baselines/ppo_passive_walk.yaml", "presets/baselines/ppo_torque_walk.yaml"]
    for sweep, term in zip(recipes[9:12], ("impact", "flight", "balance"), strict=True):
        assert sweep == [
            f"plugins/embody-impact-penalty/recipes/{b}_walk_{term}_state.yaml" for b in ("passive", "torque")
        ]
    assert recipes[12] == [f"presets/state/ablations/{b}_sole_pad.yaml" for b in ("passive", "torque")]
    for cmd in commands:
        assert [a for a in cmd if a.startswith("--")] == ["--seeds", "--steps", "--jobs", "--out"], cmd
    assert [cmd[cmd.index("--steps") + 1] for cmd in commands] == ["100000"] * 13


def _small_benchmark(runs: Path, results: Path) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "benchmarks/walk_from_state.py", *SMALL, "--out", str(runs), "--results", str(results)]
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return run_group(cmd, timeout=900, cwd=ROOT, env=env)


def test_the_walking_benchmark_trains_evaluates_and_reports_both_bodies(tmp_path: Path) -> None:
    runs, results = tmp_path / "runs", tmp_path / "results"
    proc = _small_benchmark(runs, results)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    page = (results / "walking.md").read_text()
    rows = {
        line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
        for line in page.splitlines()
        if line.startswith(("| passive | 0", "| torque | 0"))
    }
    assert set(rows) == {"passive", "torque"}
    for body, preset in (("passive", "passive_walk_state"), ("torque", "torque_walk_state")):
        run = runs / preset / "seed0"
        assert (run / "DONE").exists()
        with (run / "eval" / "summary.csv").open(newline="") as fh:
            evals = list(csv.DictReader(fh))
        assert sorted({float(r["slope"]) for r in evals}) == [-5.0, -3.0, 0.0, 3.0]
        level = [r for r in evals if float(r["slope"]) == 0.0]
        assert len(level) == 5 and all(r["gait_label"] for r in level)
        # the table's return and distance are the level-ground evaluation's means, not numbers of its own
        assert rows[body][2] == f"{np.mean([float(r['return']) for r in level]):.1f}"
        assert rows[body][3] == f"{np.mean([float(r['distance']) for r in level]):.1f}"
        assert rows[body][1] in {"walk", "run", "hop", "shuffle", "stand", "fall"}
    assert "| **passive** | 1 seed, no sd |" in page and "energy ratio passive / torque" in page
    # each body's joint speeds against its servos' limits (the torque model's have one), and its dissipation
    why = page.split("## Why the gaits are what they are")[1].split("\n## ")[0]
    assert why.count("| side | joint |") == 2 and why.count("dissipated") == 2
    passive, torque = why.split("**torque")
    hip_limit = re.compile(r"\| r \| hip \|.*\| \d+\.\d+, \d+\.\d+ \|")  # τ/c of a servo hip
    assert "`torque_walk_state/seed0`" in torque and hip_limit.search(torque) and not hip_limit.search(passive)
    # The hung swing of each body: the torque knee folds and unfolds far slower than the passive one.
    knee = re.compile(r"fold the knee 0.6 rad and unfold it in (\d+\.\d+) s")
    assert float(knee.search(torque)[1]) > 4 * float(knee.search(passive)[1])
    assert (results / "walking" / "report.md").exists()  # embody analyze ran on both
    # The shaping section names each extra term with the settings its recipe gives it, untrained or not.
    shaping = page.split("## Shaping ablations")[1].split("\n## ")[0]
    flight = yaml.safe_load((ROOT / "plugins/embody-impact-penalty/recipes/torque_walk_flight_state.yaml").read_text())
    assert f"`flight_penalty` (weight {flight['rewards']['flight_penalty']['weight']})" in shaping
    assert "`impact_penalty` (threshold" in shaping and "No shaping seed has finished yet." in shaping
    assert "`support_balance` (window_steps 20, weight 0.5)" in shaping
    sole = yaml.safe_load((ROOT / "presets/ablations/passive_sole_pad.yaml").read_text())["passive"]["sole"]
    soles = page.split("## Compliant soles")[1].split("\n## ")[0]
    assert f"stiffness {sole['stiffness']} N/m" in soles and "No sole-pad seed has finished yet." in soles
    # Rerunning resumes: both runs are finished, so the sweep skips them and the page is written again. A run
    # whose own record says it trained 50 min (a checkpoint trained before this folder's record) counts 50 min.
    done = runs / "torque_walk_state" / "seed0" / "DONE"
    done.write_text(json.dumps({**json.loads(done.read_text()), "train_seconds": 3000.0}))
    again = _small_benchmark(runs, results)
    assert again.returncode == 0 and "finished, skipped" in again.stdout, again.stdout[-2000:]
    wall = next(line for line in (results / "walking.md").read_text().splitlines() if "Benchmark wall time" in line)
    assert "(seed 0 50 min; seed 0 by its runs' own training time" in wall and " 50 min so far" in wall
