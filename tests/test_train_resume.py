"""The training loop end to end on CartPole: run-dir contents, SIGKILL + resume, Ctrl-C, finished-run guard."""

from __future__ import annotations

import csv
import json
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import torch
from training_script import start_script

from embody.errors import UserError
from embody.training.checkpoint import saved_replay_capacity
from embody.training.replay import Replay

SCRIPT = """
import signal, sys, torch
signal.signal(signal.SIGINT, signal.default_int_handler)  # a suite started in the background inherits SIG_IGN
torch.set_num_threads(1)
from torchrl.envs import GymEnv
from embody.agents.dreamerv2 import DreamerV2Config
from embody.training.config import TrainConfig
from embody.training.loop import train
agent = DreamerV2Config(size="tiny", deter=32, hidden=32, stoch=4, classes=4, mlp_units=32, batch_size=4,
                        batch_length=10, horizon=3, precision="fp32", compile=False)
cfg = TrainConfig(steps=int(sys.argv[2]), prefill_episodes=3, train_ratio=4, eval_every=200, eval_episodes=1,
                  checkpoint_every=int(sys.argv[3]), log_every=100, replay_capacity=5000, seed=1)
train(lambda: GymEnv("CartPole-v1"), agent, cfg, sys.argv[1], progress=False)
"""


def _start(tmp_path: Path, run_dir: Path, steps: int, every: int) -> subprocess.Popen:
    return start_script(tmp_path / "train_cartpole.py", SCRIPT, run_dir, steps, every)


def _wait_for(done: Callable[[], bool], proc: subprocess.Popen, what: str, timeout: float = 600) -> None:
    """Poll a counter in the run directory until ``done()``; the training process must still be running."""
    t0 = time.time()
    while not done():
        assert proc.poll() is None, proc.stderr.read().decode()[-2000:] if proc.stderr else ""
        assert time.time() - t0 < timeout, f"no {what} after {timeout} s"
        time.sleep(0.05)


def _row_count(run_dir: Path) -> int:
    """Episodes logged so far (metrics.csv rows; a row is written whole, then flushed)."""
    path = run_dir / "metrics.csv"
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def _rows(run_dir: Path) -> list[dict[str, str]]:
    with (run_dir / "metrics.csv").open() as f:
        return list(csv.DictReader(f))


def _latest(run_dir: Path) -> Path:
    root = run_dir / "checkpoints"
    return root / (root / "latest").read_text().strip()


def test_sigkill_after_checkpoint_then_resume(tmp_path: Path) -> None:
    run_dir = tmp_path / "runs" / "cartpole" / "seed1"
    proc = _start(tmp_path, run_dir, steps=700, every=150)
    _wait_for(lambda: (run_dir / "checkpoints" / "latest").exists(), proc, "checkpoint")
    checkpointed = torch.load(_latest(run_dir) / "state.pt", weights_only=False)["counters"]["episode"]
    # an episode ends after the checkpoint: the kill lands with rows in the replay that the checkpoint lacks
    _wait_for(lambda: _row_count(run_dir) > checkpointed, proc, "episode after the checkpoint")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    saved = tmp_path / "saved_checkpoint"
    shutil.copytree(_latest(run_dir), saved)
    at_ckpt = torch.load(saved / "state.pt", weights_only=False)["counters"]
    assert at_ckpt["env_step"] >= 150 and at_ckpt["episode"] > 0
    assert not (run_dir / "DONE").exists()

    resumed = subprocess.run(
        [sys.executable, str(tmp_path / "train_cartpole.py"), str(run_dir), "700", "150"],
        capture_output=True,
        timeout=600,
    )
    assert resumed.returncode == 0, resumed.stderr.decode()[-3000:]
    assert (run_dir / "DONE").exists()
    done = json.loads((run_dir / "DONE").read_text())  # the training time adds up over both segments
    assert 0 < at_ckpt["train_seconds"] < done["train_seconds"] <= at_ckpt["train_seconds"] + done["seconds"]

    rows = _rows(run_dir)
    assert [int(r["episode"]) for r in rows] == list(range(len(rows)))  # none duplicated, none missing
    steps = [int(r["env_step"]) for r in rows]
    assert steps == sorted(steps) and len(set(steps)) == len(steps) and steps[-1] >= 700
    assert sum(int(r["length"]) for r in rows) == steps[-1]  # every step belongs to exactly one row
    row = rows[at_ckpt["episode"] - 1]
    assert int(row["env_step"]) == at_ckpt["env_step"]
    assert len(list((run_dir / "episodes").glob("ep*.npz"))) == len(rows)

    # The final replay buffer starts with exactly the transitions it held at the checkpoint.
    capacity = saved_replay_capacity(run_dir / "checkpoints")
    assert capacity == 700 + 700 // 4 + 1000  # capped to what the run can fill, not replay_capacity=5000
    before, after = Replay(capacity, "observation", 2, 10), Replay(capacity, "observation", 2, 10)
    before.loads(saved / "replay")
    after.loads(_latest(run_dir) / "replay")
    n = before.count
    assert n == len(before) > 0 and after.count == len(after) > n
    old, new = before.buffer.storage[:n], after.buffer.storage[:n]
    for key in ("observation", "action", "reward", "is_first", "is_terminal"):
        assert torch.equal(old[key], new[key]), key
    assert after.count == steps[-1] + len(rows)  # one row per step plus the reset row of each episode
    assert bool(after.buffer.storage[n]["is_first"])  # the half-run episode's rows are gone; a new one starts

    # Up to the checkpoint, the replay is exactly what an uninterrupted run of the same recipe holds.
    reference = tmp_path / "reference" / "seed1"
    whole = subprocess.run(
        [sys.executable, str(tmp_path / "train_cartpole.py"), str(reference), "700", "150"],
        capture_output=True,
        timeout=600,
    )
    assert whole.returncode == 0, whole.stderr.decode()[-3000:]
    uninterrupted = Replay(capacity, "observation", 2, 10)
    uninterrupted.loads(_latest(reference) / "replay")
    ref = uninterrupted.buffer.storage[:n]
    for key in ("observation", "action", "reward", "is_first", "is_terminal"):
        assert torch.equal(ref[key], old[key]), key

    for name in ("recipe.resolved.yaml", "meta.json", "eval.csv"):  # the curve is `embody run`'s
        assert (run_dir / name).exists(), name
    meta = json.loads((run_dir / "meta.json").read_text())
    assert [r["agent"] for r in meta["resumes"]] == [meta["agent"]]  # the resume recorded itself, once
    assert any((run_dir / "tb").iterdir())
    ep = np.load(run_dir / "episodes" / "ep000000.npz")
    assert ep["reward"].shape == ep["action"].shape == (int(rows[0]["length"]),)


def test_ctrl_c_saves_a_checkpoint(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    proc = _start(tmp_path, run_dir, steps=100_000, every=10**9)
    _wait_for(lambda: _row_count(run_dir) >= 5, proc, "learned episode")  # the 3 prefill episodes, then 2 learned
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=120)
    assert proc.returncode != 0
    state = torch.load(_latest(run_dir) / "state.pt", weights_only=False)
    assert state["counters"]["env_step"] > 0 and state["counters"]["updates"] > 0  # learning had begun
    assert len(_rows(run_dir)) == state["counters"]["episode"]


def test_finished_run_is_not_overwritten_without_force(tmp_path: Path) -> None:
    from embody.agents.dreamerv2 import DreamerV2Config
    from embody.training.config import TrainConfig
    from embody.training.loop import train

    (tmp_path / "DONE").write_text("{}")
    with pytest.raises(UserError, match="--force"):
        train(lambda: None, DreamerV2Config(), TrainConfig(), tmp_path)


SWALLOWED = """
import os, signal, sys, time, torch
torch.set_num_threads(1)
from torchrl.envs import GymEnv
from embody.agents.dreamerv2 import DreamerV2Config
from embody.agents.dreamerv2.agent import DreamerV2Agent
from embody.commands.run import _sigterm_as_ctrl_c
from embody.training.config import TrainConfig
from embody.training.loop import train

update, calls = DreamerV2Agent.update, [0]

def swallowing_update(self, batch):
    # A library that catches BaseException mid-call and retries (as a compile falling back might): the SIGTERM's
    # KeyboardInterrupt lands in here and is dropped.
    calls[0] += 1
    try:
        if calls[0] == 20:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.2)  # the handler runs here, inside the try
    except KeyboardInterrupt:
        print("swallowed", flush=True)
    return update(self, batch)

DreamerV2Agent.update = swallowing_update
agent = DreamerV2Config(size="tiny", deter=32, hidden=32, stoch=4, classes=4, mlp_units=32, batch_size=4,
                        batch_length=10, horizon=3, precision="fp32", compile=False)
cfg = TrainConfig(steps=100_000, prefill_episodes=3, train_ratio=4, eval_every=10**9, eval_episodes=1,
                  checkpoint_every=10**9, log_every=100, replay_capacity=5000, seed=1)
with _sigterm_as_ctrl_c():
    train(lambda: GymEnv("CartPole-v1"), agent, cfg, sys.argv[1], progress=False)
"""


def test_a_sigterm_whose_interrupt_is_swallowed_still_stops_the_run(tmp_path: Path) -> None:
    """`embody run`'s SIGTERM handler also asks the loop to stop, so the run stops at its next env step with a
    checkpoint even when the KeyboardInterrupt is caught by code it lands in."""
    script = tmp_path / "swallowed.py"
    script.write_text(SWALLOWED)
    proc = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "run")], capture_output=True, text=True, timeout=300
    )
    assert "swallowed" in proc.stdout and proc.returncode != 0, proc.stderr[-2000:]
    assert "KeyboardInterrupt" in proc.stderr
    state = torch.load(_latest(tmp_path / "run") / "state.pt", weights_only=False)
    assert state["counters"]["updates"] == 20  # the update the signal landed in, then none
