"""PPO, the model-free baseline: its transitions from replay rows, a real update, learning CartPole through the
training loop, and a resume after SIGKILL that reproduces the uninterrupted run exactly."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from conftest import ROOT
from tensordict import TensorDict
from torchrl.envs import GymEnv
from training_script import start_script

from embody.agents.ppo.agent import PPOAgent, transitions
from embody.agents.ppo.config import PPOConfig
from embody.sweep.benchmark import set_flags
from embody.training.replay import Replay

SCRIPT = """
import sys, torch
torch.set_num_threads(1)
from torchrl.envs import GymEnv
from embody.agents.ppo.config import PPOConfig
from embody.training.config import TrainConfig
from embody.training.loop import train
cfg = TrainConfig(steps=int(sys.argv[2]), prefill_episodes=1, eval_every=600, eval_episodes=1,
                  checkpoint_every=int(sys.argv[3]), log_every=100, save_episodes=False, seed=3)
train(lambda: GymEnv("CartPole-v1"), PPOConfig(rollout=128, minibatch=32, epochs=2), cfg, sys.argv[1],
      progress=False)
"""


def test_transitions_pair_each_action_with_the_observation_it_saw() -> None:
    """Rows: reset, 2 steps (the second terminal), reset, 1 step. The step into the reset row is dropped; the
    last step of an episode is done; only the terminal one is terminated (a time limit bootstraps)."""
    obs = torch.arange(6.0).reshape(6, 1)
    rows = TensorDict(
        {
            "observation": obs,
            "action": torch.tensor([0, 1, 0, 0, 1, 1]),
            "reward": torch.tensor([0.0, 1.0, 2.0, 0.0, 3.0, 4.0]),
            "is_first": torch.tensor([True, False, False, True, False, False]),
            "is_terminal": torch.tensor([False, False, True, False, False, False]),
        },
        batch_size=[6],
    )
    td = transitions(rows, "observation")
    assert td["observation"].reshape(-1).tolist() == [0.0, 1.0, 3.0, 4.0]  # 2 -> 3 crosses a reset
    assert td[("next", "observation")].reshape(-1).tolist() == [1.0, 2.0, 4.0, 5.0]
    assert td["action"].tolist() == [1, 0, 1, 1] and td[("next", "reward")].reshape(-1).tolist() == [1, 2, 3, 4]
    assert td[("next", "done")].reshape(-1).tolist() == [False, True, False, False]
    assert td[("next", "terminated")].reshape(-1).tolist() == [False, True, False, False]


def test_an_update_changes_the_weights_with_finite_losses() -> None:
    env = GymEnv("CartPole-v1")
    env.set_seed(0)
    agent = PPOAgent(PPOConfig(rollout=64, minibatch=16, epochs=2), env.observation_spec, env.action_spec)
    replay = Replay(1000, "observation", 2, 1)
    td = env.reset()
    replay.add(
        td["observation"][None], torch.tensor([0]), torch.tensor([0.0]), torch.tensor([True]), torch.tensor([False])
    )
    for _ in range(64):
        action = agent.act(td["observation"])
        td["action"] = action.bool()
        td = env.step(td)
        nxt = td["next"]
        done = bool(nxt["done"])
        replay.add(
            nxt["observation"][None],
            action.argmax()[None],
            nxt["reward"].reshape(1),
            torch.tensor([False]),
            nxt["terminated"].reshape(1),
        )
        td = env.reset() if done else td["next"]
        if done:
            replay.add(
                td["observation"][None],
                torch.tensor([0]),
                torch.tensor([0.0]),
                torch.tensor([True]),
                torch.tensor([False]),
            )
    before = [p.detach().clone() for p in agent.loss.parameters()]
    metrics = agent.update(replay.latest(replay.count))
    assert all(torch.isfinite(torch.tensor(v)) for v in metrics.values()), metrics
    assert any(not torch.equal(a, b) for a, b in zip(before, agent.loss.parameters(), strict=True))


def _run(tmp_path: Path, run_dir: Path, steps: int, every: int) -> subprocess.Popen:
    return start_script(tmp_path / "ppo_cartpole.py", SCRIPT, run_dir, steps, every)


def _rows(run_dir: Path) -> list[dict[str, str]]:
    with (run_dir / "metrics.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_a_resume_after_sigkill_reproduces_the_uninterrupted_run(tmp_path: Path) -> None:
    """Kill after the first checkpoint, resume: every metrics row and the final weights equal a run that was
    never interrupted (the rollout in progress is rebuilt from the checkpointed replay)."""
    reference = tmp_path / "reference"
    assert _run(tmp_path, reference, 1500, 500).wait() == 0
    killed = tmp_path / "killed"
    proc = _run(tmp_path, killed, 1500, 500)
    t0 = time.time()
    while not (killed / "checkpoints" / "latest").exists():
        assert proc.poll() is None and time.time() - t0 < 600
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (killed / "DONE").exists()
    assert _run(tmp_path, killed, 1500, 500).wait() == 0
    ref, res = _rows(reference), _rows(killed)
    assert len(ref) > 10 and [r["return"] for r in res] == [r["return"] for r in ref]
    final = [
        torch.load(sorted((d / "checkpoints").glob("step*"))[-1] / "state.pt", weights_only=False)
        for d in (reference, killed)
    ]
    a, b = (f["agent"]["loss"] for f in final)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


@pytest.mark.slow
def test_ppo_learns_cartpole_through_the_loop(tmp_path: Path) -> None:
    """20,000 env steps of the shipped defaults lift the last 10 episodes far above a random policy's ~22."""
    from embody.training.config import TrainConfig
    from embody.training.loop import train

    cfg = TrainConfig(steps=20_000, prefill_episodes=0, eval_every=0, save_episodes=False, seed=0)
    train(lambda: GymEnv("CartPole-v1"), PPOConfig(), cfg, tmp_path / "run", progress=False)
    returns = [float(r["return"]) for r in _rows(tmp_path / "run")]
    assert sum(returns[-10:]) / 10 > 100


@pytest.mark.parametrize("observation", ["state", "pixels"])
def test_the_ppo_presets_train_the_paper_bodies_through_embody_run(tmp_path: Path, observation: str) -> None:
    """The baseline recipes on the paper's bodies, from state and from the camera: a few rollouts through the
    CLI, with updates and a run dir."""
    cmd = [
        sys.executable,
        "-m",
        "embody",
        "run",
        "presets/baselines/ppo_torque_walk.yaml",
        "--steps",
        "300",
        "--out",
        str(tmp_path),
        "--no-progress",
        *set_flags(
            "agent.rollout=100", "control.episode_steps=50", "train.eval_every=300", f"observation.type={observation}"
        ),
    ]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "300 env steps, 6 episodes, 3 updates" in done.stdout and "random policy" not in done.stdout
    assert (tmp_path / "ppo_torque_walk" / "seed0" / "DONE").exists()
