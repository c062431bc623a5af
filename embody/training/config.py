"""The ``train:`` section of a recipe. Plain pydantic: importing it loads neither torch nor TensorBoard, so
``embody validate`` stays light."""

from __future__ import annotations

from pydantic import Field

from embody.config import StrictModel


class TrainConfig(StrictModel):
    """The ``train:`` section of a recipe."""

    steps: int = Field(1_000_000, gt=0)  # env steps; the last episode runs to its end
    prefill_episodes: int = Field(40, ge=0)  # random-policy episodes before learning starts (DreamerV2)
    # Replayed steps (batch × length) per env step, DreamerV3's name for the replay ratio; the loop derives
    # how many updates fall on each env step. With DreamerV2's 16 × 50 batches, 80 is one update every 10 env
    # steps: on CartPole it learned better than 160 (one every 5), and it fits a 100k-step run on one core.
    train_ratio: float = Field(80.0, gt=0)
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
    torch_threads: int = Field(0, ge=0)  # intra-op threads; 0 = torch's default. 1 is fastest for tiny nets
