"""Per-dimension standardisation of a state-vector observation, from the running statistics of the training
batches (Chan et al.'s parallel update of the mean and variance).

DreamerV2's decoder loss is a unit-variance Gaussian NLL on the raw vector, so a dimension that varies by 0.05
(CartPole's pole angle, in radians) weighs 400 × less than one that varies by 1, and the world model learns to
ignore it. Standardised, every dimension costs the same per standard deviation. The statistics are buffers:
they are checkpointed with the weights, and a resumed run goes on from them.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn

MIN_VAR = 1e-4  # a dimension that has (almost) never moved is scaled by at most 100


class RunningNorm(nn.Module):
    """(x − mean) / std per dimension; the identity until ``update`` has seen data."""

    def __init__(self, size: int) -> None:
        super().__init__()
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))
        self.register_buffer("mean", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("m2", torch.zeros(size, dtype=torch.float64))  # sum of squared deviations
        self.register_buffer("shift", torch.zeros(size))  # float32 copies that ``forward`` reads
        self.register_buffer("scale", torch.ones(size))

    @torch.no_grad()
    def update(self, x: Tensor) -> None:
        """Fold the rows of x (..., size) into the statistics."""
        x = x.reshape(-1, x.shape[-1]).double()
        n, mean = x.shape[0], x.mean(0)
        total = self.count + n
        delta = mean - self.mean
        self.m2 += ((x - mean) ** 2).sum(0) + delta**2 * self.count * n / total
        self.mean += delta * n / total
        self.count.copy_(total)
        self.shift.copy_(self.mean.float())
        self.scale.copy_((self.m2 / total).clamp(min=MIN_VAR).sqrt().float())

    def forward(self, x: Tensor) -> Tensor:
        """Standardise x (..., size) with the statistics so far."""
        return (x.float() - self.shift) / self.scale
