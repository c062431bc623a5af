"""Mean ± sd bands: one quantity over seeds or trials on a common axis, and how a figure draws one."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes


@dataclass(frozen=True)
class Band:
    """Mean ± sd (ddof 1; 0 for a single row) of `n` rows on the axis `x` (env steps, or seconds)."""

    x: np.ndarray
    mean: np.ndarray
    sd: np.ndarray
    n: int


def band(x: np.ndarray, rows: np.ndarray) -> Band:
    """The band of `rows` (one per seed or trial, each sampled on `x`)."""
    rows = np.atleast_2d(np.asarray(rows, float))
    sd = rows.std(axis=0, ddof=1) if len(rows) > 1 else np.zeros(rows.shape[1])
    return Band(np.asarray(x, float), rows.mean(axis=0), sd, len(rows))


def draw(ax: Axes, b: Band, colour: str, label: str, style: str = "-", alpha: float = 0.2) -> None:
    """The mean as a line and ± sd as a shaded area."""
    ax.plot(b.x, b.mean, style, color=colour, label=label)
    ax.fill_between(b.x, b.mean - b.sd, b.mean + b.sd, color=colour, alpha=alpha)
