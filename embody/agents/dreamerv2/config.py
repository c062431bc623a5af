"""DreamerV2 hyperparameters, scaled by a named size preset.

The world model's KL term is DreamerV2's DMC pairing (scale 1.0 with 1 free nat), the published choice for
continuous physics seen through a camera, which is what the paper's robots are; Atari's pairing is scale 0.1
with no free nats. Mixing the two (0.1 with 1 free nat) leaves the prior with an effective weight of 0.08 and
no gradient whenever the batch's KL is under 1 nat. The actor is Atari's (REINFORCE gradients and entropy
1e-3, since the actions are discrete), as are the discount head's loss scale (DMC tasks never terminate, so
DMC has no discount head) and the learning rates.

Every field can be overridden from a recipe's ``agent:`` section. Size-dependent fields default to ``None``
and are filled from ``SIZES[size]`` unless the recipe sets them explicitly.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, model_validator

SIZES: dict[str, dict[str, int]] = {
    # tiny: for tests and the CPU quick-start; small enough for ~0.1 s updates on 2 cores.
    "tiny": {
        "deter": 128,
        "hidden": 128,
        "stoch": 16,
        "classes": 16,
        "cnn_depth": 16,
        "mlp_units": 128,
        "mlp_layers": 2,
    },
    # dmc: DreamerV2's DMC-vision sizes.
    "dmc": {
        "deter": 200,
        "hidden": 200,
        "stoch": 32,
        "classes": 32,
        "cnn_depth": 48,
        "mlp_units": 400,
        "mlp_layers": 4,
    },
    # paper: the full discrete-action (Atari) DreamerV2 sizes.
    "paper": {
        "deter": 600,
        "hidden": 600,
        "stoch": 32,
        "classes": 32,
        "cnn_depth": 48,
        "mlp_units": 400,
        "mlp_layers": 4,
    },
}


class DreamerV2Config(BaseModel):
    """DreamerV2 agent configuration (agent type ``dreamerv2``)."""

    model_config = ConfigDict(extra="forbid")

    type: Literal["dreamerv2"] = "dreamerv2"
    size: Literal["tiny", "dmc", "paper"] = "tiny"

    # Architecture (None = take it from the size preset).
    deter: int | None = None
    hidden: int | None = None
    stoch: int | None = None
    classes: int | None = None
    cnn_depth: int | None = None
    mlp_units: int | None = None
    mlp_layers: int | None = None

    # World model loss.
    kl_balance: float = 0.8
    kl_free: float = 1.0  # nats, applied to the KL summed over the categoricals (DMC)
    kl_scale: float = 1.0  # DMC (Atari: 0.1, with no free nats)
    reward_scale: float = 1.0
    discount_scale: float = 5.0  # DreamerV2 Atari loss scale of the discount head
    image_scale: float = 1.0

    # Behaviour.
    discount: float = 0.99
    discount_lambda: float = 0.95
    horizon: int = 15
    actor_entropy: float = 1e-3
    slow_critic_update: int = 100  # copy the critic into the slow target every N updates

    # Optimisation.
    model_lr: float = 2e-4
    actor_lr: float = 4e-5
    critic_lr: float = 1e-4
    adam_eps: float = 1e-5
    grad_clip: float = 100.0
    weight_decay: float = 1e-6
    batch_size: int = 16
    batch_length: int = 50

    precision: Literal["bf16", "fp32"] = "bf16"
    # Speed: torch.compile the RSSM observe step and the imagination step (cached by inductor on disk), and
    # run the heads that read the same features as one stack. Both change speed only, not the function.
    compile: bool = True
    fused_heads: bool = True

    @model_validator(mode="after")
    def _fill_size(self) -> DreamerV2Config:
        for key, value in SIZES[self.size].items():
            if getattr(self, key) is None:
                object.__setattr__(self, key, value)
        return self

    @property
    def feat_size(self) -> int:
        """Size of the model state feature [h, z] fed to every head."""
        return int(self.deter) + int(self.stoch) * int(self.classes)
