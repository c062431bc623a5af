"""The training loop: prefill, collect with the policy, update at the replay ratio, evaluate, checkpoint, resume.

Each env step's replay row is written as it happens, so updates sample the episode being collected like the
finished ones. Evaluations, checkpoints and ``metrics.csv`` rows happen at episode boundaries, so a checkpoint
always matches a whole number of metrics rows; resuming truncates rows written after the last checkpoint, and
the replay rows of an episode cut short by a crash are not in the checkpoint, so they are simply gone. Ctrl-C
logs the partial episode as a truncated one and takes the same finish path as a finished run, without
``DONE``. The loop is written against the EmbodyEnv keys (``reward_terms``, ``diagnostics``) but treats them
as optional, so any TorchRL env with a one-hot action (e.g. ``GymEnv('CartPole-v1')``) trains too.

An agent declares ``sequence_shape``: the (batch size, sequence length) of its update batches, or None if it
does not learn (``embody.agents.base.Agent``).
"""

from __future__ import annotations

import json
import random
import shutil
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from embody.agents.random import RandomAgent
from embody.envs.keys import observation_key
from embody.errors import UserError
from embody.rundir import RunDir
from embody.training.checkpoint import (
    load_checkpoint,
    read_rows,
    save_checkpoint,
    saved_replay_capacity,
    write_meta,
)
from embody.training.config import TrainConfig
from embody.training.episode import Episode, play, run_episode
from embody.training.interrupt import clear_stop, signals_deferred, stop_requested
from embody.training.logs import Logs
from embody.training.replay import Replay
from embody.training.schedule import Every, Ratio

__all__ = ["TrainConfig", "make_agent", "train"]


def make_agent(agent_config: Any, observation_spec: Any, action_spec: Any, device: str) -> Any:
    """Build the agent through the registry, so that plugin agents work like the built-in ones."""
    from embody.registry import registry

    factory = registry().get("agent", agent_config.type).factory
    return factory(agent_config, observation_spec, action_spec, device)


def replay_capacity(cfg: TrainConfig, saved: int | None) -> int:
    """Rows to allocate: a resumed run keeps its buffer's; a new one needs no more than its budget can fill.

    A run of N steps writes N rows plus one reset row per episode; 1.25 N + 1000 covers episodes of four steps
    or more on average, and the ring buffer drops the oldest rows if a run writes more."""
    return saved if saved is not None else min(cfg.replay_capacity, cfg.steps + cfg.steps // 4 + 1000)


def train(
    env_factory: Callable[[], Any],
    agent_config: Any,
    train_config: TrainConfig,
    run_dir: str | Path,
    *,
    device: str = "cpu",
    recipe_yaml: str | None = None,
    force: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Train (or resume) one run in ``run_dir`` and return the final counters.

    ``env_factory()`` builds a TorchRL env (called once for training and once, lazily, for evaluation).
    Raises ``UserError`` if the run is finished and ``force`` is false. KeyboardInterrupt saves a checkpoint
    and is re-raised."""
    cfg, run = train_config, RunDir(Path(run_dir))
    resuming = _prepare_run_dir(run, agent_config, cfg, recipe_yaml, force)
    _seed(cfg)
    env = env_factory()
    env.set_seed(cfg.seed)
    agent = make_agent(agent_config, env.observation_spec, env.action_spec, device)
    loop = _Run(env_factory, env, agent, cfg, run, resuming, progress)
    write_meta(run.meta, resume=resuming, device=device, agent=agent.resolved())
    interrupted = False
    clear_stop()
    try:
        while loop.counters["env_step"] < cfg.steps:
            loop.collect_episode()
    except KeyboardInterrupt:
        interrupted = True
    summary = loop.finish(complete=not interrupted)
    if interrupted:
        raise KeyboardInterrupt
    return summary


def _prepare_run_dir(run: RunDir, agent_config: Any, cfg: TrainConfig, yaml_text: str | None, force: bool) -> bool:
    """Refuse a finished run, clear a fresh one, store the resolved recipe; True when resuming."""
    if run.is_finished() and not force:
        raise UserError(f"{run.path} is a finished run; pass --force to overwrite it")
    run.path.mkdir(parents=True, exist_ok=True)
    resuming = not force and (run.checkpoints / "latest").exists()
    if not resuming:
        for p in run.training_outputs():
            shutil.rmtree(p) if p.is_dir() else p.unlink(missing_ok=True)
    run.episodes.mkdir(exist_ok=True)
    resolved = yaml_text if yaml_text is not None else _yaml(agent_config, cfg)
    if resuming and _changed_beyond_train(run.recipe, resolved):
        raise UserError(
            f"{run.path}: the recipe changed (beyond its train section) since the run started; "
            "pass --force to start over"
        )
    run.recipe.write_text(resolved)
    return resuming


def _seed(cfg: TrainConfig) -> None:
    if cfg.torch_threads:
        torch.set_num_threads(cfg.torch_threads)
    random.seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.manual_seed(cfg.seed)


class _Run:
    """One run's state: env, agent, replay, counters, schedules and logs; the loop's steps are its methods."""

    def __init__(
        self,
        env_factory: Callable[[], Any],
        env: Any,
        agent: Any,
        cfg: TrainConfig,
        run: RunDir,
        resuming: bool,
        progress: bool,
    ) -> None:
        self.env_factory, self.env, self.agent, self.cfg, self.run = env_factory, env, agent, cfg, run
        self.obs_key = observation_key(env.observation_spec)
        self.prefill_agent = RandomAgent(env.action_spec)
        self.eval_env: Any = None
        self.current: Episode | None = None  # the episode being collected
        self.batch_size, length = agent.sequence_shape or (1, 1)
        capacity = replay_capacity(cfg, saved_replay_capacity(run.checkpoints) if resuming else None)
        self.replay = Replay(
            capacity,
            self.obs_key,
            int(env.action_spec.shape[-1]),
            length,
            memmap_dir=run.path / "replay_memmap" if cfg.memmap else None,
        )
        # train_seconds: the training time summed over the run's segments (a resumed run's gap is not counted)
        self.counters: dict[str, Any] = {
            "env_step": 0,
            "episode": 0,
            "updates": 0,
            "learn_start": None,
            "train_seconds": 0.0,
        }
        if resuming:
            self.counters.update(load_checkpoint(run.checkpoints, agent, self.replay))
            read_rows(run.metrics, keep=lambda r: int(r["episode"]) < self.counters["episode"])
            read_rows(run.eval_log, keep=lambda r: int(r["env_step"]) <= self.counters["env_step"])
        step, start = self.counters["env_step"], self.counters["learn_start"]
        self.ratio = Ratio(cfg.train_ratio, self.batch_size * length, start=start or 0)
        self.ratio.owed(step if start is not None else 0)  # a resumed run owes nothing for the steps it did
        self.eval_every, self.ckpt_every = Every(cfg.eval_every, step), Every(cfg.checkpoint_every, step)
        self.log_every = Every(cfg.log_every, step)
        self.logs = Logs(run, step if resuming else None, float(getattr(env, "control_dt", 1.0)), cfg)
        self.pbar = tqdm(
            total=cfg.steps, initial=step, unit="step", disable=not progress, dynamic_ncols=True, desc=run.path.name
        )
        self.start_time, self.start_step = time.time(), step
        self.start_seconds = float(self.counters["train_seconds"])  # 0 when resuming an older checkpoint

    @property
    def learning(self) -> bool:
        """Whether learning has started (after the prefill, once a whole slice is stored)."""
        return self.counters["learn_start"] is not None

    @property
    def prefill_episodes(self) -> int:
        """Random-policy episodes before the agent acts: none for an on-policy agent, which learns from its own
        rollouts only."""
        return 0 if self.agent.rollout else self.cfg.prefill_episodes

    def collect_episode(self) -> None:
        """One episode, each step's row into the replay as it happens; then evaluate and checkpoint if due."""
        prefill = self.counters["episode"] < self.prefill_episodes
        self.current = Episode()
        # Each episode's env seed follows from its index, since env RNGs cannot be checkpointed in general: a
        # resumed run meets the same episodes as an uninterrupted one.
        self.env.set_seed(self.cfg.seed + self.counters["episode"])
        for row in play(self.env, self.prefill_agent if prefill else self.agent, self.obs_key, self.current):
            self.replay.add(*row.batch())
            if not row.is_first:
                self._env_step(prefill)
        self._end_episode()
        if self.eval_every.due(self.counters["env_step"]) and self.learning:
            self._evaluate()
        if self.ckpt_every.due(self.counters["env_step"]):
            self._checkpoint()

    def _env_step(self, prefill: bool) -> None:
        """Count one env step; start learning when due, make the updates the ratio owes, log if due."""
        if stop_requested():
            raise KeyboardInterrupt
        c = self.counters
        c["env_step"] += 1
        self.pbar.update(1)
        if not (prefill or self.learning) and self.agent.sequence_shape and len(self.replay) >= self.replay.slice_len:
            c["learn_start"] = self.ratio.start = c["env_step"]
            for _ in range(self.cfg.pretrain_updates):
                self._update()
        rollout = self.agent.rollout
        if rollout and not prefill:
            # A rollout's rows run from the observation its first action saw (the reset row, the first time)
            # to the newest, reset rows included; the first one starts after the prefill.
            c.setdefault("rollout_start", c["env_step"] - 1)
            c.setdefault("rollout_row", self.replay.count - 2)
            if (c["env_step"] - c["rollout_start"]) % rollout == 0:
                c["learn_start"] = c["learn_start"] or c["env_step"]
                rows = self.replay.latest(self.replay.count - c["rollout_row"])
                self.logs.add_update(self.agent.update(rows))
                c["updates"] += 1
                c["rollout_row"] = self.replay.count - 1
        elif self.learning and self.agent.sequence_shape:
            for _ in range(self.ratio.owed(c["env_step"])):
                self._update()
        if self.log_every.due(c["env_step"]):
            self.logs.updates(c["env_step"])

    def _update(self) -> None:
        self.logs.add_update(self.agent.update(self.replay.sample(self.batch_size)))
        self.counters["updates"] += 1

    def _end_episode(self) -> None:
        with signals_deferred():  # an episode's metrics row and its counter change together
            ep, self.current = self.current, None
            assert ep is not None
            self.logs.episode(ep, self.counters["env_step"], self.counters["episode"])
            self.counters["episode"] += 1
        self.pbar.set_postfix(ret=f"{ep.total_return:.1f}", ep=self.counters["episode"], refresh=False)

    def _evaluate(self) -> None:
        """Greedy-policy episodes on a separate env; one eval.csv row with the mean return and length."""
        if self.eval_env is None:
            self.eval_env = self.env_factory()
        self.eval_env.set_seed(self.cfg.seed + 10_000 + self.counters["env_step"])  # the same after a resume
        eps = [
            run_episode(self.eval_env, self.agent, self.obs_key, explore=False) for _ in range(self.cfg.eval_episodes)
        ]
        self.logs.evaluation(eps, self.counters["env_step"], self.counters["episode"])

    def _checkpoint(self) -> None:
        self.counters["train_seconds"] = self.start_seconds + time.time() - self.start_time
        save_checkpoint(self.run.checkpoints, self.agent, self.replay, self.counters, keep=self.cfg.keep_checkpoints)
        self.logs.writer.flush()

    def finish(self, complete: bool) -> dict[str, Any]:
        """The one finish path: log a partial episode, checkpoint, close the logs; ``DONE`` if complete."""
        if self.current is not None and self.current.length:
            self._end_episode()  # interrupted: its steps are in the replay and the counters, so it gets its row
        self._checkpoint()
        self.pbar.close()
        self.logs.close()
        elapsed = time.time() - self.start_time  # this segment's
        steps = self.counters["env_step"] - self.start_step
        summary = {
            **self.counters,
            "prefill_episodes": min(self.counters["episode"], self.prefill_episodes),
            "seconds": elapsed,
            "steps_per_second": steps / max(elapsed, 1e-9),
        }
        if complete:
            self.run.done.write_text(json.dumps(summary, indent=2))
        if complete and self.agent.sequence_shape and not self.learning:
            c = self.counters
            print(
                f"warning: {self.run.path}: no update was made: the budget of {self.cfg.steps} env steps ended "
                f"inside the prefill (train.prefill_episodes={self.cfg.prefill_episodes} random-policy "
                f"episodes; {c['episode']} episodes, {c['env_step']} env steps were played). Raise the "
                "budget (--steps) or lower train.prefill_episodes.",
                file=sys.stderr,
            )
        return summary


def _changed_beyond_train(path: Path, new_yaml: str) -> bool:
    """Whether a resumed run's recipe differs from the stored one outside ``train`` (which may grow steps)."""
    import yaml

    if not path.exists():
        return False
    old, new = yaml.safe_load(path.read_text()) or {}, yaml.safe_load(new_yaml) or {}
    old.pop("train", None), new.pop("train", None)
    return old != new


def _yaml(agent_config: Any, train_config: TrainConfig) -> str:
    import yaml

    return yaml.safe_dump({"agent": agent_config.model_dump(), "train": train_config.model_dump()}, sort_keys=False)
