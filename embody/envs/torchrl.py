"""EmbodyEnv: the TorchRL environment of a recipe, with a one-hot action, pixels or state, and diagnostics.

Every step's tensordict carries the reward terms under ("reward_terms", name) and the diagnostics under
("diagnostics", key), so that analysis needs no second simulation.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from pydantic import BaseModel
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, OneHot, Unbounded
from torchrl.envs import EnvBase

from embody.envs.keys import observation_key
from embody.recipe import load
from embody.sim.simulation import Simulation


class EmbodyEnv(EnvBase):
    """A recipe as a TorchRL environment; episodes end by truncation after `control.episode_steps`."""

    def __init__(self, recipe: BaseModel, device: str | torch.device = "cpu", seed: int | None = None) -> None:
        super().__init__(device=device, batch_size=torch.Size([]))
        self.sim = Simulation(recipe)
        self.control_dt = self.sim.control_dt
        self._make_specs()
        if seed is not None:
            self.set_seed(seed)

    def _make_specs(self) -> None:
        sim = self.sim
        shape = sim.observation_shape()
        if sim.recipe.observation.type == "pixels":
            obs = {"pixels": Bounded(0, 255, shape=shape, dtype=torch.uint8)}
        else:
            obs = {"observation": Unbounded(shape=shape, dtype=torch.float32)}
        shapes = sim.diagnostic_shapes()
        diag = {k: Unbounded(shape=(n,), dtype=torch.float64) for k, n in shapes.items()}
        diag["contacts"] = Categorical(2, shape=(shapes["contacts"],), dtype=torch.bool)
        terms = {t.name: Unbounded(shape=(1,), dtype=torch.float32) for t in sim.composed.rewards}
        self.observation_spec = Composite(**obs, diagnostics=Composite(**diag), reward_terms=Composite(**terms))
        self.action_spec = OneHot(sim.num_actions, dtype=torch.int64)
        self.reward_spec = Unbounded(shape=(1,), dtype=torch.float32)
        flag = Categorical(2, shape=(1,), dtype=torch.bool)
        self.done_spec = Composite(done=flag, terminated=flag.clone(), truncated=flag.clone())
        self._obs_key = observation_key(self.observation_spec)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        obs = self.sim.reset()
        diag_spec = self.observation_spec["diagnostics"]
        zeros = {k: np.zeros(s.shape, dtype=bool if k == "contacts" else float) for k, s in diag_spec.items()}
        terms = {t.name: 0.0 for t in self.sim.composed.rewards}
        return self._pack(obs, zeros, terms, done=False, terminated=False, truncated=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = int(tensordict["action"].argmax())
        step = self.sim.step(action)
        out = self._pack(
            step.observation,
            step.diagnostics,
            step.terms,
            done=step.terminated or step.truncated,
            terminated=step.terminated,
            truncated=step.truncated,
        )
        out["reward"] = torch.tensor([step.reward], dtype=torch.float32)
        return out

    def _pack(self, obs: np.ndarray, diagnostics: dict, terms: dict, **flags: bool) -> TensorDictBase:
        source = {
            self._obs_key: torch.from_numpy(obs),
            "diagnostics": {k: torch.from_numpy(np.asarray(v)) for k, v in diagnostics.items()},
            "reward_terms": {k: torch.tensor([v], dtype=torch.float32) for k, v in terms.items()},
        }
        source.update({k: torch.tensor([v]) for k, v in flags.items()})
        return TensorDict(source, batch_size=(), device=self.device)

    def _set_seed(self, seed: int | None) -> None:
        self.sim.seed(seed)

    def close(self, *, raise_if_closed: bool = True) -> None:
        """Free the renderer."""
        self.sim.close()
        super().close(raise_if_closed=raise_if_closed)


def make_env(
    recipe: BaseModel | str | Path,
    overrides: list[str] | None = None,
    device: str | torch.device = "cpu",
    seed: int | None = None,
) -> EmbodyEnv:
    """The TorchRL environment of a recipe, given loaded or as a path (picklable, for ParallelEnv workers)."""
    if not isinstance(recipe, BaseModel):
        recipe = load(recipe, overrides)
    return EmbodyEnv(recipe, device=device, seed=seed)
