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


def test_debounce_fills_a_gap_of_at_most_max_gap_steps():
    # Two contact steps with one lift-off between: the gap is filled (on.size == 2 is enough to debounce).
    assert gait.debounce(np.array([1, 0, 1], dtype=bool)).tolist() == [True, True, True]
    # A two-step gap is a real lift-off under the default max_gap of 1, a flicker under max_gap=2.
    assert gait.debounce(np.array([1, 0, 0, 1], dtype=bool)).tolist() == [True, False, False, True]
    assert gait.debounce(np.array([1, 0, 0, 1], dtype=bool), max_gap=2).tolist() == [True] * 4
    # Filling the flicker at step 3 must not reach back to step 1: the strike stays at step 2.
    assert gait.foot_strikes(np.array([0, 0, 1, 0, 1], dtype=bool)).tolist() == [2]
    # stance_phases passes its max_gap on: one 4 s stance with max_gap=2, two 1 s stances with the default.
    assert gait.stance_phases(np.array([1, 0, 0, 1], dtype=bool), dt=1.0, max_gap=2) == [(0.0, 4.0)]
    assert gait.stance_phases(np.array([1, 0, 0, 1], dtype=bool), dt=1.0) == [(0.0, 1.0), (3.0, 1.0)]


def test_gait_period_mean_sd_and_the_short_cases():
    # Strikes at steps 0, 10, 30 with dt 0.1 s: periods 1.0 and 2.0 s, mean 1.5, sd (ddof 1) = sqrt(0.5).
    two = gait.gait_period(np.array([0, 10, 30]), 0.1)
    assert two.mean_s == pytest.approx(1.5) and two.sd_s == pytest.approx(0.5**0.5) and two.n_cycles == 2
    one = gait.gait_period(np.array([0, 10]), 0.1)  # one period: its value, sd 0
    assert (one.mean_s, one.sd_s, one.n_cycles) == (pytest.approx(1.0), 0.0, 1)
    none = gait.gait_period(np.array([5]), 0.1)  # one strike: no period
    assert np.isnan(none.mean_s) and np.isnan(none.sd_s) and none.n_cycles == 0


def test_right_leg_profiles_sd_across_cycles_and_the_cycle_ends():
    # 7 cycles of 100 steps (strikes every 100 steps over 800 steps). The knee holds 10·k degrees through
    # cycle k; the hip is one sine period per cycle.
    steps = np.arange(800)
    angles = np.zeros((800, 6))
    angles[:, 0] = np.radians(20.0) * np.sin(2 * np.pi * steps / 100)
    angles[:, 1] = np.radians(10.0 * (steps // 100))
    strikes = np.arange(0, 800, 100)
    # The default n_strides: the last 5 cycles.
    profiles = gait.right_leg_profiles(angles, ("hip", "knee", "ankle"), strikes)
    knee = profiles["knee"]
    assert knee.n_strides == 5
    # Mid-cycle the last 5 cycles (k = 2..6) hold 20, 30, 40, 50, 60 degrees: mean 40, sd sqrt(1000 / 4).
    assert knee.mean_deg[50] == pytest.approx(40.0) and knee.sd_deg.shape == (101,)
    assert knee.sd_deg[50] == pytest.approx(250.0**0.5)
    # Half-way through a cycle the sine is back at 0: the cycle runs from its strike to the next one.
    assert profiles["hip"].mean_deg[50] == pytest.approx(0.0, abs=0.05)
    assert profiles["hip"].mean_deg[100] == pytest.approx(0.0, abs=0.05)
    single = gait.right_leg_profiles(angles, ("hip", "knee", "ankle"), strikes, n_strides=1)["knee"]
    assert single.n_strides == 1 and single.mean_deg[50] == pytest.approx(60.0)
    np.testing.assert_array_equal(single.sd_deg, np.zeros(101))
    pair = gait.right_leg_profiles(angles, ("hip", "knee", "ankle"), strikes, n_strides=2)["knee"]
    # k = 5, 6 mid-cycle: 50 and 60 degrees, sd sqrt(50).
    assert pair.sd_deg[50] == pytest.approx(50.0**0.5)
