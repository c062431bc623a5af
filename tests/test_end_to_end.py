"""`embody run`, `embody eval` and `embody analyze` end to end on tiny budgets of the real presets."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import torch
from conftest import PRESETS

from embody.cli import main

TINY = [
    "--size", "tiny", "--steps", "200", "--no-progress",
    "--set", "control.episode_steps=50", "--set", "train.prefill_episodes=2", "--set", "train.train_ratio=8",
    "--set", "train.checkpoint_every=100", "--set", "train.eval_every=100", "--set", "train.log_every=50",
    "--set", "agent.batch_size=4", "--set", "agent.batch_length=20", "--set", "train.torch_threads=1",
    "--set", "train.replay_capacity=2000", "--set", "agent.compile=false",
]  # fmt: skip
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
    rows = _rows(run / "metrics.csv")
    assert [int(r["episode"]) for r in rows] == [0, 1, 2, 3] and int(rows[-1]["env_step"]) == 200
    for column in ("return", "forward_velocity", "pelvis_height", "energy_kj", "positive_work_kj", "distance"):
        assert all(np.isfinite(float(r[column])) for r in rows), column
    assert all(float(r["energy_kj"]) > 0 for r in rows)
    episodes = sorted((run / "episodes").glob("ep*.npz"))
    assert len(episodes) == 4
    ep = np.load(episodes[-1])
    assert EPISODE_KEYS <= set(ep.files) and ep["joint_angles"].shape == (50, 8)
    assert float(rows[-1]["energy_kj"]) == pytest.approx(ep["work_abs"].sum() / 1000, rel=1e-5)
    latest = run / "checkpoints" / (run / "checkpoints" / "latest").read_text().strip()
    assert torch.load(latest / "state.pt", weights_only=False)["counters"]["env_step"] == 200
    assert main(["run", str(PRESETS / f"{name}.yaml"), "--out", str(run.parents[1]), *TINY]) == 2  # finished


def test_eval_and_analyze(runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for run in runs.values():
        assert main(["eval", str(run), "--slopes", "-3", "0", "--episodes", "2"]) == 0
        summary = _rows(run / "eval" / "summary.csv")
        assert [(float(r["slope"]), int(r["episode"])) for r in summary] == [(-3, 0), (-3, 1), (0, 0), (0, 1)]
        for slope in ("slope-3", "slope+0"):
            ep = np.load(run / "eval" / slope / "ep000.npz")
            assert ep["root"].shape == (50, 3)
        assert (run / "eval" / "openloop.npz").is_file() and (run / "eval" / "frames_slope+0.npz").is_file()
    report = tmp_path / "report"
    assert main(["analyze", *map(str, runs.values()), "-o", str(report)]) == 0
    figures = sorted(report.glob("*.png"))
    assert len(figures) >= 8
    for png in figures:
        _png_ok(png)
    text = (report / "report.md").read_text()
    for table in ("Learning curves", "Limit cycles", "Gait", "Energy", "Slopes", "World model", "17.0 ± 4.7"):
        assert table in text, table
    assert "passive_walk" in text and "torque_walk" in text


def test_sigkill_then_resume_with_embody_run(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "embody", "run", str(PRESETS / "passive_walk.yaml"), "--out", str(tmp_path), *TINY]
    cmd += ["--set", "train.checkpoint_every=50", "--steps", "250"]
    run = tmp_path / "passive_walk" / "seed0"
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    t0 = time.time()
    while not (run / "checkpoints" / "latest").exists():
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
        assert time.time() - t0 < 300
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    root = run / "checkpoints"
    at_ckpt = torch.load(root / (root / "latest").read_text().strip() / "state.pt", weights_only=False)["counters"]
    resumed = subprocess.run(cmd, capture_output=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr.decode()[-3000:]
    rows = _rows(run / "metrics.csv")
    assert [int(r["episode"]) for r in rows] == list(range(5))  # none duplicated, none missing
    assert int(rows[at_ckpt["episode"] - 1]["env_step"]) == at_ckpt["env_step"]
