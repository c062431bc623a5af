"""Gait: foot strikes, gait cycles and their period, stance phases, and joint angles per cycle.

A gait cycle runs from one landing of the right foot to the next, as in the paper. Joint angles follow the human
convention (hip flexion +, knee flexion +, ankle dorsiflexion +); each body names the angles it compares with
human data (the planar biped's foot angle, ankle + toe joint, stands for the human ankle, as in the paper).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
from matplotlib.figure import Figure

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


UPRIGHT_Z = 0.7  # [m] pelvis above the ground: the paper's z0, below which r_h counts a fall
FALL, HOP, SHUFFLE, STAND, WALK, RUN = "fall", "hop", "shuffle", "stand", "walk", "run"
LABEL_RULE = (
    "fall: pelvis at or above 0.7 m in under half the steps; "
    "stand: fewer than 2 strikes and under 1 m moved, shuffle if it moved further (the feet slide); "
    "hop: one foot makes under 30 % of the strikes, or under 80 % of consecutive strikes switch feet; "
    "shuffle: strides shorter than 0.15 m; "
    "run: no foot loaded in at least 5 % of the time and a mean duty factor under 0.5; walk otherwise"
)


@dataclass(frozen=True)
class GaitMetrics:
    """An episode's gait, from the per-substep record of each control step (see `gait_metrics`)."""

    strikes_r: int
    strikes_l: int
    stance_r: float  # share of the episode the foot is loaded
    stance_l: float
    duty_r: float  # mean share of each of the foot's strides (strike to strike) that it is loaded
    duty_l: float
    flight: float  # share of the episode with no foot loaded
    alternation: float  # share of consecutive strikes that switch feet (in different control steps)
    strike_share: float  # the less-striking foot's share of all strikes
    stride_m: float  # forward distance per stride of the more-striking foot, first to last strike
    peak_grf_median: float  # per stride: peak of the 10 ms moving average of the vertical force [body weights]
    peak_grf_p99: float
    cadence: float  # strikes of both feet per minute
    upright: float  # share of steps with the pelvis at or above UPRIGHT_Z
    label: str

    def row(self) -> dict[str, float | str]:
        """The metrics as `gait_`-prefixed columns of a summary row."""
        return {f"gait_{k}": v for k, v in asdict(self).items()}


def _duty(load: np.ndarray, strikes: np.ndarray) -> float:
    strides = [load[s:e].mean() for s, e in zip(strikes[:-1], strikes[1:], strict=True)]
    return float(np.mean(strides)) if strides else float("nan")


def alternation(strikes_r: np.ndarray, strikes_l: np.ndarray) -> float:
    """Share of consecutive strike events (in time order) where one foot lands and then the other.

    Both feet landing in one control step is one event that alternates with nothing, as in a bound."""
    steps = np.union1d(strikes_r, strikes_l)
    feet = [(int(s in strikes_r), int(s in strikes_l)) for s in steps]
    pairs = list(zip(feet[:-1], feet[1:], strict=True))
    if not pairs:
        return float("nan")
    return sum(sum(a) == sum(b) == 1 and a != b for a, b in pairs) / len(pairs)


def label(m: GaitMetrics, distance: float) -> str:
    """The gait's name by LABEL_RULE."""
    if m.upright < 0.5:
        return FALL
    if m.strikes_r + m.strikes_l < 2:
        return SHUFFLE if distance >= 1.0 else STAND
    if m.strike_share < 0.3 or not m.alternation >= 0.8:
        return HOP
    if m.stride_m < 0.15:
        return SHUFFLE
    duties = [d for d in (m.duty_r, m.duty_l) if np.isfinite(d)]
    if m.flight >= 0.05 and duties and np.mean(duties) < 0.5:
        return RUN
    return WALK


def gait_metrics(
    foot_load: np.ndarray, flight: np.ndarray, grf: np.ndarray, root: np.ndarray, dt: float
) -> GaitMetrics:
    """Gait of one episode from its per-step record: `foot_load` (T, 2) each foot's loaded share of the step's
    substeps, `flight` (T,) or (T, 1) the share with no foot loaded, `grf` (T, 3) the vertical ground force's
    mean, peak and peak 10 ms moving average over the step [body weights], `root` (T, 3) pelvis x, height, ẋ.

    A strike is a foot loaded in a step after a step without load (a one-step lift inside a stance is no strike).
    """
    strikes = [foot_strikes(foot_load[:, k] > 0) for k in range(2)]
    n_r, n_l = len(strikes[0]), len(strikes[1])
    total = n_r + n_l
    main = strikes[0] if n_r >= n_l else strikes[1]
    distance = float(root[-1, 0] - root[0, 0]) if len(root) else 0.0
    peaks = [grf[s:e, 2].max() for s, e in zip(main[:-1], main[1:], strict=True)]
    metrics = GaitMetrics(
        strikes_r=n_r,
        strikes_l=n_l,
        stance_r=float(foot_load[:, 0].mean()),
        stance_l=float(foot_load[:, 1].mean()),
        duty_r=_duty(foot_load[:, 0], strikes[0]),
        duty_l=_duty(foot_load[:, 1], strikes[1]),
        flight=float(np.mean(flight)),
        alternation=alternation(strikes[0], strikes[1]),
        strike_share=min(n_r, n_l) / total if total else float("nan"),
        stride_m=float(root[main[-1], 0] - root[main[0], 0]) / (len(main) - 1) if len(main) > 1 else float("nan"),
        peak_grf_median=float(np.median(peaks)) if peaks else float("nan"),
        peak_grf_p99=float(np.percentile(peaks, 99)) if peaks else float("nan"),
        cadence=total / (len(foot_load) * dt) * 60.0,
        upright=float((root[:, 1] >= UPRIGHT_Z).mean()) if len(root) else float("nan"),
        label="",
    )
    return GaitMetrics(**{**asdict(metrics), "label": label(metrics, distance)})


def episode_gait(episode: Mapping[str, np.ndarray], dt: float) -> GaitMetrics | None:
    """The episode's gait metrics; None for an episode recorded without the per-substep gait record."""
    if not {"foot_load", "flight", "grf", "root"} <= episode.keys():
        return None
    return gait_metrics(episode["foot_load"], episode["flight"], episode["grf"], episode["root"], dt)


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
    fig = Figure(figsize=(3.5 * len(ratios), 3.2))
    axes = fig.subplots(1, 1 + len(names), gridspec_kw={"width_ratios": ratios})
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
