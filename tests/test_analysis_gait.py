"""Gait: strikes, period, stance phases, foot angle and per-cycle joint profiles on synthetic gaits."""

import numpy as np
import pytest
from synthetic_runs import gait_episode

from embody.analysis import gait


@pytest.mark.parametrize("period", [0.37, 0.29, 0.9])
def test_periodic_gait_period_within_2_percent(period):
    ep = gait_episode(period, speed=1.5, power=1.0)
    strikes = gait.foot_strikes(ep["contacts"][:, 0])
    result = gait.gait_period(strikes, float(ep["dt"]))
    assert result.mean_s == pytest.approx(period, rel=0.02)
    assert result.n_cycles >= 20


def test_one_step_flicker_is_not_a_strike():
    contact = np.array([0, 1, 1, 0, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0, 0], dtype=bool)
    assert gait.foot_strikes(contact).tolist() == [1, 9]
    assert gait.foot_strikes(contact, max_gap=0).tolist() == [1, 4, 9]


def test_stance_phases_are_contact_runs():
    contact = np.array([1, 1, 0, 0, 1, 1, 1, 0], dtype=bool)
    phases = gait.stance_phases(contact, dt=0.5)
    assert phases == [(0.0, 1.0), (2.0, 1.5)]


def test_right_leg_profiles_of_a_sinusoid():
    # A 1 s cycle sampled every 10 ms, strikes at each cycle start: the hip curve is one sine period.
    t = np.arange(0, 8.0, 0.01)
    hip = np.radians(20.0) * np.sin(2 * np.pi * t)
    angles = np.zeros((len(t), 6))  # hip, knee, ankle of the right leg, then of the left
    angles[:, 0] = hip
    angles[:, 2] = 0.3
    angles[:, 3] = 1.0  # the left leg must not leak into the right leg's curves
    strikes = np.arange(0, len(t), 100)
    profiles = gait.right_leg_profiles(angles, ("hip", "knee", "ankle"), strikes, n_strides=5)
    assert set(profiles) == {"hip", "knee", "ankle"}
    hip_profile = profiles["hip"]
    assert hip_profile.n_strides == 5 and hip_profile.mean_deg.shape == (101,)
    assert hip_profile.mean_deg[25] == pytest.approx(20.0, abs=0.1)
    assert hip_profile.mean_deg[75] == pytest.approx(-20.0, abs=0.1)
    np.testing.assert_allclose(profiles["ankle"].mean_deg, np.degrees(0.3))
    np.testing.assert_allclose(profiles["knee"].mean_deg, 0.0)
    assert gait.right_leg_profiles(angles, ("hip", "knee", "ankle"), strikes[:1]) == {}
