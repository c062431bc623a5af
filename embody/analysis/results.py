"""Results as a paper reports its trials: one row per seed of a run's greedy level-ground evaluation, mean ± sd
per body, and the comparison's bars. The benchmarks that train from state and from pixels write their pages
with these.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass

import numpy as np

from embody.analysis.gait import HOP, RUN, WALK, episode_gait
from embody.analysis.rundata import load_npz
from embody.recipe import load
from embody.rundir import RunDir

# A walking seed's bars, and the comparison's.
BARS = {"return": 100.0, "distance_m": 10.0, "upright": 0.9, "strike_share": 0.3, "alternation": 0.8}
RATIO = (0.17, 0.45)  # energy ratio passive / torque of the seed means (the paper: 17.0 / 63.6 = 0.27)
GRF_MEDIAN, GRF_P99 = 2.5, 4.0  # [body weights] peak vertical force per stride of a walking seed


@dataclass
class SeedRow:
    """One seed's greedy level-ground evaluation."""

    body: str
    seed: int
    values: dict[str, float]
    label: str

    def walks(self) -> bool:
        """Every bar of a walking seed, the gait label walk or run included."""
        v = self.values
        return self.label in (WALK, RUN) and all(v[k] >= bar for k, bar in BARS.items())


def _commonest(labels: list[str]) -> str:
    """The gait label most episodes (or seeds) have."""
    return max(set(labels), key=labels.count)


def seed_row(run: RunDir, body: str, seed: int) -> SeedRow:
    """The level-ground greedy evaluation of a finished, evaluated run."""
    recipe = load(run.recipe)
    with run.eval_summary.open(newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if float(r["slope"]) == 0]
    episodes = [load_npz(p) for p in run.eval_slopes()[0.0]]
    gaits = [g for e in episodes if (g := episode_gait(e, recipe.control.dt)) is not None]
    labels = [g.label for g in gaits]
    done = json.loads(run.done.read_text())

    def mean(column: str) -> float:
        cells = [float(r[column]) for r in rows if r.get(column, "") != ""]
        return float(np.mean(cells)) if cells else float("nan")

    values = {
        "return": mean("return"),
        "distance_m": mean("distance"),
        "upright": float(np.mean([g.upright for g in gaits])),
        "energy_kj": mean("energy_kj"),
        "positive_work_kj": mean("positive_work_kj"),
        "damped_joint_kj": mean("damped_joint_kj"),
        "damped_wire_kj": mean("damped_wire_kj"),
        "cot": mean("cot"),
        "strikes_r": float(np.mean([g.strikes_r for g in gaits])),
        "strikes_l": float(np.mean([g.strikes_l for g in gaits])),
        "strike_share": float(np.nan_to_num(np.nanmean([g.strike_share for g in gaits]))),
        "alternation": float(np.nan_to_num(np.nanmean([g.alternation for g in gaits]))),
        "flight": float(np.mean([g.flight for g in gaits])),
        "grf_median": float(np.nanmedian([g.peak_grf_median for g in gaits])),
        "grf_p99": float(np.nanmax([g.peak_grf_p99 for g in gaits])),
        "multiplier": mean("stability_max_multiplier"),
        "train_min": float(done.get("train_seconds", float("nan"))) / 60,
    }
    return SeedRow(body, seed, values, _commonest(labels))


COLUMNS = [
    ("return", "greedy return", ".1f"),
    ("distance_m", "distance in 25 s (m)", ".1f"),
    ("upright", "upright", ".2f"),
    ("energy_kj", "Σ\\|F·v\\|dt (kJ)", ".2f"),
    ("positive_work_kj", "positive work (kJ)", ".2f"),
    ("cot", "cost of transport", ".2f"),
    ("strikes_r", "strikes R", ".0f"),
    ("strikes_l", "strikes L", ".0f"),
    ("alternation", "alternation", ".2f"),
    ("flight", "flight", ".2f"),
    ("grf_median", "peak vGRF per stride, median (BW)", ".2f"),
    ("grf_p99", "p99 (BW)", ".2f"),
    ("multiplier", "max \\|Floquet multiplier\\|", ".2f"),
    ("train_min", "training (min)", ".0f"),
]


def seed_table(rows: list[SeedRow]) -> str:
    """One row per seed, then mean ± sd per body with how many seeds pass every walking bar (walk or run)."""
    head = "| body | seed | gait | " + " | ".join(c[1] for c in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 3)]
    for r in rows:
        cells = [f"{r.values[k]:{f}}" if np.isfinite(r.values[k]) else "—" for k, _, f in COLUMNS]
        lines.append(f"| {r.body} | {r.seed} | {r.label} | " + " | ".join(cells) + " |")
    for body in dict.fromkeys(r.body for r in rows):
        mine = [r for r in rows if r.body == body]
        cells = []
        for k, _, f in COLUMNS:
            v = np.array([r.values[k] for r in mine])
            if not np.isfinite(v).any():
                cells.append("—")  # e.g. a fall's cost of transport: nothing to average
                continue
            spread = f" ± {np.nanstd(v, ddof=1):{f}}" if np.isfinite(v).sum() > 1 else ""  # one seed has no sd
            cells.append(f"{np.nanmean(v):{f}}{spread}")
        walks = sum(r.walks() for r in mine)
        seeds = f"mean ± sd of {len(mine)}" if len(mine) > 1 else "1 seed, no sd"
        lines.append(f"| **{body}** | {seeds} | {walks}/{len(mine)} walk or run | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def comparison_bars(rows: list[SeedRow]) -> list[str]:
    """The comparison's bars, each with its measured value and pass or MISS."""
    out = []
    for body in ("passive", "torque"):
        mine = [r for r in rows if r.body == body]
        if mine:
            walks = sum(r.walks() for r in mine)
            out.append(
                f"- {body}: {walks} of {len(mine)} seeds walk or run by every bar "
                f"({'pass' if walks >= 2 else 'MISS'}: at least 2 of 3)"
            )
    walking = [r for r in rows if r.walks()]
    if walking:
        med = max(r.values["grf_median"] for r in walking)
        p99 = max(r.values["grf_p99"] for r in walking)
        ok = med <= GRF_MEDIAN and p99 <= GRF_P99
        out.append(
            f"- peak vertical force of the seeds that walk or run: median ≤ {med:.2f} BW (bar {GRF_MEDIAN}), "
            f"p99 ≤ {p99:.2f} BW (bar {GRF_P99}): {'pass' if ok else 'MISS'}"
        )
    means = {b: [r.values["energy_kj"] for r in rows if r.body == b] for b in ("passive", "torque")}
    if all(means.values()):
        ratio = float(np.mean(means["passive"]) / np.mean(means["torque"]))
        ok = RATIO[0] <= ratio <= RATIO[1]
        out.append(
            f"- energy ratio passive / torque of the seed means: {ratio:.2f} (bar {RATIO[0]}-{RATIO[1]}; "
            f"the paper 17.0 / 63.6 = 0.27): {'pass' if ok else 'MISS'}"
        )
    return out


def _mean_of(rows: list[SeedRow], body: str) -> tuple[float, float, str] | None:
    """Seed means of energy and cost of transport, and the commonest gait label, of one body's rows."""
    mine = [r for r in rows if r.body == body]
    if not mine:
        return None
    labels = [r.label for r in mine]
    energy = float(np.mean([r.values["energy_kj"] for r in mine]))
    cot = float(np.mean([r.values["cot"] for r in mine]))
    return energy, cot, _commonest(labels)


def _s(subject: str) -> str:
    """The verb ending for one of the grid's two properties: "the springs keep", "back-drivability keeps"."""
    return "" if subject == "the springs" else "s"


def ablation_conclusion(
    walk: list[SeedRow], ablations: list[SeedRow], springs_only: str, backdrivable_only: str
) -> str:
    """Two sentences, from the seed means, on springs against back-drivability: each ablation's energy beside the
    two paper bodies', then how much of the passive model's saving over the torque model each property keeps on
    its own. An ablation that did not learn to move (no walk, run or hop) says nothing on energy and is named so."""
    means = {
        "passive": _mean_of(walk, "passive"),
        "torque": _mean_of(walk, "torque"),
        springs_only: _mean_of(ablations, springs_only),
        backdrivable_only: _mean_of(ablations, backdrivable_only),
    }
    missing = [k for k, v in means.items() if v is None]
    if missing:
        return "The grid's conclusion waits for: " + ", ".join(missing) + "."
    (ep, cp, lp), (et, ct, lt) = means["passive"], means["torque"]
    (es, cs, ls), (eb, cb, lb) = means[springs_only], means[backdrivable_only]
    cs, cb, cp, ct = (f"{c:.2f}" if np.isfinite(c) else "—" for c in (cs, cb, cp, ct))  # no distance: no CoT
    first = (
        f"Keeping the springs but losing the hip's back-drivability ({springs_only}) spends {es:.1f} kJ per "
        f"episode (cost of transport {cs}, {ls}), and keeping back-drivability but losing the springs "
        f"({backdrivable_only}) {eb:.1f} kJ ({cb}, {lb}), against {ep:.1f} kJ ({cp}, {lp}) for the "
        f"passive model, which has both, and {et:.1f} kJ ({ct}, {lt}) for the torque model, which has neither."
    )
    gap = et - ep
    alone = {"the springs": (springs_only, es, ls), "back-drivability": (backdrivable_only, eb, lb)}
    moved = {k: v for k, v in alone.items() if v[2] in (WALK, RUN, HOP)}
    kept = {k: 100 * (et - e) / gap for k, (_, e, _) in moved.items()}
    still = [f"{k} alone ({name}: {label})" for k, (name, _, label) in alone.items() if k not in moved]
    if not moved:
        second = f"Neither {' nor '.join(still)} learned to move, so the grid says nothing yet on energy."
    else:
        parts = [f"{k} alone keep{_s(k)} {kept[k]:.0f} % ({alone[k][2]})" for k in moved]
        saving = f"Of the passive model's {gap:.1f} kJ saving over the torque model, " + " and ".join(parts)
        if still:
            only = next(iter(moved))
            second = f"{saving}, while {still[0]} did not learn to move, so on these seeds only {only} "
            second += f"let{_s(only)} the body move at all"
        else:
            larger = max(kept, key=lambda k: kept[k])
            second = f"{saving}, so on these seeds {larger} carr{'ies' if _s(larger) else 'y'} more of it"
        hops = [alone[k][0] for k in moved if alone[k][2] == HOP]
        second += f"; {', '.join(hops)} hopped, which is not a walking figure." if hops else "."
    return first + " " + second


def model_free_beside(walk: list[SeedRow], ppo: list[SeedRow], steps: int, ppo_steps: int) -> list[str]:
    """Per body, DreamerV2's seed means beside PPO's: return, gait labels, env steps and training minutes."""
    lines = []
    for body in ("passive", "torque"):
        dreamer, model_free = [r for r in walk if r.body == body], [r for r in ppo if r.body == body]
        if not (dreamer and model_free):
            continue

        def said(rows: list[SeedRow], budget: int) -> str:
            ret = float(np.mean([r.values["return"] for r in rows]))
            minutes = float(np.mean([r.values["train_min"] for r in rows]))
            labels = "/".join(sorted({r.label for r in rows}))
            return f"{ret:.1f} ({labels}) in {budget:,} env steps and {minutes:.0f} min"

        lines.append(f"- {body}: DreamerV2 {said(dreamer, steps)}; PPO {said(model_free, ppo_steps)}.")
    return lines


def beside_paper(walk: list[SeedRow], rows: list[SeedRow], base: dict[str, str], paper_is: str) -> list[str]:
    """Per variant recipe, its seed means beside the paper body it extends (`base`: row body -> paper body, and
    `paper_is` says what the paper body has that the variant changes, e.g. "the paper's reward"): gait labels,
    alternation, peak vertical ground force and energy, so the page says whether the change moved the gait or
    only the number."""
    lines = []
    for name, body in base.items():
        mine, paper = [r for r in rows if r.body == name], [r for r in walk if r.body == body]
        if not (mine and paper):
            continue

        def said(rows: list[SeedRow]) -> str:
            labels = "/".join(sorted({r.label for r in rows}))
            alternation, grf, energy = (
                float(np.mean([r.values[k] for r in rows])) for k in ("alternation", "grf_median", "energy_kj")
            )
            return f"{labels}, alternation {alternation:.2f}, peak vGRF median {grf:.1f} BW, {energy:.1f} kJ"

        lines.append(f"- {name}: {said(mine)}; {paper_is} on the same body: {said(paper)}.")
    return lines
