"""Registers the built-in agent types through the ``embody_register_agents`` hook.

Only the configs are imported here; each factory imports its agent (and torch) when an agent is made.
"""

from __future__ import annotations

from typing import Any

from embody.agents.dreamerv2.config import DreamerV2Config
from embody.agents.ppo.config import PPOConfig
from embody.agents.random import RandomConfig
from embody.hookspecs import Register, hookimpl


def make_dreamerv2(config: DreamerV2Config, observation_spec: Any, action_spec: Any, device: Any = "cpu") -> Any:
    """The DreamerV2 agent for the env's specs."""
    from embody.agents.dreamerv2.agent import make_dreamerv2 as make

    return make(config, observation_spec, action_spec, device)


def make_random(config: RandomConfig, observation_spec: Any, action_spec: Any, device: Any = "cpu") -> Any:
    """The uniform random agent for the env's action spec."""
    from embody.agents.random import make_random as make

    return make(config, observation_spec, action_spec, device)


def make_ppo(config: PPOConfig, observation_spec: Any, action_spec: Any, device: Any = "cpu") -> Any:
    """The PPO agent for the env's specs."""
    from embody.agents.ppo.agent import make_ppo as make

    return make(config, observation_spec, action_spec, device)


@hookimpl
def embody_register_agents(register: Register) -> None:
    """factory(config, observation_spec, action_spec, device) -> agent."""
    register("dreamerv2", DreamerV2Config, make_dreamerv2)
    register("random", RandomConfig, make_random)
    register("ppo", PPOConfig, make_ppo)
