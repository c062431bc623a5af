"""The ``train:`` section of a recipe. Plain pydantic: importing it loads neither torch nor TensorBoard, so
``embody validate`` stays light."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class TrainConfig(BaseModel):
    """The ``train:`` section of a recipe."""

    model_config = ConfigDict(extra="forbid")

    steps: int = 1_000_000  # env steps; the last episode runs to its end
    prefill_episodes: int = 40  # random-policy episodes before learning starts (DreamerV2)
    # Replayed steps (batch × length) per env step, DreamerV3's name for the replay ratio. With DreamerV2's
    # 16 × 50 batches, 80 is one update every 10 env steps (see README for the measurement behind it).
    train_ratio: float = Field(80.0, gt=0)
    pretrain_updates: int = 1  # updates right after the prefill
    eval_every: int = 10_000  # env steps between evaluations (greedy policy); 0 = never
    eval_episodes: int = 1
    checkpoint_every: int = 10_000  # env steps between checkpoints; a final one is always written
    log_every: int = 1_000  # env steps between averaged TensorBoard scalars of the update losses
    seed: int = 0
    replay_capacity: int = 1_000_000
    memmap: bool = False  # keep the replay buffer memory-mapped under the run dir instead of in RAM
    save_episodes: bool = True  # write episodes/ep{idx:06d}.npz trajectories
    keep_checkpoints: int = 1
    torch_threads: int = (
        0  # intra-op CPU threads; 0 = torch's default. 1 is fastest for tiny nets on a busy CPU
    )
