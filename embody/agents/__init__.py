"""Agents: DreamerV2 (world model + actor-critic in imagination) and the uniform random baseline."""
