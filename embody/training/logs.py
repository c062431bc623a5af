"""A run's logs: metrics.csv (one row per episode), eval.csv, TensorBoard, and the update metrics summed on
the device between log points."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch.utils.tensorboard import SummaryWriter

from embody.analysis.summary import episode_summary
from embody.rundir import RunDir
from embody.training.config import TrainConfig
from embody.training.episode import Episode


class Logs:
    """metrics.csv, eval.csv, TensorBoard, and the update metrics summed on the device between log points."""

    def __init__(self, run: RunDir, purge_step: int | None, dt: float, cfg: TrainConfig) -> None:
        self.run, self.dt, self.save_episodes = run, dt, cfg.save_episodes
        self.metrics, self.evals = CsvLog(run.metrics), CsvLog(run.eval_log)
        self.writer = SummaryWriter(str(run.tb), purge_step=purge_step)
        self.sums: dict[str, torch.Tensor] = {}
        self.n = 0

    def add_update(self, metrics: dict[str, Any]) -> None:
        """Add one update's metrics (numbers or 0-d tensors, on any device) without a host sync."""
        for k, v in metrics.items():
            self.sums[k] = self.sums[k] + v if k in self.sums else torch.as_tensor(v).detach().clone()
        self.n += 1

    def updates(self, step: int) -> None:
        """Write the mean of each update metric since the last call (one host transfer for all of them)."""
        if self.n:
            names = list(self.sums)
            values = torch.stack([self.sums[k].float().cpu() for k in names]).tolist()
            for k, v in zip(names, values, strict=True):
                self.writer.add_scalar(f"train/{k}", v / self.n, step)
        self.sums, self.n = {}, 0

    def episode(self, ep: Episode, step: int, idx: int) -> None:
        """One metrics.csv row, TensorBoard scalars and (optionally) the npz trajectory of an episode."""
        row: dict[str, Any] = {"env_step": step, "episode": idx, "return": ep.total_return}
        row.update(ep.term_sums())
        arrays = ep.arrays(self.dt)
        row.update({k: v for k, v in episode_summary(arrays).items() if k != "return"})
        row["length"] = ep.length
        self.metrics.append(row)
        for k, v in row.items():
            if k not in ("env_step", "episode") and v != "":
                self.writer.add_scalar(f"episode/{k}", float(v), step)
        if self.save_episodes:
            np.savez(self.run.episode(idx), **arrays)

    def evaluation(self, eps: list[Episode], step: int, idx: int) -> None:
        """One eval.csv row: the mean return and length of greedy episodes."""
        ret = float(np.mean([e.total_return for e in eps]))
        length = float(np.mean([e.length for e in eps]))
        self.evals.append({"env_step": step, "episode": idx, "return": ret, "length": length})
        self.writer.add_scalar("eval/return", ret, step)

    def close(self) -> None:
        """Flush and close TensorBoard."""
        self.writer.close()


class CsvLog:
    """Append-only CSV with a header fixed by the first row (or the existing file)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.columns: list[str] | None = None
        if path.exists():
            with path.open() as f:
                header = f.readline().strip()
            self.columns = header.split(",") if header else None

    def append(self, row: dict[str, Any]) -> None:
        """Append one row (writing the header first if the file is new)."""
        new = not self.path.exists() or self.columns is None
        if self.columns is None:
            self.columns = list(row)
        with self.path.open("a", newline="") as f:
            writer = csv.DictWriter(f, self.columns, extrasaction="ignore", restval="")
            if new:
                writer.writeheader()
            writer.writerow(row)
