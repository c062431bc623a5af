"""DreamerV2 (Hafner et al., 2021) on TorchRL: categorical RSSM world model and an actor-critic in imagination.

Names load lazily, so that registering the agent's config (for `embody validate`) does not import torch.
"""

from __future__ import annotations

import importlib
from typing import Any

_NAMES = {
    "DreamerV2Agent": "embody.agents.dreamerv2.agent",
    "make_dreamerv2": "embody.agents.dreamerv2.agent",
    "DreamerV2Config": "embody.agents.dreamerv2.config",
}
__all__ = list(_NAMES)


def __getattr__(name: str) -> Any:
    """Import a name from its module on first use."""
    if name not in _NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(_NAMES[name]), name)
