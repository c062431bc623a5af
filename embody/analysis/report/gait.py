"""Report sections on the gait: cycles and joint angles against human data, gait labels, limit-cycle stability."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from embody.analysis import gait, human, slopes, stability
from embody.analysis.report.document import Report, pm, slug, table
from embody.analysis.rundata import Run, load_npz

HumanRefs = str | Path | Mapping[str, str | Path] | None


def typical_episode(run: Run) -> dict[str, np.ndarray] | None:
    """Level-ground eval episode 0 if it has joint angles and contacts, else the last saved training episode."""
    level = run.eval_slopes().get(0, [])
    candidates = [load_npz(level[0])] if level else []
    files = run.episode_files()
    candidates += [load_npz(files[-1])] if files else []
    for ep in candidates:
        if {"joint_angles", "angles", "contacts"} <= ep.keys():
            return ep
    return None


def human_reference(speed: float, user: HumanRefs) -> human.HumanReference:
    """The packaged reference for the gait, with the user's joints (for that gait or for all) replacing its own."""
    gait_name = human.gait_of_speed(speed)
    ref = human.builtin_reference(gait_name)
    if user is None:
        return ref
    paths = {"walking": user, "running": user} if isinstance(user, str | Path) else user
    return ref.merged_with(human.load_reference(paths[gait_name])) if gait_name in paths else ref


def gait_cycles(rep: Report, groups: dict[str, list[Run]], user: HumanRefs) -> None:
    rep.section(
        "Gait",
        "Gait cycle = right-foot strike to the next (rising edges of the right contact, 1-step flickers ignored). "
        "Joint curves: right leg, mean ± sd over the last 5 strides of a typical episode (level-ground eval "
        "episode 0, else the last saved training episode); foot angle = ankle + foot joint, compared with the "
        "human ankle (paper Fig. 7).",
    )
    rows, ref_rows = [], []
    for name, runs in groups.items():
        typical = [(r, ep) for r in runs if (ep := typical_episode(r)) is not None]
        if not typical:
            rep.missing.append(f"{name}: no episode with joint_angles, angles and contacts, no gait analysis")
            continue
        periods = [gait.gait_period(gait.foot_strikes(ep["contacts"][:, 0]), r.episode_dt(ep)) for r, ep in typical]
        paper = gait.PAPER_PERIOD_S.get(runs[0].speed) if runs[0].body == "passive" else None
        # Cycles and distance show whether the "gait" is walking at all: a fallen robot's contacts flicker too.
        walked = [slopes.distance(ep["root"]) for _, ep in typical if "root" in ep]
        rows.append(
            [
                name,
                runs[0].label,
                f"{runs[0].speed:g}",
                len(periods),
                pm([p.mean_s for p in periods], ".3f"),
                pm([p.n_cycles for p in periods], ".1f"),
                pm(walked, ".1f"),
                f"{paper:g}" if paper else "—",
            ]
        )
        ref = human_reference(runs[0].speed, user)
        run, ep = typical[0]
        for joint in run.angle_names:  # the body's declared angles, not the human's: a body may lack an ankle
            source = ref.sources.get(
                joint, "**none: not compared** (no measured curve available; give one with --human-reference)"
            )
            ref_rows.append([name, human.gait_of_speed(runs[0].speed), joint, source])
        dt = run.episode_dt(ep)
        profiles = gait.right_leg_profiles(ep["angles"], run.angle_names, gait.foot_strikes(ep["contacts"][:, 0]))
        if not profiles:
            rep.missing.append(f"{name}: fewer than two right-foot strikes in {run.path.name}, no joint curves")
        curves = {joint: c for joint, c in ref.curves.items() if joint in run.angle_names}
        fig = gait.plot_gait(ep["contacts"], dt, profiles, curves, rep.colours[name], f"{name} ({run.path.name})")
        rep.save(fig, f"gait_{slug(name)}.png", f"{name}: footprints and right-leg joint angles vs human (black)")
    if rows:
        headers = ["group", "model", "v_d (m/s)", "runs", "period (s)", "cycles", "distance (m)", "paper (s)"]
        rep.md.append(table(headers, rows))
        rep.md.append("Paper periods are for the passive model; humans: 0.9 s walking, 0.7 s running.\n")
    if ref_rows:
        rep.md.append("Human reference curves used:\n\n" + table(["group", "gait", "joint", "source"], ref_rows))


def gait_labels(rep: Report, groups: dict[str, list[Run]]) -> None:
    rep.section(
        "Gait labels",
        "From the per-substep ground record of each level-ground eval episode. Rule: " + gait.LABEL_RULE + ". "
        "A hop or a shuffle is not a walking result, whatever its return.",
    )
    rows = []
    for name, runs in groups.items():
        for run in runs:
            eps = [load_npz(f) for f in run.eval_slopes().get(0, [])]
            metrics = [m for ep in eps if (m := gait.episode_gait(ep, run.episode_dt(ep))) is not None]
            if not metrics:
                rep.missing.append(f"{name}: {run.path.name} has no level-ground eval episode with a gait record")
                continue
            labels = [m.label for m in metrics]
            rows.append(
                [
                    name,
                    run.path.name,
                    max(set(labels), key=labels.count),
                    f"{len(metrics)}",
                    pm([m.strikes_r for m in metrics], ".0f"),
                    pm([m.strikes_l for m in metrics], ".0f"),
                    pm([m.alternation for m in metrics]),
                    pm([m.flight for m in metrics]),
                    pm([m.stride_m for m in metrics]),
                    pm([m.peak_grf_median for m in metrics]),
                    pm([m.upright for m in metrics]),
                ]
            )
    if rows:
        headers = [
            "group",
            "run",
            "gait",
            "episodes",
            "strikes R",
            "strikes L",
            "alternation",
            "flight",
            "stride (m)",
            "peak vGRF per stride (BW, median)",
            "upright",
        ]
        rep.md.append(table(headers, rows))


def limit_cycle_stability(rep: Report, groups: dict[str, list[Run]]) -> None:
    rep.section(
        "Limit-cycle stability",
        "Poincaré section at each touchdown of the foot that strikes more, in a run's level-ground eval episodes: pelvis height and ẋ, "
        "the joint angles and their rates over one control step, interpolated back to the touchdown. Fixed point: "
        "the mean section after each episode's first 2; Floquet multipliers: the eigenvalues of the return map "
        "fitted by least squares in the z-scored principal components that hold 99 % of the sections' spread "
        "(docs/stability.md). Stable: every |multiplier| < 1. Cost of transport Σ|P|·dt / (m·g·d), mean ± sd "
        "over the episodes.",
    )
    rows = []
    for name, runs in groups.items():
        for run in runs:
            eps = [e for e in map(load_npz, run.eval_slopes().get(0, [])) if stability.SECTION_KEYS <= e.keys()]
            if not eps:
                rep.missing.append(
                    f"{name}: {run.path.name} has no level-ground eval episode with joint angles, "
                    "root and foot load, no limit-cycle stability"
                )
                continue
            if not all("mass" in e for e in eps):
                rep.missing.append(
                    f"{name}: {run.path.name}'s eval episodes carry no body mass, no cost of transport (evaluate again)"
                )
            foot = stability.section_foot(*(e["foot_load"] for e in eps))
            found = stability.return_map([stability.episode_sections(e, run.episode_dt(e), foot) for e in eps])
            fitted = found.dimension > 0
            rows.append(
                [
                    name,
                    run.path.name,
                    found.sections,
                    found.dimension,
                    f"{found.max_multiplier:.2f}" if fitted else "—",
                    ("yes" if found.stable else "no") if fitted else "— (too few sections that vary)",
                    pm([stability.episode_cot(e) for e in eps]),
                ]
            )
    if rows:
        headers = ["group", "run", "sections", "dimension", "max \\|multiplier\\|", "stable", "cost of transport"]
        rep.md.append(table(headers, rows))
