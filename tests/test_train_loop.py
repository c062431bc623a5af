"""The training loop's schedules and fresh data, with a counting agent standing in for DreamerV2."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Composite, OneHot, Unbounded
from torchrl.envs import EnvBase

from embody.agents.base import Agent
from embody.training.config import TrainConfig
from embody.training.schedule import Every, Ratio


class CounterEnv(EnvBase):
    """Observation = the step index within the episode; episodes last ``length`` steps; two actions."""

    def __init__(self, length: int) -> None:
        super().__init__(batch_size=torch.Size([]))
        self.length, self.t = length, 0
        self.observation_spec = Composite(observation=Unbounded(shape=(1,)))
        self.action_spec = OneHot(2)
        self.reward_spec = Unbounded(shape=(1,))

    def _reset(self, td: TensorDict | None = None) -> TensorDict:
        self.t = 0
        return TensorDict(
            {
                "observation": torch.zeros(1),
                "done": torch.zeros(1, dtype=torch.bool),
                "terminated": torch.zeros(1, dtype=torch.bool),
            },
            [],
        )

    def _step(self, td: TensorDict) -> TensorDict:
        self.t += 1
        done = torch.tensor([self.t >= self.length])
        return TensorDict(
            {
                "observation": torch.tensor([float(self.t)]),
                "reward": torch.ones(1),
                "done": done,
                "terminated": torch.zeros(1, dtype=torch.bool),
            },
            [],
        )

    def _set_seed(self, seed: int | None) -> None:
        pass


class CountingAgent(Agent):
    """Acts at random and records every update batch (B, T) = (2, 5)."""

    sequence_shape = (2, 5)

    def __init__(self) -> None:
        self.batches: list[TensorDict] = []
        self.steps_at_update: list[int] = []
        self.acted = 0

    def act(self, obs: torch.Tensor, explore: bool = True) -> torch.Tensor:
        self.acted += 1
        return torch.nn.functional.one_hot(torch.randint(2, ()), 2).float()

    def update(self, batch: TensorDict) -> dict[str, torch.Tensor]:
        self.batches.append(batch)
        self.steps_at_update.append(self.acted)
        return {"loss": torch.tensor(float(len(self.batches)))}

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        pass


def _train(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, env_length: int, **cfg: Any) -> tuple[CountingAgent, dict]:
    from embody.agents.random import RandomConfig
    from embody.training import loop

    agent = CountingAgent()
    monkeypatch.setattr(loop, "make_agent", lambda *args: agent)
    config = TrainConfig(
        **{"eval_every": 0, "checkpoint_every": 10**9, "log_every": 50, "seed": 0, "save_episodes": False, **cfg}
    )
    summary = loop.train(lambda: CounterEnv(env_length), RandomConfig(), config, tmp_path / "run", progress=False)
    return agent, summary


def test_the_ratio_gives_the_right_number_of_updates_over_a_run(tmp_path: Path, monkeypatch) -> None:
    # 2 prefill episodes of 30 steps; learning starts at step 61; each update replays 2 × 5 = 10 steps.
    agent, summary = _train(
        tmp_path, monkeypatch, 30, steps=300, prefill_episodes=2, train_ratio=3.0, pretrain_updates=7
    )
    assert summary["env_step"] == 300 and summary["learn_start"] == 61
    assert summary["updates"] == len(agent.batches) == 7 + math.floor((300 - 61) * 3 / 10)  # 7 + 71 = 78
    with (tmp_path / "run" / "metrics.csv").open() as f:
        assert [int(r["length"]) for r in csv.DictReader(f)] == [30] * 10


def test_a_budget_that_ends_inside_the_prefill_warns_and_names_it(tmp_path: Path, monkeypatch, capsys) -> None:
    # 3 prefill episodes of 30 steps are 90 env steps: a budget of 50 ends with no update, one of 120 does not.
    agent, summary = _train(tmp_path, monkeypatch, 30, steps=50, prefill_episodes=3)
    assert summary["updates"] == len(agent.batches) == 0 and summary["env_step"] == 60  # episodes run to their end
    err = capsys.readouterr().err
    assert "no update was made" in err and "train.prefill_episodes=3" in err and "60 env steps" in err
    agent, summary = _train(tmp_path / "second", monkeypatch, 30, steps=120, prefill_episodes=3)
    assert summary["updates"] > 0 and "no update" not in capsys.readouterr().err


def test_derived_train_every_and_updates_per_train() -> None:
    # DreamerV2's 16 × 50 batches: 800 replayed steps per update
    assert (Ratio(80, 800).train_every, Ratio(80, 800).updates_per_train) == (10, 1)
    assert (Ratio(160, 800).train_every, Ratio(1600, 800).updates_per_train) == (5, 2)
    r = Ratio(3.0, 10, start=61)
    # floor(0.3·(s − 61)) in total: 0, 0 (0.9), 1 (1.2), 3 (3.0), 71 (71.7); each call owes the rest
    assert [r.owed(s) for s in (61, 64, 65, 71, 300)] == [0, 0, 1, 2, 68]
    assert r.made == 71


def test_every_fires_once_per_multiple_and_never_for_zero() -> None:
    e = Every(100, last=150)  # as on resume at step 150
    assert [e.due(s) for s in (180, 199, 200, 230, 420)] == [False, False, True, False, True]
    assert not any(Every(0).due(s) for s in range(1, 500, 37))


def test_updates_sample_the_episode_being_collected(tmp_path: Path, monkeypatch) -> None:
    # One 400-step episode and no prefill: every update happens before any episode has ended.
    agent, summary = _train(
        tmp_path, monkeypatch, 400, steps=400, prefill_episodes=0, train_ratio=5.0, pretrain_updates=1
    )
    assert summary["episode"] == 1 and len(agent.batches) > 100
    newest = [int(b["observation"].max()) for b in agent.batches]
    assert all(n <= s for n, s in zip(newest, agent.steps_at_update, strict=True))  # nothing from the future
    fresh = sum(s - n < 10 for n, s in zip(newest, agent.steps_at_update, strict=True))
    assert fresh >= 10  # many updates saw one of the 10 steps just taken, in an episode that has not ended
    assert all(bool(b["is_first"][:, 0].all()) for b in agent.batches)


def test_an_interrupt_inside_an_episode_s_bookkeeping_waits_for_it_to_end() -> None:
    """Ctrl-C between an episode's metrics row and its counter would leave one more row than the checkpoint
    counts; the loop holds the signal until both are written, then raises it."""
    import os
    import signal

    import pytest

    from embody.training.interrupt import signals_deferred

    reached = []
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            reached.append("after the signal")
    assert reached == ["after the signal"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
