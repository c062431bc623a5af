"""The training loop: prefill, collect with the policy, train every N env steps, evaluate, checkpoint, resume.

Episodes run whole; checkpoints, evaluations and ``metrics.csv`` rows happen at episode boundaries, so a
checkpoint always matches a whole number of metrics rows. Resuming truncates rows written after the last
checkpoint. The loop is written against the EmbodyEnv keys (``reward_terms``, ``diagnostics``) but treats them
as optional, so any TorchRL env with a one-hot action (e.g. ``GymEnv('CartPole-v1')``) trains too.
"""

from __future__ import annotations

import csv
import json
import random
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field
from torch.utils.tensorboard import SummaryWriter
from tqdm import tqdm

from embody.agents.random import RandomAgent
from embody.checkpoint import load_checkpoint, read_rows, save_checkpoint, saved_replay_capacity, write_meta
from embody.episode import Episode, run_episode
from embody.replay import Replay


class TrainConfig(BaseModel):
    """The ``train:`` section of a recipe."""

    model_config = ConfigDict(extra="forbid")

    steps: int = Field(1_000_000, gt=0)  # env steps; the last episode runs to its end
    prefill_episodes: int = Field(40, ge=0)  # random-policy episodes before learning starts (DreamerV2)
    train_every: int | None = Field(None, gt=0)  # env steps per update; None = the agent's own ``train_every``
    updates_per_train: int = Field(1, gt=0)
    pretrain_updates: int = Field(1, ge=0)  # updates right after the prefill
    eval_every: int = Field(10_000, ge=0)  # env steps between evaluations (greedy policy); 0 = never
    eval_episodes: int = Field(1, gt=0)
    checkpoint_every: int = Field(10_000, gt=0)  # env steps between checkpoints; a final one is always written
    log_every: int = Field(1_000, gt=0)  # env steps between averaged TensorBoard scalars of the update losses
    seed: int = Field(0, ge=0)
    replay_capacity: int = Field(1_000_000, gt=0)
    memmap: bool = False  # keep the replay buffer memory-mapped under the run dir instead of in RAM
    save_episodes: bool = True  # write episodes/ep{idx:06d}.npz trajectories
    keep_checkpoints: int = Field(2, ge=1)  # 2: a run falls back to the older one if the newest is damaged
    torch_threads: int = Field(0, ge=0)  # intra-op CPU threads; 0 = torch's default. 1 is fastest for tiny nets on a busy CPU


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


class _CsvLog:
    """Append-only CSV with a header fixed by the first row (or the existing file)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.columns: list[str] | None = None
        if path.exists():
            with path.open() as f:
                header = f.readline().strip()
            self.columns = header.split(",") if header else None

    def append(self, row: dict[str, Any]) -> None:
        new = not self.path.exists() or self.columns is None
        if self.columns is None:
            self.columns = list(row)
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, self.columns, extrasaction="ignore", restval="")
            if new:
                writer.writeheader()
            writer.writerow(row)


def _fresh_run_dir(run_dir: Path) -> None:
    """Remove the outputs of a run that never reached a checkpoint (or is being forced over)."""
    for name in ("metrics.csv", "eval.csv", "tb", "episodes", "checkpoints", "replay_memmap", "DONE",
                 "learning_curve.png"):  # fmt: skip
        p = run_dir / name
        if p.is_dir():
            shutil.rmtree(p)
        elif p.exists():
            p.unlink()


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
    Raises ``embody.cli.UserError`` if the run is finished and ``force`` is false. KeyboardInterrupt saves a
    checkpoint and is re-raised."""
    from embody.errors import UserError

    cfg = train_config
    run_dir = Path(run_dir)
    if (run_dir / "DONE").exists() and not force:
        raise UserError(f"{run_dir} is a finished run; pass --force to overwrite it")
    run_dir.mkdir(parents=True, exist_ok=True)
    ckpt_root = run_dir / "checkpoints"
    resuming = not force and (ckpt_root / "latest").exists()
    if not resuming:
        _fresh_run_dir(run_dir)
    (run_dir / "episodes").mkdir(exist_ok=True)
    resolved = recipe_yaml if recipe_yaml is not None else _yaml(agent_config, cfg)
    if resuming and _changed_beyond_train(run_dir / "recipe.resolved.yaml", resolved):
        raise UserError(f"{run_dir}: the recipe changed (beyond its train section) since the run started; "
                        "pass --force to start over")  # fmt: skip
    (run_dir / "recipe.resolved.yaml").write_text(resolved)

    if cfg.torch_threads:
        torch.set_num_threads(cfg.torch_threads)
    random.seed(cfg.seed)
    np.random.seed(cfg.seed)
    torch.manual_seed(cfg.seed)
    env = env_factory()
    env.set_seed(cfg.seed)
    agent = make_agent(agent_config, env.observation_spec, env.action_spec, device)
    obs_key = "pixels" if "pixels" in env.observation_spec.keys() else "observation"
    num_actions = int(env.action_spec.shape[-1])
    prefill_agent = RandomAgent(env.action_spec)
    train_every = cfg.train_every or int(getattr(agent_config, "train_every", 5))
    batch_size = int(getattr(agent_config, "batch_size", 16))
    capacity = replay_capacity(cfg, saved_replay_capacity(ckpt_root) if resuming else None)
    replay = Replay(capacity, obs_key, num_actions, int(getattr(agent_config, "batch_length", 50)),
                    memmap_dir=run_dir / "replay_memmap" if cfg.memmap else None)  # fmt: skip
    counters = {"env_step": 0, "episode": 0, "updates": 0, "pretrained": False,
                "next_eval": cfg.eval_every, "next_ckpt": cfg.checkpoint_every, "next_log": cfg.log_every}  # fmt: skip
    if resuming:
        counters = load_checkpoint(ckpt_root, agent, replay)
        read_rows(run_dir / "metrics.csv", keep=lambda r: int(r["episode"]) < counters["episode"])
        read_rows(run_dir / "eval.csv", keep=lambda r: int(r["env_step"]) <= counters["env_step"])
        env.set_seed(cfg.seed + counters["episode"])  # env RNGs cannot be checkpointed in general; reseed
    else:
        write_meta(run_dir / "meta.json", device=device)
    metrics_log, eval_log = _CsvLog(run_dir / "metrics.csv"), _CsvLog(run_dir / "eval.csv")
    writer = SummaryWriter(str(run_dir / "tb"), purge_step=counters["env_step"] if resuming else None)
    dt = float(getattr(env, "control_dt", 1.0))
    eval_env: list[Any] = []
    sums: dict[str, float] = {}
    n_updates = [0]
    pbar = tqdm(total=cfg.steps, initial=counters["env_step"], unit="step", disable=not progress,
                dynamic_ncols=True, desc=run_dir.name)  # fmt: skip

    def do_update() -> None:
        for _ in range(cfg.updates_per_train):
            for k, v in agent.update(replay.sample(batch_size)).items():
                sums[k] = sums.get(k, 0.0) + v
            n_updates[0] += 1
            counters["updates"] += 1

    def on_step() -> None:
        counters["env_step"] += 1
        pbar.update(1)
        if counters["pretrained"] and counters["env_step"] % train_every == 0:
            do_update()
        if counters["env_step"] >= counters["next_log"]:
            if n_updates[0]:
                for k, v in sums.items():
                    writer.add_scalar(f"train/{k}", v / n_updates[0], counters["env_step"])
            sums.clear()
            n_updates[0] = 0
            counters["next_log"] += cfg.log_every

    def checkpoint() -> None:
        save_checkpoint(ckpt_root, agent, replay, counters, keep=cfg.keep_checkpoints)
        writer.flush()

    start_time, start_step = time.time(), counters["env_step"]
    try:
        while counters["env_step"] < cfg.steps:
            prefill = counters["episode"] < cfg.prefill_episodes
            if not prefill and not counters["pretrained"] and len(replay) >= replay.slice_len:
                counters["pretrained"] = True
                for _ in range(cfg.pretrain_updates):
                    do_update()
            ep = run_episode(env, prefill_agent if prefill else agent, obs_key, explore=True, on_step=on_step)
            replay.add_episode(*ep.replay_rows())
            _log_episode(ep, counters, metrics_log, writer, run_dir, cfg.save_episodes, dt)
            counters["episode"] += 1
            pbar.set_postfix(ret=f"{ep.total_return:.1f}", ep=counters["episode"], refresh=False)
            if cfg.eval_every and counters["env_step"] >= counters["next_eval"]:
                counters["next_eval"] += cfg.eval_every
                if counters["pretrained"]:
                    _evaluate(env_factory, eval_env, agent, obs_key, cfg, counters, eval_log, writer)
            if counters["env_step"] >= counters["next_ckpt"]:
                counters["next_ckpt"] += cfg.checkpoint_every
                checkpoint()
    except KeyboardInterrupt:
        checkpoint()  # the partial episode is dropped: it has no metrics row and is not in the replay
        pbar.close()
        writer.close()
        plot_learning_curve(run_dir)
        raise
    checkpoint()
    pbar.close()
    writer.close()
    plot_learning_curve(run_dir)
    elapsed = time.time() - start_time
    summary = {**counters, "seconds": elapsed, "steps_per_second": (counters["env_step"] - start_step) / elapsed}
    (run_dir / "DONE").write_text(json.dumps(summary, indent=2))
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


def _log_episode(
    ep: Episode, counters: dict[str, Any], log: _CsvLog, writer: SummaryWriter, run_dir: Path, save: bool, dt: float
) -> None:
    """One metrics.csv row, TensorBoard scalars and (optionally) the npz trajectory of a finished episode."""
    step, idx = counters["env_step"], counters["episode"]
    row = {"env_step": step, "episode": idx, "return": ep.total_return}
    for name, value in ep.term_sums().items():
        row[name] = value
    row.update(ep.summary())
    row["length"] = ep.length
    log.append(row)
    for k, v in row.items():
        if k not in ("env_step", "episode") and v != "":
            writer.add_scalar(f"episode/{k}", float(v), step)
    if save:
        np.savez(run_dir / "episodes" / f"ep{idx:06d}.npz", **ep.arrays(dt))


def _evaluate(
    env_factory: Callable[[], Any], holder: list[Any], agent: Any, obs_key: str, cfg: TrainConfig,
    counters: dict[str, Any], log: _CsvLog, writer: SummaryWriter,
) -> None:  # fmt: skip
    """Greedy-policy episodes on a separate env; one eval.csv row with the mean return and length."""
    if not holder:
        holder.append(env_factory())
        holder[0].set_seed(cfg.seed + 10_000)
    eps = [run_episode(holder[0], agent, obs_key, explore=False) for _ in range(cfg.eval_episodes)]
    ret = float(np.mean([e.total_return for e in eps]))
    length = float(np.mean([e.length for e in eps]))
    log.append({"env_step": counters["env_step"], "episode": counters["episode"], "return": ret, "length": length})
    writer.add_scalar("eval/return", ret, counters["env_step"])


def plot_learning_curve(run_dir: str | Path) -> Path | None:
    """Write ``learning_curve.png``: episode returns (and their running mean, and eval returns) vs env step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    rows = read_rows(run_dir / "metrics.csv")
    if not rows:
        return None
    steps = np.array([float(r["env_step"]) for r in rows])
    rets = np.array([float(r["return"]) for r in rows])
    window = max(1, min(10, len(rets)))
    smooth = np.convolve(rets, np.ones(window) / window, mode="valid")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(steps, rets, ".", alpha=0.35, label="episode return")
    ax.plot(steps[window - 1 :], smooth, label=f"mean of last {window}")
    evals = read_rows(run_dir / "eval.csv")
    if evals:
        ax.plot([float(r["env_step"]) for r in evals], [float(r["return"]) for r in evals], "o-", label="eval")
    ax.set_xlabel("env step")
    ax.set_ylabel("return")
    ax.set_title(run_dir.parent.name + "/" + run_dir.name)
    ax.legend()
    fig.tight_layout()
    out = run_dir / "learning_curve.png"
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out
