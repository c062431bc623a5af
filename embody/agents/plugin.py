"""Registers the built-in agent types through the ``embody_register_agents`` hook."""

from __future__ import annotations

from embody.agents.dreamerv2 import DreamerV2Config, make_dreamerv2
from embody.agents.random import RandomConfig, make_random
from embody.hookspecs import Register, hookimpl


@hookimpl
def embody_register_agents(register: Register) -> None:
    """factory(config, observation_spec, action_spec, device) -> agent."""
    register("dreamerv2", DreamerV2Config, make_dreamerv2)
    register("random", RandomConfig, make_random)
