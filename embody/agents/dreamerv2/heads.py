"""Heads that read the same features, computed as one stack: one matmul per layer for all of them.

DreamerV2's reward, discount and critic heads (and the decoder of a state vector) are MLPs of the same shape
over the same model-state features. Run one after the other, each layer is a separate small matmul; stacked,
the first layer is one matmul over the concatenated weights and every later layer is one batched matmul
(``baddbmm``) over the heads. The parameters stay the heads' own (the stack is built on each call), so each
head keeps its optimiser and state-dict entries, and autograd routes each head's gradient back to it.

Every MLP's output layer runs in float32, also under bf16 autocast: bf16 keeps 8 significant bits, so a value
near 100 (a return at discount 0.99) is rounded to 0.5, coarser than the advantages the actor learns from.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn


class Float32Linear(nn.Linear):
    """A dense layer computed in float32 whatever the autocast: an MLP's output layer (see the module note)."""

    def forward(self, x: Tensor) -> Tensor:
        """(..., in) of any float dtype → (..., out) float32."""
        with torch.autocast(x.device.type, enabled=False):
            return F.linear(x.float(), self.weight, self.bias)


def linears(mlp: nn.Sequential) -> list[nn.Linear]:
    """The dense layers of a DreamerV2 MLP, in order."""
    return [m for m in mlp if isinstance(m, nn.Linear)]


def stacked_mlp(x: Tensor, mlps: list[nn.Sequential]) -> list[Tensor]:
    """Evaluate MLPs of equal hidden shape on the same input ``x`` (..., F) → one output per MLP (..., out_k).

    The hidden layers are computed for all heads at once; output layers of equal width are stacked too."""
    lead, n_heads = x.shape[:-1], len(mlps)
    layers = [linears(m) for m in mlps]
    units = layers[0][0].out_features
    flat = x.reshape(-1, x.shape[-1])
    w0 = torch.cat([ls[0].weight for ls in layers])
    b0 = torch.cat([ls[0].bias for ls in layers])
    h = F.elu(F.linear(flat, w0, b0)).reshape(flat.shape[0], n_heads, units).transpose(0, 1)  # (K, N, u)
    for i in range(1, len(layers[0]) - 1):
        w = torch.stack([ls[i].weight.t() for ls in layers])
        b = torch.stack([ls[i].bias for ls in layers]).unsqueeze(1)
        h = F.elu(torch.baddbmm(b, h, w))
    last = [ls[-1] for ls in layers]
    if len({lin.out_features for lin in last}) > 1:
        return [lin(h[k]).reshape(*lead, -1) for k, lin in enumerate(last)]
    with torch.autocast(x.device.type, enabled=False):  # the output layer in float32, as Float32Linear
        w = torch.stack([lin.weight.t() for lin in last])
        b = torch.stack([lin.bias for lin in last]).unsqueeze(1)
        out = torch.baddbmm(b, h.float(), w)
    return [out[k].reshape(*lead, -1) for k in range(n_heads)]


def glorot_init(module: nn.Module) -> nn.Module:
    """DreamerV2's initialisation: Glorot-uniform weights and zero biases for every dense and convolution layer
    (layer norms keep unit scale and zero shift)."""
    for m in module.modules():
        if isinstance(m, nn.Linear | nn.Conv2d | nn.ConvTranspose2d):
            nn.init.xavier_uniform_(m.weight)
            if m.bias is not None:
                nn.init.zeros_(m.bias)
    return module
