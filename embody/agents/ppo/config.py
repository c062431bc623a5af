"""PPO hyperparameters (agent type ``ppo``), for state vectors or camera pixels.

The defaults are CleanRL's discrete-action PPO (Huang et al. 2022, "The 37 implementation details of PPO") for a
single environment: a 2 × 64 tanh MLP for actor and critic, rollouts of 512 steps, 10 epochs of minibatches of
64, clipping 0.2, GAE λ 0.95, γ 0.99, Adam 2.5e-4 with gradient norm 0.5, normalised advantages. Pixels go
through DreamerV2's convolutional encoder (`cnn_depth` as its `tiny` size) before the MLP.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from embody.config import StrictModel


class PPOConfig(StrictModel):
    """PPO agent configuration."""

    type: Literal["ppo"] = "ppo"
    hidden: int = Field(64, gt=0, le=4096)
    layers: int = Field(2, gt=0, le=8)
    cnn_depth: int = Field(16, gt=0, le=512, description="channels of the first convolution (pixels only)")
    rollout: int = Field(512, gt=1, le=1_000_000, description="env steps between updates (on-policy)")
    epochs: int = Field(10, gt=0, le=100)
    minibatch: int = Field(64, gt=0, le=65536)
    lr: float = Field(2.5e-4, gt=0, le=1)
    discount: float = Field(0.99, gt=0, le=1)
    gae_lambda: float = Field(0.95, ge=0, le=1)
    clip: float = Field(0.2, gt=0, le=1)
    entropy: float = Field(0.01, ge=0)
    value_scale: float = Field(0.5, ge=0)
    grad_clip: float = Field(0.5, gt=0)
