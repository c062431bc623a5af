"""Gait: foot strikes, gait cycles and their period, stance phases, and joint angles per cycle.

A gait cycle runs from one landing of the right foot to the next, as in the paper. Joint angles follow the human
convention (hip flexion +, knee flexion +, ankle dorsiflexion +); each body names the angles it compares with
human data (the planar biped's foot angle, ankle + toe joint, stands for the human ankle, as in the paper).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

# The paper's gait-cycle periods (s) of the passive model, keyed by target speed (m/s); humans: 0.9 and 0.7 s.
PAPER_PERIOD_S: dict[float, float] = {1.5: 0.37, 2.5: 0.29}

CYCLE_POINTS = 101


def debounce(contact: np.ndarray, max_gap: int = 1) -> np.ndarray:
    """Fill lift-offs of at most `max_gap` steps inside a stance, so that a flicker is not a new strike."""
    closed = np.asarray(contact, dtype=bool).copy()
    on = np.flatnonzero(closed)
    if on.size < 2:
        return closed
    gaps = np.diff(on) - 1
    for start, gap in zip(on[:-1], gaps, strict=True):
        if 0 < gap <= max_gap:
            closed[start + 1 : start + 1 + gap] = True
    return closed


def foot_strikes(contact: np.ndarray, max_gap: int = 1) -> np.ndarray:
    """Indices of foot strikes: rising edges of the debounced contact (a foot down at step 0 is not a strike)."""
    closed = debounce(contact, max_gap).astype(np.int8)
    return np.flatnonzero(np.diff(closed) == 1) + 1


@dataclass(frozen=True)
class GaitPeriod:
    """Mean and sd of the strike-to-strike period in seconds, over `n_cycles` cycles."""

    mean_s: float
    sd_s: float
    n_cycles: int


def gait_period(strikes: np.ndarray, dt: float) -> GaitPeriod:
    """Period of the gait cycles between consecutive strikes; NaN when fewer than two strikes."""
    periods = np.diff(np.asarray(strikes)) * dt
    if periods.size == 0:
        return GaitPeriod(float("nan"), float("nan"), 0)
    sd = float(periods.std(ddof=1)) if periods.size > 1 else 0.0
    return GaitPeriod(float(periods.mean()), sd, int(periods.size))


def stance_phases(contact: np.ndarray, dt: float, max_gap: int = 1) -> list[tuple[float, float]]:
    """Stance phases of one foot as (start s, duration s) bars, the input of a footprint diagram."""
    closed = debounce(contact, max_gap).astype(np.int8)
    edges = np.diff(np.concatenate([[0], closed, [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(float(s * dt), float((e - s) * dt)) for s, e in zip(starts, ends, strict=True)]


def normalise_cycle(signal: np.ndarray, start: int, end: int, n_points: int = CYCLE_POINTS) -> np.ndarray:
    """Resample `signal[start:end+1]` (one cycle, strike to strike) onto 0–100 % of the cycle."""
    samples = np.asarray(signal[start : end + 1], dtype=float)
    return np.interp(np.linspace(0.0, 1.0, n_points), np.linspace(0.0, 1.0, samples.size), samples)


@dataclass(frozen=True)
class JointProfile:
    """Mean and sd (degrees) of one joint over `n_strides` normalised cycles, 101 points from 0 to 100 %."""

    mean_deg: np.ndarray
    sd_deg: np.ndarray
    n_strides: int


def right_leg_profiles(
    angles: np.ndarray, names: Sequence[str], strikes: np.ndarray, n_strides: int = 5
) -> dict[str, JointProfile]:
    """The body's named angles of the right leg over the last `n_strides` complete cycles, in degrees.

    `angles` is an episode's (T, 2·len(names)) `angles` diagnostic, right leg first, named as the body declares
    them (in the human data's joint names). Returns an empty dict when there is no complete cycle.
    """
    cycles = list(zip(strikes[:-1], strikes[1:], strict=True))[-n_strides:]
    if not cycles:
        return {}
    profiles = {}
    for name, signal in zip(names, angles.T, strict=False):
        curves = np.degrees(np.stack([normalise_cycle(signal, s, e) for s, e in cycles]))
        sd = curves.std(axis=0, ddof=1) if len(cycles) > 1 else np.zeros(CYCLE_POINTS)
        profiles[name] = JointProfile(curves.mean(axis=0), sd, len(cycles))
    return profiles




def plot_gait(
    contacts: np.ndarray,
    dt: float,
    profiles: Mapping[str, JointProfile],
    human: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
    colour: str = "tab:red",
    title: str = "",
    window_s: float = 2.0,
) -> Figure:
    """Footprint diagram (R and L stance over the last `window_s` seconds) and right-leg joint profiles.

    `human` maps a human joint name (those of `profiles`) to (mean, sd) over 101 points, drawn in black.
    """
    names = list(profiles) or list(human or {})
    ratios = [1.4] + [1] * len(names)
    fig, axes = plt.subplots(1, 1 + len(names), figsize=(3.5 * len(ratios), 3.2), gridspec_kw={"width_ratios": ratios})
    axes = np.atleast_1d(axes)
    t_end = contacts.shape[0] * dt
    t_start = max(0.0, t_end - window_s)
    for row, (foot, label) in enumerate([(0, "R"), (1, "L")]):
        bars = [(s, d) for s, d in stance_phases(contacts[:, foot], dt) if s + d > t_start]
        axes[0].broken_barh(bars, (1 - row - 0.35, 0.7), color=colour)
        axes[0].text(t_start, 1 - row, f"{label} ", ha="right", va="center")
    axes[0].set(xlim=(t_start, t_end), ylim=(-0.6, 1.6), yticks=[], xlabel="time (s)", title="footprints")
    pct = np.linspace(0, 100, CYCLE_POINTS)
    for ax, name in zip(axes[1:], names, strict=True):
        ref = (human or {}).get(name)
        if ref is not None:
            ax.plot(pct, ref[0], color="black", label="human")
            ax.fill_between(pct, ref[0] - ref[1], ref[0] + ref[1], color="black", alpha=0.15)
        if name in profiles:
            prof = profiles[name]
            ax.plot(pct, prof.mean_deg, color=colour, label=f"model ({prof.n_strides} strides)")
            ax.fill_between(pct, prof.mean_deg - prof.sd_deg, prof.mean_deg + prof.sd_deg, color=colour, alpha=0.25)
        if ref is None:
            ax.text(0.5, 0.04, "no human reference", transform=ax.transAxes, ha="center", fontsize=8)
        ax.set(xlabel="gait cycle (%)", ylabel=f"{name} (deg)", xlim=(0, 100))
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(title)
    fig.tight_layout()
    return fig
