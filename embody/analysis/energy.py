"""Actuator energy over an episode, and the energy table compared with the paper.

The paper reports "the amount of work by the actuators" over a 25 s episode without saying whether negative work
counts. Both are computed: Σ|P|·dt (the one compared with the paper's numbers) and positive work Σmax(P, 0)·dt.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# The paper's Results: mean ± sd over 10 learning results, kJ per 25 s episode, keyed by target speed (m/s).
PAPER_ENERGY_KJ: dict[float, dict[str, tuple[float, float]]] = {
    1.5: {"passive": (17.0, 4.7), "torque": (63.6, 20.0)},
    2.5: {"passive": (16.5, 2.8), "torque": (154.9, 6.5)},
}


@dataclass(frozen=True)
class EpisodeEnergy:
    """Actuator energy of one episode in kJ."""

    abs_kj: float
    positive_kj: float


def energy_from_work(work_abs: np.ndarray, work_pos: np.ndarray) -> EpisodeEnergy:
    """Energy from per-step work arrays in J, shape (T,) or (T, n_act): summed over steps and actuators."""
    return EpisodeEnergy(float(np.sum(work_abs)) / 1000.0, float(np.sum(work_pos)) / 1000.0)


def energy_from_power(power: np.ndarray, dt: float) -> EpisodeEnergy:
    """Energy from actuator power in W, shape (T,) or (T, n_act), held constant over each step of dt seconds."""
    power = np.asarray(power, dtype=float)
    return EpisodeEnergy(
        float(np.sum(np.abs(power)) * dt) / 1000.0,
        float(np.sum(np.clip(power, 0.0, None)) * dt) / 1000.0,
    )


@dataclass(frozen=True)
class DampingShare:
    """Energy dissipated in the model's dampers over an episode, in kJ and as a share of the actuator work Σ|P|·dt.

    `joint` is every joint damper (the servos' viscosity, the ankle and toe springs' dampers, the cylinders'
    friction), `wire` the spring-wires' dampers. The torque model's energy depends on the servo damping
    (docs/physics.md), so the energy figures show how much of the work these absorb.
    """

    joint_kj: float
    wire_kj: float
    joint_share: float
    wire_share: float


def damping_share(work_abs: np.ndarray, damping_work: np.ndarray) -> DampingShare:
    """From per-step actuator work (T, n_act) and per-step damper work (T, 2: joints, wires), both in J."""
    damped = np.asarray(damping_work, dtype=float).reshape(-1, 2).sum(0) / 1000.0
    total = float(np.sum(work_abs)) / 1000.0
    share = damped / total if total > 0 else np.full(2, np.nan)
    return DampingShare(float(damped[0]), float(damped[1]), float(share[0]), float(share[1]))


def damping_table_markdown(rows: Sequence[tuple[str, float, str | None, Sequence[DampingShare]]]) -> str:
    """One line per run group (name, v_d, body, one DampingShare per run): mean kJ damped and mean share. A group
    that is neither paper body (an ablation) has body None and comes after them."""
    lines = [
        "| group | v_d (m/s) | body | runs | joint dampers (kJ) | wire dampers (kJ) | share of Σ\\|P\\|dt damped |",
        "|---|---|---|---|---|---|---|",
    ]
    for group, speed, body, shares in sorted(rows, key=lambda r: (r[1], r[2] or "~", r[0])):
        joint = mean_sd([s.joint_kj for s in shares])
        wire = mean_sd([s.wire_kj for s in shares])
        share = float(np.mean([s.joint_share + s.wire_share for s in shares])) if shares else float("nan")
        lines.append(
            f"| {group} | {speed:g} | {body or '—'} | {len(shares)} | {_pm(joint)} | {_pm(wire)} | {share:.0%} |"
        )
    return "\n".join(lines)


@dataclass(frozen=True)
class EnergyRow:
    """One line of the energy table: one run group (a body at a target speed), one value per run."""

    group: str
    speed: float
    body: str | None
    abs_kj: tuple[float, float]
    positive_kj: tuple[float, float]
    n_runs: int


def mean_sd(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof 1; 0 for a single value); NaN for no values."""
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        return (float("nan"), float("nan"))
    return (float(arr.mean()), float(arr.std(ddof=1)) if arr.size > 1 else 0.0)


def energy_row(group: str, speed: float, body: str | None, per_run: Sequence[EpisodeEnergy]) -> EnergyRow:
    """Summarise one energy value per run into mean ± sd."""
    return EnergyRow(
        group=group,
        speed=speed,
        body=body,
        abs_kj=mean_sd([e.abs_kj for e in per_run]),
        positive_kj=mean_sd([e.positive_kj for e in per_run]),
        n_runs=len(per_run),
    )


def _pm(value: tuple[float, float]) -> str:
    return "—" if np.isnan(value[0]) else f"{value[0]:.1f} ± {value[1]:.1f}"


def energy_table_markdown(rows: Sequence[EnergyRow]) -> str:
    """The energy table as Markdown, with the paper's values beside and the passive/torque ratio per speed.

    The ratio is given where a speed has exactly one passive and one torque group.
    """
    lines = [
        "| group | v_d (m/s) | model | runs | Σ\\|P\\|dt (kJ) — compared with paper | positive work (kJ) "
        "| paper Σ (kJ) |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in sorted(rows, key=lambda r: (r.speed, r.body or "~", r.group)):
        paper = PAPER_ENERGY_KJ.get(row.speed, {}).get(row.body)
        cells = [row.group, f"{row.speed:g}", row.body or "—", str(row.n_runs), _pm(row.abs_kj), _pm(row.positive_kj)]
        lines.append("| " + " | ".join([*cells, _pm(paper) if paper else "—"]) + " |")
    for speed in sorted({r.speed for r in rows}):
        at_speed = [r for r in rows if r.speed == speed]
        by_body = {r.body: r for r in at_speed}
        if sorted(str(r.body) for r in at_speed) == ["passive", "torque"]:
            torque = by_body["torque"].abs_kj[0]
            ratio = f"{by_body['passive'].abs_kj[0] / torque:.2f}" if torque > 0 else "—"
            paper = PAPER_ENERGY_KJ.get(speed)
            paper_ratio = f"{paper['passive'][0] / paper['torque'][0]:.2f}" if paper else "—"
            lines.append(f"| passive/torque ratio | {speed:g} | | | {ratio} | | {paper_ratio} |")
    return "\n".join(lines)
