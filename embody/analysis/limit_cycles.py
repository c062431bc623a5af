"""Limit cycles: a UMAP projection of joint-angle trajectories across training, and a recurrence rate.

The paper (Fig. 4) eyeballs convergence to a limit cycle in the UMAP plane. The recurrence rate measures it: the
fraction of pairs of states, away from the trivial near-diagonal, that lie within ε of each other. A periodic
orbit revisits its states every period and scores high; a drifting, aperiodic trajectory scores low. A fixed
point (a robot standing still) scores 1, so read it beside the distance travelled.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure


def recurrence_rate(states: np.ndarray, eps: float = 0.4, theiler: int = 20) -> float:
    """Recurrence rate of a (T, D) trajectory: the fraction of pairs |i − j| ≥ `theiler` closer than ε·sqrt(D).

    Each dimension is z-scored (a constant dimension is only centred), so ε is in units of the trajectory's own
    spread per joint. The Theiler window leaves out pairs close in time, which any smooth trajectory has; its
    default, 20 steps (1 s at the 50 ms control step), is longer than the paper's gait cycles (0.29–0.9 s), so a
    periodic orbit keeps its recurrences while a random walk, which rarely returns, loses almost all of its.
    """
    x = np.asarray(states, dtype=float)
    x = x - x.mean(axis=0)
    sd = x.std(axis=0)
    x = x / np.where(sd > 0, sd, 1.0)
    sq = (x**2).sum(axis=1)
    dist2 = sq[:, None] + sq[None, :] - 2.0 * x @ x.T  # (T, T) only, not (T, T, D): long episodes fit in memory
    lag = np.abs(np.arange(len(x))[:, None] - np.arange(len(x))[None, :])
    far = lag >= theiler
    if not far.any():
        return float("nan")
    return float((dist2[far] < eps**2 * x.shape[1]).mean())


@dataclass(frozen=True)
class Projection:
    """UMAP coordinates (N, 2) with each point's training progress in [0, 1] (0 = first saved episode)."""

    xy: np.ndarray
    progress: np.ndarray


def project_episodes(
    episodes: Sequence[np.ndarray],
    env_steps: Sequence[float],
    max_points: int = 1500,
    n_neighbors: int = 15,
    random_state: int = 0,
) -> Projection:
    """Project the joint angles (T, 6) of episodes saved across training into 2-D with UMAP.

    Points are taken at an even stride so that at most `max_points` go in (UMAP's cost grows with N); angles are
    z-scored jointly so that no joint dominates. A fixed `random_state` makes the layout reproducible.
    """
    import torch

    # umap's numba start-up can set the OpenMP thread count that torch shares to the cores: give torch back its
    # own, or a training or test process that projects once runs every later update oversubscribed (4-30x slower).
    threads = torch.get_num_threads()
    try:
        return _project(episodes, env_steps, max_points, n_neighbors, random_state)
    finally:
        torch.set_num_threads(threads)


def _project(
    episodes: Sequence[np.ndarray], env_steps: Sequence[float], max_points: int, n_neighbors: int, random_state: int
) -> Projection:
    import umap  # imported here: its numba start-up costs seconds and only this function needs it

    if not episodes:
        raise ValueError("project_episodes needs at least one episode")
    total = sum(len(e) for e in episodes)
    stride = max(1, int(np.ceil(total / max_points)))
    steps = np.asarray(env_steps, dtype=float)
    span = steps.max() - steps.min()
    progress_of = (steps - steps.min()) / span if span > 0 else np.zeros_like(steps)
    states = np.concatenate([e[::stride] for e in episodes])
    progress = np.concatenate([np.full(len(e[::stride]), p) for e, p in zip(episodes, progress_of, strict=True)])
    sd = states.std(axis=0)
    states = (states - states.mean(axis=0)) / np.where(sd > 0, sd, 1.0)
    reducer = umap.UMAP(
        n_components=2,
        n_neighbors=min(n_neighbors, len(states) - 1),
        random_state=random_state,
        n_epochs=200,
        init="random" if len(states) < 50 else "spectral",
        n_jobs=1,  # a fixed random_state forces one thread anyway; saying so silences umap's warning
        compatibility_layout=True,  # the documented 0.5-style layout, stable across umap releases
    )
    return Projection(reducer.fit_transform(states), progress)


def plot_limit_cycles(panels: Mapping[str, Projection]) -> Figure:
    """One UMAP panel per run group, (A), (B), … two to a row like the paper's Fig. 4, coloured by progress."""
    n = len(panels)
    cols = 2 if n > 2 else n
    rows = -(-n // cols)
    fig = Figure(figsize=(4 * cols + 1, 3.6 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    flat = list(axes.flat)
    scatter = None
    for i, (ax, (label, proj)) in enumerate(zip(flat, panels.items(), strict=False)):
        scatter = ax.scatter(proj.xy[:, 0], proj.xy[:, 1], c=proj.progress, cmap="viridis", s=3, vmin=0, vmax=1)
        ax.set(title=f"({chr(65 + i)}) {label}", xlabel="UMAP 1", ylabel="UMAP 2")
    for ax in flat[n:]:
        ax.set_visible(False)
    if scatter is not None:
        fig.colorbar(scatter, ax=flat, label="training progress (dark: early, yellow: late)")
    return fig
