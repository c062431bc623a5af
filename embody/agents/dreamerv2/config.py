"""DreamerV2 hyperparameters, scaled by a named size preset: one configuration for every task.

The defaults are the settings that learn both CartPole (benchmarks/learning_known_task.py) and the walkers
(benchmarks/walk_from_state.py); no benchmark overrides them. Where they leave DreamerV2 as published, the
reason is measured (docs/agent.md has the table):

setting: DreamerV2 Atari / DMC -> embody, and why (docs/agent.md has the full table):

- kl_free: 0 / 1 nat -> 1 nat for pixels, 0 for state vectors. A state vector's batch KL stayed at
  0.75-0.95 nats on CartPole: under 1 free nat the prior got no gradient.
- kl_scale: 0.1 / 1.0 -> 1.0, DMC's pairing, for continuous physics seen through a camera.
- obs_norm: none -> on. DreamerV2's unit-variance decoder all but ignored small-scale state dimensions.
- return_norm: off / off -> on (DreamerV3's). The paper's dense rewards give returns ~100x an Atari game's;
  the entropy bonus vanished and both walkers' policies collapsed onto one action in 7-9k env steps.
- actor_entropy: 1e-3 / 1e-4 -> 3e-2. With return_norm and 1e-3 the walkers still collapsed by 11k steps.
- model_lr / actor_lr: 2e-4 / 4e-5 (Atari) -> 3e-4 / 2e-4. Atari's are tuned for 10^8 frames; at 10^5 env
  steps the actor barely moved.
- critic_lr: 1e-4 -> 3e-4, and slow_critic_update: 100 -> 10. With Atari's the behaviour learner did not learn
  CartPole even on the true dynamics, and the slow target lagged a 2,000-update run.
- the actor's gradient: REINFORCE (Atari's, for discrete actions); actor_grad_mix selects DMC's dynamics one.

Every field can be overridden from a recipe's ``agent:`` section. Size-dependent fields default to ``None``
and are filled from ``SIZES[size]`` unless the recipe sets them explicitly.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from embody.config import StrictModel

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


class DreamerV2Config(StrictModel):
    """DreamerV2 agent configuration (agent type ``dreamerv2``)."""

    type: Literal["dreamerv2"] = "dreamerv2"
    size: Literal["tiny", "dmc", "paper"] = "tiny"

    # Architecture (None = take it from the size preset).
    deter: int | None = Field(None, gt=0, le=8192)
    hidden: int | None = Field(None, gt=0, le=8192)
    stoch: int | None = Field(None, gt=0, le=8192)
    classes: int | None = Field(None, gt=0, le=8192)
    cnn_depth: int | None = Field(None, gt=0, le=8192)
    mlp_units: int | None = Field(None, gt=0, le=8192)
    mlp_layers: int | None = Field(None, gt=0, le=8192)

    # World model loss.
    kl_balance: float = Field(0.8, ge=0, le=1)
    # nats, applied to the KL summed over the categoricals; None: 1.0 for pixels (DMC), 0 for state vectors
    kl_free: float | None = Field(None, ge=0)
    kl_scale: float = Field(1.0, ge=0)  # DMC (Atari: 0.1, with no free nats)
    reward_scale: float = Field(1.0, ge=0)
    discount_scale: float = Field(5.0, ge=0)  # DreamerV2 Atari loss scale of the discount head
    image_scale: float = Field(1.0, ge=0)
    # Standardise a state-vector observation by running statistics (encoder input and decoder target):
    # DreamerV2's unit-variance decoder loss all but ignores small-scale dimensions (on CartPole the pole angle's
    # reconstruction error fell 3x with it). False is DreamerV2's raw vector. No effect on pixels.
    obs_norm: bool = True

    # Behaviour.
    discount: float = Field(0.99, gt=0, le=1)
    discount_lambda: float = Field(0.95, ge=0, le=1)
    horizon: int = Field(15, gt=0, le=1000)
    actor_entropy: float = Field(3e-2, ge=0)  # DreamerV2 Atari: 1e-3 (see the module table)
    # Share of the actor's gradient from backpropagating the λ-returns through the imagined dynamics
    # (straight-through samples), the rest REINFORCE: 0 is DreamerV2's Atari choice, 1 its DMC one.
    actor_grad_mix: float = Field(0.0, ge=0, le=1)
    # DreamerV3's return normalisation: advantages divided by max(1, S), S an EMA (decay 0.99) of the 5-95 %
    # range of the imagined returns. Off is DreamerV2. Dense per-step rewards (the paper's, about -1.2 to 1
    # every step) give returns ~100x an Atari game's clipped sparse ones, which leaves the entropy bonus
    # negligible: the policy collapses onto one action within a few hundred updates.
    return_norm: bool = True
    # Copy the critic into the slow target every N updates (DreamerV2: 100; see the module note).
    slow_critic_update: int = Field(10, gt=0)
    # Weight of a second critic loss on the replayed sequences themselves (DreamerV3's replay value loss, here
    # bootstrapped from the slow critic): TD(λ) targets from the real rewards and terminations, so that a slow
    # drift the imagined horizon hides still lowers the value. 0 (off) is DreamerV2.
    repval_scale: float = Field(0.0, ge=0)

    # Optimisation.
    model_lr: float = Field(3e-4, gt=0, le=1)  # DreamerV2 Atari: 2e-4
    actor_lr: float = Field(2e-4, gt=0, le=1)  # DreamerV2 Atari: 4e-5
    critic_lr: float = Field(3e-4, gt=0, le=1)  # DreamerV2 Atari: 1e-4 (see the module note)
    adam_eps: float = Field(1e-5, gt=0)
    grad_clip: float = Field(100.0, gt=0)
    weight_decay: float = Field(1e-6, ge=0)
    batch_size: int = Field(16, gt=0, le=4096)
    batch_length: int = Field(50, ge=2, le=1000)

    # auto: bf16 where the device has native bf16 matmuls (CUDA, AMX, AVX512-BF16), fp32 elsewhere; the agent
    # resolves it when it is built (``world_model.resolve_precision``).
    precision: Literal["auto", "bf16", "fp32"] = "auto"
    # Speed: torch.compile the update (cached by inductor on disk), and run the heads that read the same
    # features as one stack. Both change speed only, not the function. compile_scope "step" compiles the
    # per-step functions (seconds to compile); "graph" each half of the update whole: faster updates, but
    # minutes of compiling per shape, which only long runs win back (figures: the README's Benchmarks).
    compile: bool = True
    compile_scope: Literal["graph", "step"] = "step"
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
