"""`embody run`, `embody eval` and `embody analyze` end to end on tiny budgets of the real presets."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import mujoco
import numpy as np
import pytest
import torch
from conftest import PRESETS

from embody.agents.dreamerv2.precision import resolve_precision
from embody.cli import main
from embody.recipe import load
from embody.sim.simulation import Simulation
from embody.sweep.benchmark import set_flags

TINY = [
    "--size",
    "tiny",
    "--steps",
    "200",
    "--no-progress",
    *set_flags(
        "control.episode_steps=50",
        "train.prefill_episodes=2",
        "train.train_ratio=8",
        "train.checkpoint_every=100",
        "train.eval_every=100",
        "train.log_every=50",
        "agent.batch_size=4",
        "agent.batch_length=20",
        "train.torch_threads=1",
        "train.replay_capacity=2000",
        "agent.compile=false",
    ),
]
RUN_FILES = ["recipe.resolved.yaml", "meta.json", "metrics.csv", "eval.csv", "learning_curve.png", "DONE"]
EPISODE_KEYS = {"joint_angles", "angles", "root", "work_abs", "work_pos", "contacts", "reward", "action"}


def _png_ok(path: Path) -> None:
    image = iio.imread(path)
    assert image.ndim == 3 and image.shape[0] > 50 and image.shape[1] > 50, path
    assert image.astype(float).std() > 3, f"{path} is blank"


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("runs")
    dirs = {}
    for name in ("passive_walk", "torque_walk"):
        assert main(["run", str(PRESETS / f"{name}.yaml"), "--out", str(out), *TINY]) == 0
        dirs[name] = out / name / "seed0"
    return dirs


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_run_directory_is_complete(runs: dict[str, Path], name: str) -> None:
    run = runs[name]
    for file in RUN_FILES:
        assert (run / file).is_file(), file
    _png_ok(run / "learning_curve.png")
    assert any(p.name.startswith("events.out.tfevents") for p in (run / "tb").iterdir())
    # what `auto` and an unset kl_free became on this machine: the resolved recipe keeps what the user wrote
    meta = json.loads((run / "meta.json").read_text())
    assert meta["agent"] == {"precision": resolve_precision("auto", torch.device("cpu")), "kl_free": 1.0}
    rows = _rows(run / "metrics.csv")
    assert [int(r["episode"]) for r in rows] == [0, 1, 2, 3] and int(rows[-1]["env_step"]) == 200
    for column in (
        "return",
        "forward_velocity",
        "pelvis_height",
        "energy_kj",
        "positive_work_kj",
        "distance",
    ):
        assert all(np.isfinite(float(r[column])) for r in rows), column
    assert all(float(r["energy_kj"]) > 0 for r in rows)
    episodes = sorted((run / "episodes").glob("ep*.npz"))
    assert len(episodes) == 4
    ep = np.load(episodes[-1])
    assert EPISODE_KEYS <= set(ep.files) and ep["joint_angles"].shape == (50, 8)
    latest = run / "checkpoints" / (run / "checkpoints" / "latest").read_text().strip()
    assert torch.load(latest / "state.pt", weights_only=False)["counters"]["env_step"] == 200
    assert main(["run", str(PRESETS / f"{name}.yaml"), "--out", str(run.parents[1]), *TINY]) == 2  # finished


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_metrics_energy_is_the_work_mujoco_did_in_that_episode(runs: dict[str, Path], name: str) -> None:
    # Replay the run's first episode (seeded reset, its recorded actions) in MuJoCo directly, and integrate each
    # actuator's power from MuJoCo's joint-space actuator force and the joint velocity of the same substep.
    run = runs[name]
    sim = Simulation(load(run / "recipe.resolved.yaml"))
    sim.seed(0)  # train.seed: the first reset after env.set_seed(0)
    sim.reset()
    m, d = sim.model, sim.data
    assert all(m.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_JOINT for i in range(m.nu))
    dofs = [m.jnt_dofadr[m.actuator_trnid[i, 0]] for i in range(m.nu)]
    assert len(set(dofs)) == m.nu  # one actuator per joint, so qfrc_actuator[dof] is that actuator's force
    first = np.load(sorted((run / "episodes").glob("ep*.npz"))[0])
    substeps = round(0.05 / m.opt.timestep)
    work_abs = work_pos = 0.0
    for a in first["action"]:
        d.ctrl[:] = sim.composed.actions.control(int(a))
        for _ in range(substeps):
            sim.composed.before_substep(d)  # the components' physics hooks (slack wires), as the simulation runs them
            v = d.qvel[dofs].copy()
            mujoco.mj_step(m, d)  # its forward pass, at velocity v, computed qfrc_actuator
            power = d.qfrc_actuator[dofs] * v
            work_abs += np.abs(power).sum() * m.opt.timestep
            work_pos += np.maximum(power, 0).sum() * m.opt.timestep
    angles = [m.jnt_qposadr[m.joint(f"{j}_{s}").id] for s in "rl" for j in ("hip", "knee", "ankle", "foot")]
    np.testing.assert_array_equal(d.qpos[angles], first["joint_angles"][-1])  # the same episode, replayed
    row = _rows(run / "metrics.csv")[0]
    assert work_abs > 0
    assert float(row["energy_kj"]) == pytest.approx(work_abs / 1000, rel=1e-6)
    assert float(row["positive_work_kj"]) == pytest.approx(work_pos / 1000, rel=1e-6)


def test_eval_and_analyze(runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for run in runs.values():
        assert main(["eval", str(run), "--slopes", "-3", "0", "--episodes", "2"]) == 0
        summary = _rows(run / "eval" / "summary.csv")
        assert [(float(r["slope"]), int(r["episode"])) for r in summary] == [(-3, 0), (-3, 1), (0, 0), (0, 1)]
        for slope in ("slope-3", "slope+0"):
            ep = np.load(run / "eval" / slope / "ep000.npz")
            assert ep["root"].shape == (50, 3)
        assert (run / "eval" / "openloop.npz").is_file() and (run / "eval" / "frames_slope+0.npz").is_file()
        # Again: the same figures.
        assert main(["eval", str(run), "--slopes", "-3", "0", "--episodes", "2"]) == 0
        assert _rows(run / "eval" / "summary.csv") == summary
    report = tmp_path / "report"
    assert main(["analyze", *map(str, runs.values()), "-o", str(report)]) == 0
    figures = sorted(report.glob("*.png"))
    assert len(figures) >= 8
    for png in figures:
        _png_ok(png)
    text = (report / "report.md").read_text()
    for table in ("Learning curves", "Limit cycles", "Gait", "Energy", "Slopes", "World model"):
        assert table in text, table
    # The energy table's measured column is the mean of each run's level-ground eval episodes, summed here from
    # their npz files (whose work the replay test below ties to MuJoCo); the paper's column stands beside it.
    for (name, run), (body, paper) in zip(
        runs.items(), (("passive", "17.0 ± 4.7"), ("torque", "63.6 ± 20.0")), strict=True
    ):
        eps = [np.load(f) for f in sorted((run / "eval" / "slope+0").glob("ep*.npz"))]
        assert len(eps) == 2
        abs_kj = np.mean([e["work_abs"].sum() / 1000 for e in eps])
        pos_kj = np.mean([e["work_pos"].sum() / 1000 for e in eps])
        assert f"| {name} | 1.5 | {body} | 1 | {abs_kj:.1f} ± 0.0 | {pos_kj:.1f} ± 0.0 | {paper} |" in text
    assert "passive_walk" in text and "torque_walk" in text


def test_sigkill_then_resume_with_embody_run(tmp_path: Path) -> None:
    cmd = [
        sys.executable,
        "-m",
        "embody",
        "run",
        str(PRESETS / "passive_walk.yaml"),
        "--out",
        str(tmp_path),
        *TINY,
    ]
    cmd += ["--set", "train.checkpoint_every=50", "--steps", "250"]
    run = tmp_path / "passive_walk" / "seed0"
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    t0 = time.time()
    while not (run / "checkpoints" / "latest").exists():  # the first periodic checkpoint, at 50 of 250 steps
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
        assert time.time() - t0 < 600
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (run / "DONE").exists(), "the run finished before the kill: raise --steps"
    root = run / "checkpoints"
    at_ckpt = torch.load(root / (root / "latest").read_text().strip() / "state.pt", weights_only=False)["counters"]
    resumed = subprocess.run(cmd, capture_output=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr.decode()[-3000:]
    rows = _rows(run / "metrics.csv")
    assert [int(r["episode"]) for r in rows] == list(range(5))  # none duplicated, none missing
    assert int(rows[at_ckpt["episode"] - 1]["env_step"]) == at_ckpt["env_step"]


def test_world_model_view_reads_the_runs_checkpoint_and_replay(runs: dict[str, Path], capsys) -> None:
    assert main(["analyze", str(runs["passive_walk"]), "--world-model"]) == 0
    out = capsys.readouterr().out.splitlines()
    # 4 episodes of 50 steps, each with its reset row: 204 rows, cut into 20-row slices; truncation is not terminal
    assert out[0] == f"{runs['passive_walk']}: 200 replay rows, 0 terminal"
    assert out[2].startswith("ĉ on every row: mean ")
    assert out[4] == "no prediction scored: no slice of 25 or more steps without a reset inside"  # 20-row slices
