"""Replay buffer: contiguous (B, T) slices from a SliceSampler, never across the write cursor; uint8 frames."""

from __future__ import annotations

from pathlib import Path

import torch

from embody.training.replay import Replay


def _fill(replay: Replay, episodes: int, length: int, start: int = 0) -> int:
    t = start
    for _ in range(episodes):
        idx = torch.arange(t, t + length)
        obs = idx.to(torch.float32).unsqueeze(-1).repeat(1, 3)  # the observation is the global step index
        replay.add(obs, idx % 2, idx.float(), torch.arange(length) == 0, torch.arange(length) == length - 1)
        t += length
    return t


def test_slices_are_contiguous_in_time() -> None:
    replay = Replay(1000, "observation", 2, slice_len=8)
    _fill(replay, 20, 7)  # episodes shorter than a slice: slices cross episode starts, marked by is_first
    batch = replay.sample(16)
    assert batch.batch_size == (16, 8)
    steps = batch["observation"][..., 0]
    assert torch.equal(steps[:, 1:] - steps[:, :-1], torch.ones(16, 7))
    assert batch["action"].shape == (16, 8, 2) and torch.all(batch["action"].sum(-1) == 1)
    # is_first where an episode starts, and on the first row of every slice (it starts from the zero state)
    expected = steps % 7 == 0
    expected[:, 0] = True
    assert torch.equal(batch["is_first"][..., 0], expected)
    assert not torch.all(steps[:, 0] % 7 == 0)  # some slices do start mid-episode, so the marking is real


def test_slices_never_straddle_the_write_cursor(tmp_path: Path) -> None:
    replay = Replay(100, "observation", 2, slice_len=10)
    total = _fill(replay, 13, 11)  # 143 rows into 100: the cursor sits at row 43
    assert len(replay) == 100 and replay.count == total
    for _ in range(20):
        steps = replay.sample(8)["observation"][..., 0]
        assert torch.equal(steps[:, 1:] - steps[:, :-1], torch.ones(8, 9))
        assert steps.min() >= total - 100
    replay.dumps(tmp_path / "rb")
    other = Replay(100, "observation", 2, slice_len=10)
    other.loads(tmp_path / "rb")
    assert other.count == total and torch.equal(
        other.buffer.storage[:]["observation"], replay.buffer.storage[:]["observation"]
    )


def test_a_row_is_sampleable_as_soon_as_it_is_written() -> None:
    replay = Replay(1000, "observation", 2, slice_len=4)
    for t in range(6):  # one ongoing episode, written a step at a time as the loop does
        replay.add(
            torch.full((1, 3), float(t)),
            torch.tensor([t % 2]),
            torch.tensor([0.0]),
            torch.tensor([t == 0]),
            torch.tensor([False]),
        )
    seen = {int(s) for _ in range(20) for s in replay.sample(8)["observation"][..., 0].flatten()}
    assert seen == set(range(6))  # the newest row (step 5) is in some slice before the episode has ended


def test_pixels_are_stored_as_uint8_one_frame_per_step() -> None:
    replay = Replay(50, "pixels", 24, slice_len=5)
    frames = torch.randint(0, 255, (12, 1, 64, 64), dtype=torch.uint8)
    replay.add(
        frames,
        torch.zeros(12, dtype=torch.long),
        torch.zeros(12),
        torch.arange(12) == 0,
        torch.zeros(12, dtype=torch.bool),
    )
    stored = replay.buffer.storage[:12]
    assert stored["pixels"].dtype == torch.uint8 and stored["pixels"].shape == (12, 1, 64, 64)
    assert torch.equal(stored["pixels"], frames)
    per_step = sum(v.element_size() * v[0].numel() for v in stored.values(include_nested=True, leaves_only=True))
    assert per_step < 4200  # 4096 pixel bytes plus a few for action, reward and flags


def test_memmap_storage_round_trips(tmp_path: Path) -> None:
    replay = Replay(64, "observation", 2, slice_len=4, memmap_dir=tmp_path / "scratch")
    total = _fill(replay, 5, 9)
    replay.dumps(tmp_path / "ckpt")
    other = Replay(64, "observation", 2, slice_len=4, memmap_dir=tmp_path / "scratch2")
    other.loads(tmp_path / "ckpt")
    assert other.count == total == len(other)
    assert torch.equal(other.buffer.storage[:]["observation"], replay.buffer.storage[:]["observation"])
    steps = other.sample(4)["observation"][..., 0]
    assert torch.equal(steps[:, 1:] - steps[:, :-1], torch.ones(4, 3))
