"""Schedules of the training loop as small objects: every N env steps, and updates owed at a replay ratio."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Every:
    """Due when the counter has passed a multiple of ``n`` since the last check (``n = 0``: never)."""

    n: int
    last: int = 0  # the counter at the last check

    def due(self, step: int) -> bool:
        """True once per multiple of ``n`` in (last, step]."""
        hit = self.n > 0 and step // self.n > self.last // self.n
        self.last = step
        return hit


@dataclass
class Ratio:
    """Updates owed at ``train_ratio`` replayed steps per env step, each update replaying ``batch_steps``.

    Counted from ``start`` (the env step at which learning began), so a resumed run owes exactly what an
    uninterrupted one would: ``floor((step − start) · ratio / batch_steps) − made``."""

    train_ratio: float
    batch_steps: int
    start: int = 0
    made: int = 0  # updates made since ``start`` (pretraining not counted)

    @property
    def updates_per_step(self) -> float:
        """Updates per env step."""
        return self.train_ratio / self.batch_steps

    @property
    def train_every(self) -> int:
        """Env steps per update, rounded (1 when several updates fall on each step)."""
        return max(1, round(1 / self.updates_per_step))

    @property
    def updates_per_train(self) -> int:
        """Updates per training env step, rounded (1 when updates are sparser than the steps)."""
        return max(1, round(self.updates_per_step))

    def owed(self, step: int) -> int:
        """Updates due at env step ``step``; counts them as made."""
        n = int((step - self.start) * self.train_ratio // self.batch_steps) - self.made
        n = max(0, n)
        self.made += n
        return n
