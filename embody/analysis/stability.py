"""Stability of a gait's limit cycle: a Poincaré section at each touchdown of one foot (the one that strikes
more), the return map's Floquet multipliers from a least-squares linearisation, and the cost of transport.

A limit cycle is stable when every multiplier of its return map lies inside the unit circle: a perturbed stride
returns to the cycle, shrinking by |multiplier| per stride along each eigendirection.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from embody.analysis.gait import foot_strikes
from embody.analysis.slopes import distance

G = 9.81  # [m/s²]
MIN_SPREAD = 1e-9  # a section coordinate that varies less than this carries no perturbation to fit


def gait_state(joint_angles: np.ndarray, root: np.ndarray, dt: float) -> np.ndarray:
    """Per control step: pelvis height, ẋ, the joint angles and their rates, (T, 2 + 2n).

    The root's x is left out: it grows stride by stride, so no cycle returns to it. Episodes store no joint
    velocities, so the rates are the finite difference of the angles over one control step (row 0 has none: NaN).
    """
    angles = np.asarray(joint_angles, dtype=float)
    rates = np.full_like(angles, np.nan)
    rates[1:] = np.diff(angles, axis=0) / dt
    return np.concatenate([np.asarray(root, dtype=float)[:, 1:3], angles, rates], axis=1)


def touchdown_sections(state: np.ndarray, strikes: np.ndarray, loaded: np.ndarray) -> np.ndarray:
    """The state at each strike, interpolated back to the touchdown inside the strike's control step, (K, d).

    A strike's control step ends with the foot loaded for its share `loaded[s]` of the step, so the foot landed
    that share before the step's end; interpolating there removes the up-to-one-step jitter of the section's
    phase, which would otherwise look like a perturbation of the cycle. Sections with NaN coordinates are dropped.
    """
    s = np.asarray(strikes, dtype=int)
    s = s[s >= 1]
    back = np.asarray(loaded, dtype=float)[s, None]
    points = state[s] - back * (state[s] - state[s - 1])
    return points[np.isfinite(points).all(axis=1)]


SECTION_KEYS = frozenset({"joint_angles", "root", "foot_load"})


def section_foot(*foot_loads: np.ndarray) -> int:
    """The foot whose touchdowns make the section: the one that strikes more over all the episodes given (0,
    right, on a tie), so that a gait that hops on one foot still has a return map. Sections pooled into one map
    must all be the same foot's."""
    strikes = [sum(len(foot_strikes(load[:, side] > 0)) for load in foot_loads) for side in (0, 1)]
    return int(np.argmax(strikes))


def episode_sections(episode: Mapping[str, np.ndarray], dt: float, foot: int | None = None) -> np.ndarray:
    """Touchdown sections of `foot` (0: right; None: `section_foot`) of an episode with `joint_angles`, `root` and
    `foot_load`."""
    foot = section_foot(episode["foot_load"]) if foot is None else foot
    load = episode["foot_load"][:, foot]
    state = gait_state(episode["joint_angles"], episode["root"], dt)
    return touchdown_sections(state, foot_strikes(load > 0), load)


@dataclass(frozen=True)
class ReturnMap:
    """The linearised return map of a limit cycle around its fixed point."""

    fixed_point: np.ndarray  # mean section point after the transient, in the sections' coordinates
    multipliers: np.ndarray  # Floquet multipliers (complex), largest |·| first; empty when too few sections
    max_multiplier: float  # NaN when there are none
    sections: int  # section points used (after the transient)
    dimension: int  # principal components the map was fitted in
    stable: bool  # every |multiplier| < 1 (False when none could be fitted)


def return_map(sections: Sequence[np.ndarray], transient: int = 2, variance: float = 0.99) -> ReturnMap:
    """Fixed point and Floquet multipliers of the return map x_{k+1} ≈ J x_k + c, from sections of one or more
    episodes (consecutive points of one episode are the map's pairs).

    The first `transient` sections of each episode (the start from standing) are dropped. Each coordinate is
    z-scored, so units (m, rad, rad/s) do not decide which directions count, and the fit is made in the leading
    principal components that explain `variance` of the spread, at most pairs/2 − 1 of them, so that each row
    of J has twice as many equations as unknowns. The affine fit (with c) keeps an error in the fixed point
    from biasing J; the multipliers are J's eigenvalues. Fewer than 4 pairs give no multipliers.
    """
    kept = [np.asarray(p, dtype=float)[transient:] for p in sections]
    kept = [p for p in kept if len(p)]
    points = np.concatenate(kept) if kept else np.empty((0, 0))
    fixed = points.mean(axis=0) if len(points) else np.empty(0)
    before = np.concatenate([p[:-1] for p in kept]) if kept else points
    after = np.concatenate([p[1:] for p in kept]) if kept else points
    spread = points.std(axis=0) if len(points) else fixed
    varies = spread > MIN_SPREAD
    cap = len(before) // 2 - 1
    if cap < 1 or not varies.any():
        return ReturnMap(fixed, np.empty(0, complex), float("nan"), len(points), 0, False)

    def scaled(x: np.ndarray) -> np.ndarray:
        return (x - fixed)[:, varies] / spread[varies]

    _, singular, axes = np.linalg.svd(scaled(points), full_matrices=False)
    share = np.cumsum(singular**2) / np.sum(singular**2)
    dim = min(int(np.searchsorted(share, variance)) + 1, cap)
    basis = axes[:dim].T
    x, y = scaled(before) @ basis, scaled(after) @ basis
    coef, *_ = np.linalg.lstsq(np.column_stack([x, np.ones(len(x))]), y, rcond=None)
    multipliers = np.linalg.eigvals(coef[:dim].T)
    multipliers = multipliers[np.argsort(-np.abs(multipliers))]
    largest = float(np.abs(multipliers[0]))
    return ReturnMap(fixed, multipliers, largest, len(points), dim, bool(largest < 1.0))


def cost_of_transport(energy_j: float, mass_kg: float, distance_m: float) -> float:
    """E / (m·g·d): the energy spent per unit weight per unit distance (dimensionless); NaN for d ≤ 0."""
    if not distance_m > 0:
        return float("nan")
    return float(energy_j / (mass_kg * G * distance_m))


def episode_cot(episode: Mapping[str, np.ndarray]) -> float:
    """The episode's cost of transport from Σ|P|·dt (the energy compared with the paper), its `mass` and its
    distance; NaN for an episode recorded without its mass."""
    if not {"work_abs", "mass", "root"} <= episode.keys():
        return float("nan")
    return cost_of_transport(float(np.sum(episode["work_abs"])), float(episode["mass"]), distance(episode["root"]))


def stability_row(episode: Mapping[str, np.ndarray], dt: float) -> dict[str, float]:
    """An episode's summary columns: the max |multiplier| of its return map (`section_foot`), its section count and
    its cost of transport (NaN and 0 for an episode without the arrays they need)."""
    found = return_map([episode_sections(episode, dt)]) if SECTION_KEYS <= episode.keys() else None
    return {
        "stability_max_multiplier": found.max_multiplier if found else float("nan"),
        "stability_sections": found.sections if found else 0,
        "cot": episode_cot(episode),
    }
