"""embody: embodiment ablations in model-based reinforcement learning."""

__version__ = "0.1.0"
