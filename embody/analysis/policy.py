"""A learned policy read as linear state feedback: which way each state dimension pushes its action logit."""

from __future__ import annotations

import torch


def feedback_gains(state: torch.Tensor, logit: torch.Tensor) -> torch.Tensor:
    """Least-squares fit logit ≈ state·g + g0 → (g..., g0). On CartPole-v1 a balancing controller that also
    keeps the cart centred (LQR) pushes right for positive x, ẋ, θ and θ̇ alike: pushing away from the centre
    first tilts the pole towards it. A negative x gain centres the cart at first and lets it drift off later."""
    a = torch.cat([state.double(), torch.ones(len(state), 1, dtype=torch.float64)], 1)
    return torch.linalg.lstsq(a, logit.double().unsqueeze(1)).solution.squeeze(1)
