"""DreamerV2's networks: dense ELU MLPs, the convolutional encoder and decoder, and the layer-normalised GRU."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from embody.agents.dreamerv2.heads import Float32Linear


def mlp(inp: int, out: int, units: int, layers: int) -> nn.Sequential:
    """A DreamerV2 MLP: ``layers`` dense ELU layers of ``units`` then a linear output, in float32."""
    mods: list[nn.Module] = []
    for i in range(layers):
        mods += [nn.Linear(inp if i == 0 else units, units), nn.ELU()]
    mods.append(Float32Linear(units if layers else inp, out))
    return nn.Sequential(*mods)


class UnfoldConv2d(nn.Conv2d):
    """A Conv2d computed as unfold + one matmul: the same function and parameters, but several times faster on a
    CPU for small spatial inputs with many channels (the last encoder layer, 6×6 → 2×2)."""

    def forward(self, x: Tensor) -> Tensor:
        """(N, Cin, H, W) → (N, Cout, H', W')."""
        cols = F.unfold(x, self.kernel_size, stride=self.stride)  # (N, Cin·k·k, L)
        out = F.linear(cols.transpose(1, 2), self.weight.flatten(1), self.bias)  # (N, L, Cout)
        h = (x.shape[-2] - self.kernel_size[0]) // self.stride[0] + 1
        return out.transpose(1, 2).reshape(x.shape[0], self.out_channels, h, -1)


class ConvEncoder(nn.Module):
    """Four stride-2 4×4 convolutions (depth ×1, ×2, ×4, ×8), ELU; 64×64 input → flat embedding."""

    def __init__(self, channels: int, depth: int) -> None:
        super().__init__()
        chans = [channels, depth, 2 * depth, 4 * depth, 8 * depth]
        mods: list[nn.Module] = []
        for i, (cin, cout) in enumerate(zip(chans[:-1], chans[1:], strict=True)):
            conv = UnfoldConv2d if i == 3 else nn.Conv2d
            mods += [conv(cin, cout, 4, stride=2), nn.ELU()]
        self.net = nn.Sequential(*mods, nn.Flatten()).to(memory_format=torch.channels_last)
        self.out_size = 8 * depth * 2 * 2

    def forward(self, image: Tensor) -> Tensor:
        """(N, C, 64, 64) float in [-0.5, 0.5] → (N, 32·depth)."""
        # channels-last is what oneDNN's bf16 convolutions want; it is 1.5–2× faster here.
        return self.net(image.contiguous(memory_format=torch.channels_last))


class ConvDecoder(nn.Module):
    """Dense to 32·depth, then transposed convolutions 5, 5, 6, 6 (stride 2) up to (C, 64, 64): the image mean.

    The first transposed convolution acts on a 1×1 input, so it is exactly a dense layer to (4·depth, 5, 5);
    it is computed as one (25× cheaper to dispatch, ~25× faster on a CPU) matmul."""

    def __init__(self, feat: int, channels: int, depth: int) -> None:
        super().__init__()
        self.depth = depth
        self.fc = nn.Linear(feat, 32 * depth)
        self.first = nn.Linear(32 * depth, 4 * depth * 5 * 5)
        self.net = nn.Sequential(
            nn.ELU(),
            nn.ConvTranspose2d(4 * depth, 2 * depth, 5, stride=2),
            nn.ELU(),
            nn.ConvTranspose2d(2 * depth, depth, 6, stride=2),
            nn.ELU(),
            nn.ConvTranspose2d(depth, channels, 6, stride=2),
        ).to(memory_format=torch.channels_last)

    def forward(self, feat: Tensor) -> Tensor:
        """(N, feat) → (N, C, 64, 64)."""
        x = self.first(self.fc(feat)).reshape(-1, 4 * self.depth, 5, 5)
        return self.net(x.contiguous(memory_format=torch.channels_last))


class LayerNormGRUCell(nn.Module):
    """DreamerV2's GRU: one dense layer over [x, h], layer norm, reset/candidate/update with update bias −1."""

    def __init__(self, inp: int, size: int) -> None:
        super().__init__()
        self.linear = nn.Linear(inp + size, 3 * size, bias=False)
        self.norm = nn.LayerNorm(3 * size)

    def forward(self, x: Tensor, h: Tensor) -> Tensor:
        """One step: (N, inp), (N, size) → new h (N, size)."""
        parts = self.norm(self.linear(torch.cat([x, h], -1)))
        reset, cand, update = parts.chunk(3, -1)
        reset = torch.sigmoid(reset)
        cand = torch.tanh(reset * cand)
        update = torch.sigmoid(update - 1.0)  # bias −1: start by mostly keeping the old state
        return update * cand + (1 - update) * h
