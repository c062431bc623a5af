"""The paper's reward terms against hand-computed values, on both sides of v_d and z0."""

from __future__ import annotations

import pytest
from conftest import preset

from embody.rewards.base import StepState, weighted_sum
from embody.rewards.forward_velocity import ForwardVelocity, ForwardVelocityConfig
from embody.rewards.pelvis_height import PelvisHeight, PelvisHeightConfig
from embody.sim.compose import build


@pytest.mark.parametrize(
    "target,xdot,r_v",
    [
        (1.5, 0.0, -0.2),  # standing still is penalised
        (1.5, 1.0, 0.8),  # below the target: xdot - v0
        (1.5, 1.5, 1.3),  # at the target
        (1.5, 2.0, 0.8),  # above: 2 v_d - xdot - v0
        (2.5, 2.0, 1.8),
        (2.5, 2.5, 2.3),
        (2.5, 3.0, 1.8),
        (2.5, -1.0, -1.2),  # backwards
    ],
)
def test_forward_velocity(target: float, xdot: float, r_v: float) -> None:
    term = ForwardVelocity("forward_velocity", ForwardVelocityConfig(target=target))
    assert term(StepState(x=0.0, z=0.8, xdot=xdot)) == pytest.approx(r_v)
    assert term.weight == pytest.approx(1 / (target - 0.2))


@pytest.mark.parametrize("z,r_h", [(0.8, 0.0), (0.7, 0.0), (0.699, -1.0), (0.2, -1.0)])
def test_pelvis_height(z: float, r_h: float) -> None:
    assert PelvisHeight("pelvis_height", PelvisHeightConfig())(StepState(x=0.0, z=z, xdot=0.0)) == r_h


@pytest.mark.parametrize("name,target", [("passive_walk", 1.5), ("torque_run", 2.5)])
def test_weighted_sum_best_step_earns_one(name: str, target: float) -> None:
    terms = build(preset(name)).rewards
    best, parts = weighted_sum(terms, StepState(x=0.0, z=0.8, xdot=target))
    assert best == pytest.approx(1.0)
    assert set(parts) == {"forward_velocity", "pelvis_height"}
    fallen, _ = weighted_sum(terms, StepState(x=0.0, z=0.5, xdot=target - 0.5))
    assert fallen == pytest.approx((target - 0.5 - 0.2) / (target - 0.2) - 1.0)
    for xdot in (0.0, target - 0.1, target + 0.1, 2 * target):
        assert weighted_sum(terms, StepState(x=0.0, z=0.8, xdot=xdot))[0] < 1.0


def test_explicit_weight_and_bad_target() -> None:
    assert ForwardVelocity("v", ForwardVelocityConfig(target=1.5, weight=2.0)).weight == 2.0
    with pytest.raises(ValueError, match="must exceed v0"):
        ForwardVelocityConfig(target=0.1)
