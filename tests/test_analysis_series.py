"""Mean ± sd bands over seeds: learning curves on different step grids, pelvis x on slopes."""

import numpy as np
import pytest

from embody.analysis.curves import seed_band
from embody.analysis.slopes import distance, progress_x, x_band


def test_seed_band_interpolates_onto_shared_span():
    a = (np.array([0.0, 100.0, 200.0]), np.array([0.0, 100.0, 200.0]))
    b = (np.array([50.0, 150.0, 250.0]), np.array([150.0, 250.0, 350.0]))  # value = step + 100
    band = seed_band([a, b], n_grid=11)
    assert band.x[0] == 50.0 and band.x[-1] == 200.0
    np.testing.assert_allclose(band.mean, band.x + 50.0)
    np.testing.assert_allclose(band.sd, np.full(11, np.std([0.0, 100.0], ddof=1)))


def test_x_band_holds_a_fallen_trace_at_its_last_value():
    full = np.arange(10.0)
    fell = np.array([0.0, 1.0, 2.0])
    band = x_band([full, fell], dt=0.05)
    assert band.x[-1] == pytest.approx(0.45)
    assert band.mean[-1] == pytest.approx((9.0 + 2.0) / 2)


def test_distance_is_relative_to_start():
    pelvis = np.stack([np.linspace(3.0, -1.0, 5), np.ones(5), np.zeros(5)], axis=1)
    assert distance(pelvis) == pytest.approx(-4.0)
    assert progress_x(pelvis)[0] == 0.0


def test_world_model_loss_tags_are_recognised_in_both_styles():
    from embody.analysis.curves import world_model_loss

    assert world_model_loss("train/rec_loss") == "reconstruction"
    assert world_model_loss("loss/reconstruction") == "reconstruction"
    assert world_model_loss("train/reward_loss") == "reward"
    assert world_model_loss("train/kl_loss") == "kl"
    assert world_model_loss("train/kl") is None  # the raw KL is not a loss
    assert world_model_loss("train/actor_loss") is None
    assert world_model_loss("episode/return") is None


def test_run_curve_draws_the_returns_their_running_mean_and_the_evaluations():
    from embody.analysis.curves import plot_run_curve

    steps = np.arange(1.0, 13.0) * 100
    returns = np.arange(12.0)  # the mean of the last 10 of 0..k is k - 4.5
    fig = plot_run_curve("x/seed0", {"env_step": steps, "return": returns}, {"env_step": [600.0], "return": [7.0]})
    episodes, mean, evals = fig.axes[0].get_lines()
    np.testing.assert_array_equal(episodes.get_ydata(), returns)
    np.testing.assert_array_equal(mean.get_xdata(), steps[9:])
    np.testing.assert_allclose(mean.get_ydata(), [4.5, 5.5, 6.5])
    assert list(evals.get_ydata()) == [7.0] and fig.axes[0].get_title() == "x/seed0"
