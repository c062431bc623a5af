"""Robustness on slopes: root (pelvis) x over time on each slope against level ground, and distance statistics.

The paper's Fig. 8: policies trained on level ground run unchanged on slopes of −5, −3 and +3 deg; lines and
shaded areas are the mean and sd over the 10 trials; passive red, torque blue, slopes solid, level dashed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from embody.analysis.bands import Band, band, draw
from embody.analysis.energy import mean_sd


def progress_x(root: np.ndarray) -> np.ndarray:
    """Root x relative to its start, from a (T, 3) [x, z, xdot] root array."""
    x = np.asarray(root)[:, 0]
    return x - x[0]


def distance(root: np.ndarray) -> float:
    """Distance travelled forward over the episode (negative when the robot went backward)."""
    return float(progress_x(root)[-1])


def x_band(traces: Sequence[np.ndarray], dt: float) -> Band:
    """Mean ± sd over trials of pelvis-x traces (each already relative to its start).

    A shorter trace (an episode that ended at a fall) is held at its last value: the robot stays where it fell.
    """
    if not traces:
        raise ValueError("x_band needs at least one trace")
    length = max(len(tr) for tr in traces)
    padded = np.stack([np.pad(tr, (0, length - len(tr)), mode="edge") for tr in traces])
    return band(np.arange(length) * dt, padded)


def plot_slopes(bands: Mapping[tuple[str, float], Band], colours: Mapping[str, str], title: str = "") -> Figure:
    """One panel per non-level slope: each group's slope band (solid) against its level band (dashed).

    `bands` maps (group, slope in deg) to a band, slope 0 being level ground; `colours` maps a group to its colour.
    """
    slopes = sorted({s for _, s in bands if s != 0}) or [0]
    fig = Figure(figsize=(4.2 * len(slopes), 3.4))
    axes = fig.subplots(1, len(slopes), squeeze=False, sharey=True)
    for ax, slope in zip(axes[0], slopes, strict=True):
        styles = [(slope, "-")] if slope == 0 else [(slope, "-"), (0, "--")]
        for group, colour in colours.items():
            for angle, style in styles:
                b = bands.get((group, angle))
                if b is None:
                    continue
                label = f"{group}, {'level' if angle == 0 else f'{angle:+g}°'} (n={b.n})"
                draw(ax, b, colour, label, style, alpha=0.15)
        ax.set(title=f"slope {slope:+g}°", xlabel="time (s)")
        ax.legend(fontsize=7, loc="upper left")
    axes[0][0].set_ylabel("root x (m)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def distance_table_markdown(distances: Mapping[tuple[str, str, float], Sequence[float]]) -> str:
    """Markdown table of distance mean ± sd per (group, model, slope), one distance per trial."""
    lines = ["| group | model | slope (deg) | trials | distance (m) |", "|---|---|---|---|---|"]
    for (group, body, slope), values in sorted(distances.items()):
        mean, sd = mean_sd(values)
        lines.append(f"| {group} | {body} | {slope:+g} | {len(values)} | {mean:.2f} ± {sd:.2f} |")
    return "\n".join(lines)
