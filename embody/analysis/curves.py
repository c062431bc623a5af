"""Learning curves (return against env steps: one run's, or mean ± sd over seeds) and world-model losses."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from embody.analysis.bands import Band, band, draw

# World-model losses by what they measure, matched in TensorBoard tags that contain "loss": the trainer logs
# `train/rec_loss`, `train/reward_loss`, `train/kl_loss`; the `loss/reconstruction` style matches too.
WORLD_MODEL_LOSSES = {
    "reconstruction": re.compile(r"rec|image"),
    "reward": re.compile(r"reward"),
    "kl": re.compile(r"kl"),
    "discount": re.compile(r"discount"),
    "total": re.compile(r"model_loss|loss/model"),
}


def world_model_loss(tag: str) -> str | None:
    """Which world-model loss a TensorBoard tag holds ('reconstruction', 'reward', 'kl', ...), or None."""
    tag = tag.lower()
    if "loss" not in tag or re.search(r"actor|critic", tag):
        return None
    return next((name for name, pattern in WORLD_MODEL_LOSSES.items() if pattern.search(tag)), None)


def seed_band(series: Sequence[tuple[np.ndarray, np.ndarray]], n_grid: int = 200) -> Band:
    """Interpolate each seed's (steps, values) onto a common grid and take mean ± sd across seeds.

    The grid spans the steps that every seed reached, so that no seed is extrapolated; when the seeds share no
    span (e.g. each has one point), it spans all of them and np.interp holds the end values.
    """
    series = [(np.asarray(s, float), np.asarray(v, float)) for s, v in series if len(s)]
    if not series:
        raise ValueError("seed_band needs at least one non-empty series")
    lo, hi = max(s[0] for s, _ in series), min(s[-1] for s, _ in series)
    if hi <= lo:
        lo, hi = min(s[0] for s, _ in series), max(s[-1] for s, _ in series)
    grid = np.linspace(lo, hi, n_grid) if hi > lo else np.array([lo])
    return band(grid, np.stack([np.interp(grid, s, v) for s, v in series]))


Panels = Mapping[str, Mapping[str, tuple[str, Band]]]


def _band_panels(panels: Panels, width: float, height: float) -> tuple[Figure, list[Axes]]:
    """One axis per panel, in order, each with its groups' bands in their colours, labelled with their seed count."""
    fig = Figure(figsize=(width * len(panels), height))
    axes = list(fig.subplots(1, len(panels), squeeze=False)[0])
    for ax, groups in zip(axes, panels.values(), strict=True):
        for group, (colour, curve) in groups.items():
            draw(ax, curve, colour, f"{group} (n={curve.n})")
    return fig, axes


def plot_learning_curves(panels: Panels) -> Figure:
    """One panel per speed (e.g. 'walking 1.5 m/s'), each mapping a group to (colour, return curve)."""
    fig, axes = _band_panels(panels, 5, 3.6)
    for ax, title in zip(axes, panels, strict=True):
        ax.set(title=title, xlabel="env steps", ylabel="episode return")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_losses(losses: Panels) -> Figure:
    """One panel per loss tag, each mapping a group to (colour, loss curve over seeds)."""
    fig, axes = _band_panels(losses, 4.5, 3.4)
    for ax, (tag, groups) in zip(axes, losses.items(), strict=True):
        # Losses fall over orders of magnitude; a log axis shows the late part of training too.
        if all((c.mean > 0).all() for _, c in groups.values()):
            ax.set_yscale("log")
        ax.set(title=tag, xlabel="step (as logged)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_run_curve(title: str, metrics: Mapping[str, np.ndarray], evals: Mapping[str, np.ndarray]) -> Figure:
    """One run's episode returns, their running mean and its greedy evaluations against env steps.

    ``metrics`` and ``evals`` are metrics.csv and eval.csv by column (``evals`` may be empty)."""
    steps, returns = metrics["env_step"], metrics["return"]
    window = max(1, min(10, len(returns)))
    fig = Figure(figsize=(7, 4), layout="tight")
    ax = fig.subplots()
    ax.plot(steps, returns, ".", alpha=0.35, label="episode return")
    mean = np.convolve(returns, np.ones(window) / window, mode="valid")
    ax.plot(steps[window - 1 :], mean, label=f"mean of last {window}")
    if len(evals.get("return", ())):
        ax.plot(evals["env_step"], evals["return"], "o-", label="greedy evaluation")
    ax.set(xlabel="env step", ylabel="return", title=title)
    ax.legend()
    return fig


def plot_runs_beside(
    title: str, runs: Mapping[str, tuple[Mapping[str, np.ndarray], Mapping[str, np.ndarray]]]
) -> Figure:
    """Several runs' learning curves on one axis (e.g. the same body and seed from pixels and from state): per run,
    its episode returns (faint), their running mean and its greedy evaluations, against env steps.

    ``runs`` maps a label to that run's (metrics.csv, eval.csv) by column; ``evals`` may be empty."""
    fig = Figure(figsize=(7, 4), layout="tight")
    ax = fig.subplots()
    for i, (label, (metrics, evals)) in enumerate(runs.items()):
        colour = f"C{i}"
        steps, returns = metrics["env_step"], metrics["return"]
        window = max(1, min(10, len(returns)))
        ax.plot(steps, returns, ".", color=colour, alpha=0.25)
        mean = np.convolve(returns, np.ones(window) / window, mode="valid")
        ax.plot(steps[window - 1 :], mean, color=colour, label=f"{label}: mean of last {window} episodes")
        if len(evals.get("return", ())):
            ax.plot(evals["env_step"], evals["return"], "o--", color=colour, label=f"{label}: greedy evaluation")
    ax.set(xlabel="env step", ylabel="return", title=title)
    ax.legend(fontsize=8)
    return fig
