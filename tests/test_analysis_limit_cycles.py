"""Recurrence: a periodic orbit scores higher than a random walk."""

import numpy as np
from synthetic_runs import gait_episode

from embody.analysis.limit_cycles import recurrence_rate


def test_periodic_orbit_recurs_more_than_random_walk():
    periodic = gait_episode(0.37, speed=1.5, power=1.0)["joint_angles"]
    noisy = periodic + np.random.default_rng(0).normal(0.0, 0.03, periodic.shape)
    walks = [np.cumsum(np.random.default_rng(s).normal(0.0, 0.05, periodic.shape), axis=0) for s in range(5)]
    r_walk = max(recurrence_rate(w) for w in walks)
    assert recurrence_rate(periodic) > 3 * r_walk
    assert recurrence_rate(noisy) > 2 * r_walk


def test_fixed_point_is_fully_recurrent_and_short_input_is_nan():
    assert recurrence_rate(np.zeros((100, 6))) == 1.0
    assert np.isnan(recurrence_rate(np.zeros((10, 6))))


def test_projection_is_deterministic_subsampled_and_coloured_by_progress():
    from embody.analysis.limit_cycles import project_episodes

    episodes = [gait_episode(0.37, 1.5, 1.0, order=o, seed=i)["joint_angles"] for i, o in enumerate([0.0, 0.5, 1.0])]
    a = project_episodes(episodes, [500, 1000, 1500], max_points=300)
    b = project_episodes(episodes, [500, 1000, 1500], max_points=300)
    assert a.xy.shape == (len(a.progress), 2) and len(a.progress) <= 300
    np.testing.assert_array_equal(a.xy, b.xy)
    assert a.progress[0] == 0.0 and a.progress[-1] == 1.0 and np.all(np.diff(a.progress) >= 0)


def test_projection_leaves_torch_its_thread_count(monkeypatch):
    """umap's numba layer can set the OpenMP thread count torch shares to the core count (seen once per fresh
    install, at its first compile); here a fit that does so stands in for it, and torch keeps its one thread."""
    import torch
    import umap

    from embody.analysis.limit_cycles import project_episodes

    fit = umap.UMAP.fit_transform

    def grabbing_fit(self, *args, **kwargs):
        torch.set_num_threads(2)
        return fit(self, *args, **kwargs)

    monkeypatch.setattr(umap.UMAP, "fit_transform", grabbing_fit)
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        projection = project_episodes([gait_episode(0.37, 1.5, 1.0, seed=3)["joint_angles"]], [500], max_points=100)
        assert torch.get_num_threads() == 1 and projection.xy.shape[1] == 2
    finally:
        torch.set_num_threads(before)
