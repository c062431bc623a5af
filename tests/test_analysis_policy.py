"""The policy read as linear state feedback."""

import torch

from embody.analysis.policy import feedback_gains


def test_feedback_gains_recover_a_linear_policy() -> None:
    """A logit that is exactly state·g + g0 gives back g and g0."""
    g = torch.Generator().manual_seed(0)
    state = torch.randn(500, 4, generator=g) * torch.tensor([0.8, 0.4, 0.02, 0.3])
    true = torch.tensor([1.0, 1.6, 18.0, 2.8])
    gains = feedback_gains(state, state @ true - 0.5)
    torch.testing.assert_close(gains, torch.cat([true, torch.tensor([-0.5])]).double(), rtol=1e-6, atol=1e-6)
