"""Frame strips: snapshots of an episode and the world model's open-loop predictions (real above imagined)."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure


def evenly_spaced(n_total: int, n: int) -> np.ndarray:
    """`n` evenly spaced indices out of `n_total`, first and last included (all of them when there are fewer)."""
    return np.unique(np.linspace(0, n_total - 1, min(n, n_total)).round().astype(int))


def _show(ax: Axes, frame: np.ndarray) -> None:
    ax.imshow(frame, cmap="gray" if frame.ndim == 2 else None, vmin=0, vmax=255)
    ax.set_xticks([])
    ax.set_yticks([])


def snapshot_strip(frames: np.ndarray, dt: float, n: int = 8, title: str = "") -> Figure:
    """A row of `n` frames evenly spaced over the episode, each labelled with its time."""
    idx = evenly_spaced(len(frames), n)
    fig = Figure(figsize=(1.6 * len(idx), 2.0))
    axes = fig.subplots(1, len(idx), squeeze=False)
    for ax, i in zip(axes[0], idx, strict=True):
        _show(ax, frames[i])
        ax.set_title(f"{i * dt:.2f} s", fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def openloop_strip(real: np.ndarray, imagined: np.ndarray, context: int, n: int = 10, title: str = "") -> Figure:
    """Real frames above the world model's frames; the first `context` frames were observed, the rest imagined."""
    idx = evenly_spaced(len(real), n)
    fig = Figure(figsize=(1.4 * len(idx), 3.2))
    axes = fig.subplots(2, len(idx), squeeze=False)
    for col, i in enumerate(idx):
        _show(axes[0][col], real[i])
        _show(axes[1][col], imagined[i])
        axes[0][col].set_title(f"t={i}{' (ctx)' if i < context else ''}", fontsize=7)
    axes[0][0].set_ylabel("real")
    axes[1][0].set_ylabel("model")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def write_video(frames: np.ndarray, path: Path, fps: int = 20, scale: int = 4) -> Path:
    """Write (T, H, W) or (T, H, W, 3) uint8 frames as an mp4, upscaled ×`scale` so players accept 64 px frames.

    Height and width after scaling should be multiples of 16 (64 px × 4 is) to avoid ffmpeg's resizing.
    """
    frames = np.asarray(frames)
    if frames.ndim == 3:
        frames = np.repeat(frames[..., None], 3, axis=-1)
    frames = frames.repeat(scale, axis=1).repeat(scale, axis=2).astype(np.uint8)
    imageio.mimwrite(path, list(frames), fps=fps, macro_block_size=16)
    return path


def write_openloop_video(real: np.ndarray, imagined: np.ndarray, path: Path, fps: int = 20) -> Path:
    """An mp4 of real frames (top) above the world model's imagined frames (bottom)."""
    return write_video(np.concatenate([real, imagined], axis=1), path, fps)
