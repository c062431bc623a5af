"""The replay buffer: a TorchRL ``TensorDictReplayBuffer`` with a ``SliceSampler`` of length-T sequences.

One row per env step, in DreamerV2's layout: the observation reached at step t (pixels stay uint8, one frame per
row, never stacked), the action index taken *before* it, the reward received on arriving, ``is_first`` (the row
after a reset; action and reward are 0 there) and ``is_terminal``. The loop writes each step as it happens, so
the episode being collected is sampled like the finished ones. Sequences may cross episode boundaries:
``is_first`` resets the RSSM state there, and the first row of every sampled slice is marked ``is_first`` too
(as in DreamerV2), since the slice starts from the zero state whatever came before it.

The sampler's trajectory key is the buffer *lap* (write index // capacity), so that a slice never straddles
the write cursor of the circular storage, where old and new data meet.
"""

from __future__ import annotations

import json
from pathlib import Path

import torch
import torch.nn.functional as F
from tensordict import TensorDict
from torch import Tensor
from torchrl.data import LazyMemmapStorage, LazyTensorStorage, SliceSampler, TensorDictReplayBuffer


class Replay:
    """Sequence replay for DreamerV2: ``add`` rows (one step or many), ``sample`` (B, T) batches."""

    def __init__(
        self,
        capacity: int,
        obs_key: str,
        num_actions: int,
        slice_len: int = 50,
        memmap_dir: str | Path | None = None,
    ) -> None:
        self.capacity, self.obs_key, self.num_actions, self.slice_len = (
            capacity,
            obs_key,
            num_actions,
            slice_len,
        )
        storage = (
            LazyMemmapStorage(capacity, scratch_dir=str(memmap_dir), existsok=True)
            if memmap_dir is not None
            else LazyTensorStorage(capacity)
        )
        self.sampler = SliceSampler(slice_len=slice_len, traj_key="lap", strict_length=True)
        self.buffer = TensorDictReplayBuffer(storage=storage, sampler=self.sampler)
        self.count = 0  # rows ever written; the next row's lap is count // capacity

    def __len__(self) -> int:
        return len(self.buffer)

    def add(self, obs: Tensor, action: Tensor, reward: Tensor, is_first: Tensor, is_terminal: Tensor) -> None:
        """Append T rows (T = 1 for one env step): obs (T, *obs_shape), action index, reward, is_first and
        is_terminal (T,) each."""
        T = obs.shape[0]
        lap = (torch.arange(self.count, self.count + T) // self.capacity).to(torch.int32)
        rows = TensorDict(
            {
                self.obs_key: obs,
                "action": action.to(torch.int16),
                "reward": reward.to(torch.float32),
                "is_first": is_first.to(torch.bool),
                "is_terminal": is_terminal.to(torch.bool),
                "lap": lap,
            },
            batch_size=[T],
        )
        # Split at the lap boundary so each extend writes one contiguous run.
        start = 0
        while start < T:
            room = self.capacity - (self.count % self.capacity)
            stop = min(T, start + room)
            self.buffer.extend(rows[start:stop])
            self.count += stop - start
            start = stop

    def sample(self, batch_size: int) -> TensorDict:
        """A (B, T) batch of contiguous sequences with a one-hot float ``action`` (A,) and (1,) scalars."""
        T = self.slice_len
        flat = self.buffer.sample(batch_size * T)
        td = TensorDict(
            {
                self.obs_key: flat[self.obs_key],
                "action": F.one_hot(flat["action"].long(), self.num_actions).float(),
                "reward": flat["reward"].unsqueeze(-1),
                "is_first": flat["is_first"].unsqueeze(-1),
                "is_terminal": flat["is_terminal"].unsqueeze(-1),
            },
            batch_size=[batch_size * T],
        )
        td = td.reshape(batch_size, T)
        td["is_first"][:, 0] = True  # every slice starts from the zero state
        return td

    def latest(self, n: int) -> TensorDict:
        """The last ``n`` rows written, oldest first, as stored (action indices, (n,) scalars)."""
        if n > min(self.count, self.capacity):
            raise ValueError(f"the replay holds {min(self.count, self.capacity)} rows, fewer than {n}")
        idx = (torch.arange(self.count - n, self.count) % self.capacity).tolist()
        return self.buffer.storage[idx]

    def dumps(self, path: str | Path) -> None:
        """Write the buffer (storage, sampler, writer) and the row count to the directory ``path``."""
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        self.buffer.dumps(path / "buffer")
        (path / "replay.json").write_text(json.dumps({"count": self.count, "capacity": self.capacity}))

    def loads(self, path: str | Path) -> None:
        """Restore what ``dumps`` wrote."""
        path = Path(path)
        meta = json.loads((path / "replay.json").read_text())
        if meta["capacity"] != self.capacity:
            raise ValueError(f"checkpointed replay capacity {meta['capacity']} != configured {self.capacity}")
        self.buffer.loads(path / "buffer")
        self.count = int(meta["count"])
