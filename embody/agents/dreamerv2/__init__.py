"""DreamerV2 (Hafner et al., 2021) on TorchRL: categorical RSSM world model and an actor-critic in imagination."""

from embody.agents.dreamerv2.agent import DreamerV2Agent, make_dreamerv2
from embody.agents.dreamerv2.config import DreamerV2Config

__all__ = ["DreamerV2Agent", "DreamerV2Config", "make_dreamerv2"]
