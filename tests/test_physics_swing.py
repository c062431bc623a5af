"""The hung swing (embody.check.swing) on both paper bodies: the torque model's servos fold and unfold a knee
several times slower than the passive model's muscles, at the rate a first-order servo with its rotor and damper
allows, and its ankle does not come back from a push-off within a step: why it hops on a tucked leg."""

from __future__ import annotations

import math

import pytest
from presets_sim import simulation

from embody.check.swing import hung_swing

ARMATURE, DAMPING, FLEX = 22.83, 100.0, 251.0  # presets/torque_walk.yaml: the knee servo and its flexion level


def _servo_time(angle: float) -> float:
    """When a rotor I under torque τ against damping c has turned `angle` from rest:
    θ(t) = (τ/c)·(t − (I/c)(1 − e^(−ct/I))), solved by bisection."""
    tau = ARMATURE / DAMPING

    def theta(t: float) -> float:
        return FLEX / DAMPING * (t - tau * (1 - math.exp(-t / tau)))

    lo, hi = 0.0, 5.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if theta(mid) < angle else (lo, mid)
    return lo


def test_the_torque_knee_folds_at_its_servo_rate_and_far_slower_than_the_passive_knee() -> None:
    sim = simulation("torque_walk", ["control.reset_noise=0"])
    torque = hung_swing(sim, "knee", "flexion", 0.6)
    passive = hung_swing(simulation("passive_walk", ["control.reset_noise=0"]), "knee", "flexion", 0.6)
    assert torque is not None and passive is not None and torque.total_s and passive.total_s
    assert sim.composed.actions.rows()[torque.out_action]["knee_r"] == -FLEX  # the flexion level folds it
    assert torque.out_s == pytest.approx(_servo_time(0.6), rel=0.1)  # the rotor and damper, not the leg
    assert torque.total_s > 0.6 and passive.total_s < 0.2 and torque.total_s > 4 * passive.total_s


def test_the_torque_ankle_stays_pointed_after_a_push_off() -> None:
    """Only its spring dorsiflexes the servo ankle (levels 251 and 0), against the rotor and the damper."""
    torque = hung_swing(simulation("torque_walk", ["control.reset_noise=0"]), "ankle", "plantarflexion", 0.1)
    passive = hung_swing(simulation("passive_walk", ["control.reset_noise=0"]), "ankle", "plantarflexion", 0.1)
    assert torque is not None and passive is not None and passive.total_s is not None
    assert torque.total_s is None or torque.total_s > 1.5
    assert passive.total_s < 0.2


def test_a_direction_the_joint_does_not_have_is_an_error() -> None:
    with pytest.raises(ValueError, match="no direction 'extension'.*dorsiflexion"):
        hung_swing(simulation("torque_walk", ["control.reset_noise=0"]), "ankle", "extension", 0.1)
