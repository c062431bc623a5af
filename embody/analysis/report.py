"""The report: groups runs by recipe name, draws every figure of the paper's Results, and writes report.md/html.

Each section reads what the runs hold; what is absent (no eval/, no TensorBoard losses, no human curve for a
joint) is listed in the report rather than skipped in silence.
"""

from __future__ import annotations

import html
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from embody.analysis import curves, energy, gait, human, limit_cycles, media, slopes, stability, style
from embody.analysis.bands import Band
from embody.analysis.rundata import Run, find_runs, load_npz, read_losses
from embody.rundir import RunDir

FINAL_EPISODES = 3  # episodes at each end of training for the recurrence rate and the metrics.csv energy
UMAP_EPISODES = 12  # saved episodes per UMAP panel, evenly spread over training
EXPECTED_LOSSES = ("reconstruction", "reward", "kl")
HumanRefs = str | Path | Mapping[str, str | Path] | None


def _table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _pm(values: Sequence[float], fmt: str = ".2f") -> str:
    mean, sd = energy.mean_sd([v for v in values if np.isfinite(v)])
    return "—" if np.isnan(mean) else f"{mean:{fmt}} ± {sd:{fmt}}"


def _slug(name: str) -> str:
    """A recipe name made safe as part of a file name."""
    return re.sub(r"[^\w.-]", "_", name)


def _speed_title(speed: float) -> str:
    return f"{human.gait_of_speed(speed)} {speed:g} m/s"


class _Report:
    """Accumulates Markdown sections and figure files for one report directory."""

    def __init__(self, out_dir: Path, colours: dict[str, str]) -> None:
        self.out = out_dir
        self.colours = colours
        self.md: list[str] = []
        self.missing: list[str] = []

    def save(self, fig: Figure, name: str, caption: str) -> None:
        fig.savefig(self.out / name, dpi=100)
        self.md.append(f"![{caption}]({name})\n\n*{caption}*\n")

    def section(self, title: str, *paragraphs: str) -> None:
        self.md.append(f"## {title}\n")
        self.md.extend(p + "\n" for p in paragraphs)


def _first_file(rep: _Report, name: str, runs: list[Run], file: str, what: str) -> tuple[Run, dict] | None:
    """The first run of a group that has the RunDir file `file`, with its arrays; else a missing-data note."""
    for run in runs:
        path = getattr(RunDir(run.path), file)
        if path.is_file():
            return run, load_npz(path)
    rel = getattr(RunDir(Path(".")), file)
    rep.missing.append(f"{name}: no {rel}, no {what}")
    return None


def _typical_episode(run: Run) -> dict[str, np.ndarray] | None:
    """Level-ground eval episode 0 if it has joint angles and contacts, else the last saved training episode."""
    level = run.eval_slopes().get(0, [])
    candidates = [load_npz(level[0])] if level else []
    files = run.episode_files()
    candidates += [load_npz(files[-1])] if files else []
    for ep in candidates:
        if {"joint_angles", "angles", "contacts"} <= ep.keys():
            return ep
    return None


def _human_reference(speed: float, user: HumanRefs) -> human.HumanReference:
    """The packaged reference for the gait, with the user's joints (for that gait or for all) replacing its own."""
    gait_name = human.gait_of_speed(speed)
    ref = human.builtin_reference(gait_name)
    if user is None:
        return ref
    paths = {"walking": user, "running": user} if isinstance(user, str | Path) else user
    return ref.merged_with(human.load_reference(paths[gait_name])) if gait_name in paths else ref


def _learning_curves(rep: _Report, groups: dict[str, list[Run]]) -> None:
    panels: dict[str, dict[str, tuple[str, Band]]] = {}
    for name, runs in groups.items():
        series = [(r.metrics["env_step"], r.metrics["return"]) for r in runs if len(r.metrics.get("return", []))]
        if series:
            panels.setdefault(_speed_title(runs[0].speed), {})[name] = (rep.colours[name], curves.seed_band(series))
        else:
            rep.missing.append(f"{name}: metrics.csv has no episodes, no learning curve")
    rep.section("Learning curves", "Episode return against env steps, mean ± sd over seeds (paper Fig. 3).")
    if panels:
        rep.save(
            curves.plot_learning_curves(panels), "learning_curves.png", "Learning curves: passive red, torque blue"
        )


def _world_model(rep: _Report, groups: dict[str, list[Run]]) -> None:
    rep.section(
        "World model",
        "Reconstruction, reward and KL losses (and any other world-model loss logged) from TensorBoard, "
        "mean ± sd over seeds; then open-loop predictions: real frames above the world model's, imagined from "
        "context frames and the actions taken.",
    )
    losses: dict[str, dict[str, tuple[str, Band]]] = {}
    for name, runs in groups.items():
        per_run = [lr for r in runs if (lr := read_losses(RunDir(r.path).tb))]
        tags = sorted({t for lr in per_run for t in lr if curves.world_model_loss(t)})
        for tag in tags:
            band = curves.seed_band([lr[tag] for lr in per_run if tag in lr])
            losses.setdefault(tag, {})[name] = (rep.colours[name], band)
        found = {curves.world_model_loss(t) for t in tags}
        absent = [k for k in EXPECTED_LOSSES if k not in found]
        if absent:
            rep.missing.append(f"{name}: no TensorBoard scalar for the {', '.join(absent)} loss in tb/")
    if losses:
        rep.save(curves.plot_losses(losses), "world_model_losses.png", "World-model losses over training")
    for name, runs in groups.items():
        if (found := _first_file(rep, name, runs, "openloop", "open-loop predictions")) is None:
            continue
        run, data = found
        context = int(data.get("context", 5))
        fig = media.openloop_strip(data["real"], data["imagined"], context, title=f"{name} ({run.path.name})")
        rep.save(
            fig,
            f"openloop_{_slug(name)}.png",
            f"{name}: real (top) and imagined (bottom) from {context} context frames",
        )
        media.write_openloop_video(data["real"], data["imagined"], rep.out / f"openloop_{_slug(name)}.mp4")
        rep.md.append(f"[open-loop video](openloop_{_slug(name)}.mp4)")


def _limit_cycles(rep: _Report, groups: dict[str, list[Run]]) -> None:
    panels: dict[str, limit_cycles.Projection] = {}
    rows = []
    for name, runs in groups.items():
        first, final = [], []
        for run in runs:
            files = run.episode_files()
            eps = [load_npz(f) for f in files[:FINAL_EPISODES] + files[-FINAL_EPISODES:]]
            eps = [e for e in eps if "joint_angles" in e]
            first += [limit_cycles.recurrence_rate(e["joint_angles"]) for e in eps[:FINAL_EPISODES]]
            final += [limit_cycles.recurrence_rate(e["joint_angles"]) for e in eps[-FINAL_EPISODES:]]
        if not final:
            rep.missing.append(f"{name}: no saved episodes with joint_angles, no limit-cycle analysis")
            continue
        if any(len(r.episode_files()) < 2 * FINAL_EPISODES for r in runs):
            rep.missing.append(
                f"{name}: fewer than {2 * FINAL_EPISODES} saved episodes in a run, so its first and "
                "final episodes overlap in the recurrence table"
            )
        rows.append([name, runs[0].label, len(runs), _pm(first, ".3f"), _pm(final, ".3f")])
        run = runs[0]
        files = run.episode_files()
        chosen = [files[i] for i in media.evenly_spaced(len(files), UMAP_EPISODES)]
        eps = [(f, load_npz(f)) for f in chosen]
        eps = [(f, e) for f, e in eps if "joint_angles" in e]
        if eps:
            steps = [run.episode_env_step(f, e) for f, e in eps]
            joints = [e["joint_angles"] for _, e in eps]
            panels[f"{name} ({run.path.name})"] = limit_cycles.project_episodes(joints, steps)
    rep.section(
        "Limit cycles",
        "UMAP projection of the body's joint angles of episodes saved across training, coloured by training progress "
        "(paper Fig. 4; one seed per group). Recurrence rate: fraction of state pairs at least 20 steps (1 s) "
        "apart that lie within ε = 0.4·√n (n joints) after z-scoring each joint, per episode, mean ± sd over the "
        f"first and the last {FINAL_EPISODES} saved episodes of every seed. Higher = more periodic; a robot "
        "standing still scores 1.",
    )
    if rows:
        rep.md.append(
            _table(["group", "model", "runs", "recurrence, first episodes", "recurrence, final episodes"], rows)
        )
    if panels:
        rep.save(limit_cycles.plot_limit_cycles(panels), "limit_cycles.png", "Trajectories across training (UMAP)")


def _gait(rep: _Report, groups: dict[str, list[Run]], user: HumanRefs) -> None:
    rep.section(
        "Gait",
        "Gait cycle = right-foot strike to the next (rising edges of the right contact, 1-step flickers ignored). "
        "Joint curves: right leg, mean ± sd over the last 5 strides of a typical episode (level-ground eval "
        "episode 0, else the last saved training episode); foot angle = ankle + foot joint, compared with the "
        "human ankle (paper Fig. 7).",
    )
    rows, ref_rows = [], []
    for name, runs in groups.items():
        typical = [(r, ep) for r in runs if (ep := _typical_episode(r)) is not None]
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
                _pm([p.mean_s for p in periods], ".3f"),
                _pm([p.n_cycles for p in periods], ".1f"),
                _pm(walked, ".1f"),
                f"{paper:g}" if paper else "—",
            ]
        )
        ref = _human_reference(runs[0].speed, user)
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
        rep.save(fig, f"gait_{_slug(name)}.png", f"{name}: footprints and right-leg joint angles vs human (black)")
    if rows:
        headers = ["group", "model", "v_d (m/s)", "runs", "period (s)", "cycles", "distance (m)", "paper (s)"]
        rep.md.append(_table(headers, rows))
        rep.md.append("Paper periods are for the passive model; humans: 0.9 s walking, 0.7 s running.\n")
    if ref_rows:
        rep.md.append("Human reference curves used:\n\n" + _table(["group", "gait", "joint", "source"], ref_rows))


def _gait_labels(rep: _Report, groups: dict[str, list[Run]]) -> None:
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
                    _pm([m.strikes_r for m in metrics], ".0f"),
                    _pm([m.strikes_l for m in metrics], ".0f"),
                    _pm([m.alternation for m in metrics]),
                    _pm([m.flight for m in metrics]),
                    _pm([m.stride_m for m in metrics]),
                    _pm([m.peak_grf_median for m in metrics]),
                    _pm([m.upright for m in metrics]),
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
        rep.md.append(_table(headers, rows))


def _run_energy(run: Run) -> tuple[energy.EpisodeEnergy, str] | None:
    """A run's energy and its source: mean over level-ground eval episodes, else its last training episodes."""
    eps = [e for e in map(load_npz, run.eval_slopes().get(0, [])) if {"work_abs", "work_pos"} <= e.keys()]
    if eps:
        es = [energy.energy_from_work(e["work_abs"], e["work_pos"]) for e in eps]
        return energy.EpisodeEnergy(*np.mean([[e.abs_kj, e.positive_kj] for e in es], axis=0)), "eval"
    if len(run.metrics.get("energy_kj", [])):
        tail = slice(-FINAL_EPISODES, None)
        pos = run.metrics.get("positive_work_kj", np.full(len(run.metrics["energy_kj"]), np.nan))
        return energy.EpisodeEnergy(
            float(np.mean(run.metrics["energy_kj"][tail])), float(np.mean(pos[tail]))
        ), "metrics"
    return None


def _energy(rep: _Report, groups: dict[str, list[Run]]) -> None:
    rows, sources = [], set()
    for name, runs in groups.items():
        per_run = [found for run in runs if (found := _run_energy(run)) is not None]
        sources.update(src for _, src in per_run)
        if per_run:
            rows.append(energy.energy_row(name, runs[0].speed, runs[0].body, [e for e, _ in per_run]))
        else:
            rep.missing.append(f"{name}: no energy (no eval/slope+0 and no energy_kj in metrics.csv)")
    rep.section(
        "Energy",
        "Actuator work per 25 s episode, mean ± sd over runs (one value per run). The paper's numbers are compared "
        "with Σ|P|·dt over every actuator; positive work Σmax(P, 0)·dt is given beside it. Per run: the mean over "
        "its level-ground eval episodes when eval/ exists"
        + (
            f", else the mean of its last {FINAL_EPISODES} training episodes in metrics.csv"
            if "metrics" in sources
            else ""
        )
        + ".",
    )
    if rows:
        rep.md.append(energy.energy_table_markdown(rows))
    damped = []
    for name, runs in groups.items():
        eps = [e for run in runs for e in map(load_npz, run.eval_slopes().get(0, [])) if "damping_work" in e]
        if eps:
            shares = [energy.damping_share(e["work_abs"], e["damping_work"]) for e in eps]
            damped.append((name, runs[0].speed, runs[0].body, shares))
    if damped:
        rep.md.append(
            "\nHow much of that work the dampers absorb (level-ground eval episodes): the servo viscosity is a "
            "modelling choice (docs/physics.md), and it sets most of the torque model's energy.\n"
        )
        rep.md.append(energy.damping_table_markdown(damped))


def _stability(rep: _Report, groups: dict[str, list[Run]]) -> None:
    rep.section(
        "Limit-cycle stability",
        "Poincaré section at each right-foot touchdown of a run's level-ground eval episodes: pelvis height and ẋ, "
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
            found = stability.return_map([stability.episode_sections(e, run.episode_dt(e)) for e in eps])
            fitted = found.dimension > 0
            rows.append(
                [
                    name,
                    run.path.name,
                    found.sections,
                    found.dimension,
                    f"{found.max_multiplier:.2f}" if fitted else "—",
                    ("yes" if found.stable else "no") if fitted else "— (too few sections that vary)",
                    _pm([stability.episode_cot(e) for e in eps]),
                ]
            )
    if rows:
        headers = ["group", "run", "sections", "dimension", "max \\|multiplier\\|", "stable", "cost of transport"]
        rep.md.append(_table(headers, rows))


def _slopes(rep: _Report, groups: dict[str, list[Run]]) -> None:
    rep.section(
        "Slopes",
        "Pelvis x over time on each slope (solid) against level ground (dashed), mean ± sd over seeds of each "
        "seed's mean over its eval episodes (paper Fig. 8). Distance = final pelvis x − initial.",
    )
    by_speed: dict[float, dict[str, list[Run]]] = {}
    for name, runs in groups.items():
        by_speed.setdefault(runs[0].speed, {})[name] = runs
    distances: dict[tuple[str, str, float], list[float]] = {}
    for speed, speed_groups in by_speed.items():
        bands: dict[tuple[str, float], Band] = {}
        shown = {}
        for name, runs in speed_groups.items():
            traces: dict[float, list[np.ndarray]] = {}
            dt = runs[0].dt
            for run in runs:
                for angle, files in run.eval_slopes().items():
                    eps = [e for e in map(load_npz, files) if "root" in e]
                    if not eps:
                        continue
                    dt = run.episode_dt(eps[0])
                    traces.setdefault(angle, []).append(
                        slopes.x_band([slopes.progress_x(e["root"]) for e in eps], dt).mean
                    )
                    distances.setdefault((name, run.label, angle), []).append(
                        float(np.mean([slopes.distance(e["root"]) for e in eps]))
                    )
            if not traces:
                rep.missing.append(f"{name}: no eval/slope*/ episodes, no slope analysis")
                continue
            shown[name] = rep.colours[name]
            bands.update({(name, angle): slopes.x_band(tr, dt) for angle, tr in traces.items()})
        if bands:
            fig = slopes.plot_slopes(bands, shown, _speed_title(speed))
            rep.save(fig, f"slopes_{speed:g}.png", f"Pelvis x on slopes, {_speed_title(speed)}")
    if distances:
        rep.md.append(slopes.distance_table_markdown(distances))


def _snapshots(rep: _Report, groups: dict[str, list[Run]]) -> None:
    rep.section("Snapshots", "Frames of a typical level-ground episode (paper Figs. 5 and 6).")
    for name, runs in groups.items():
        if (found := _first_file(rep, name, runs, "snapshots", "snapshots")) is None:
            continue
        run, data = found
        fig = media.snapshot_strip(data["frames"], run.episode_dt(data), title=f"{name} ({run.path.name})")
        rep.save(fig, f"snapshots_{_slug(name)}.png", f"{name}: snapshots")


ATTRIBUTION = "\n".join(
    [
        "## Data and citations\n",
        "Human reference curves (CC BY 4.0; provenance in `embody/data/PROVENANCE.md`):\n",
        f"- Walking (ankle only): {human.CITATIONS['walking']}",
        f"- Running (hip, knee, ankle): {human.CITATIONS['running']}",
        "- Paper values: the passive-biped model-based RL paper's Results (energy, gait periods).\n",
    ]
)


def _inline(line: str) -> str:
    text = html.escape(line).replace("\\|", "&#124;")
    text = re.sub(r"!\[([^]]*)\]\(([^)]+)\)", r'<img alt="\1" src="\2">', text)
    text = re.sub(r"\[([^]]*)\]\(([^)]+)\)", r'<a href="\2">\1</a>', text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", text)
    return re.sub(r"\*([^*]+)\*", r"<i>\1</i>", text)


def _to_html(markdown: str) -> str:
    """A minimal rendering of the Markdown this module writes: headings, tables, images, links, lists."""
    out, in_table = [], False
    for line in markdown.splitlines():
        if line.startswith("|"):
            if not re.fullmatch(r"\|(-+\|)+", line):
                cells = "".join(f"<td>{c.strip()}</td>" for c in _inline(line).split("|")[1:-1])
                out.append(("" if in_table else "<table border=1>") + f"<tr>{cells}</tr>")
                in_table = True
            continue
        if in_table:
            out.append("</table>")
            in_table = False
        if m := re.match(r"(#+) (.*)", line):
            out.append(f"<h{len(m.group(1))}>{html.escape(m.group(2))}</h{len(m.group(1))}>")
        elif line.startswith("- "):
            out.append(f"<li>{_inline(line[2:])}</li>")
        elif line:
            out.append(f"<p>{_inline(line)}</p>")
    return "<!doctype html><meta charset=utf-8><title>embody report</title>\n" + "\n".join(out) + "\n"


def write_report(run_dirs: Sequence[str | Path], out_dir: str | Path, human_reference: HumanRefs = None) -> Path:
    """Analyse the runs and write figures, report.md and report.html into `out_dir`; returns report.md's path.

    `human_reference` is a CSV path applied to every gait, or a mapping {'walking'|'running': path}; its joints
    replace the packaged ones for that gait.
    """
    runs = find_runs([Path(p) for p in run_dirs])
    groups: dict[str, list[Run]] = {}
    for run in sorted(runs, key=lambda r: (r.speed, r.body or "~", r.name, r.path.name)):
        groups.setdefault(run.name, []).append(run)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rep = _Report(out, style.group_colours([(n, rs[0].body) for n, rs in groups.items()]))
    rep.md.append("# embody report\n")
    rep.md.append(
        _table(
            ["group", "model", "v_d (m/s)", "runs"],
            [[n, rs[0].label, f"{rs[0].speed:g}", ", ".join(r.path.name for r in rs)] for n, rs in groups.items()],
        )
        + "\n"
    )
    # The order of the paper's Results (Figs. 3–8), then what the world model learned.
    _learning_curves(rep, groups)
    _limit_cycles(rep, groups)
    _snapshots(rep, groups)
    _gait(rep, groups, human_reference)
    _gait_labels(rep, groups)
    _energy(rep, groups)
    _stability(rep, groups)
    _slopes(rep, groups)
    _world_model(rep, groups)
    rep.section("Missing data", "\n".join("- " + m for m in rep.missing) or "Nothing missing.")
    rep.md.append(ATTRIBUTION)
    text = "\n\n".join(chunk.strip() for chunk in rep.md) + "\n"
    (out / "report.md").write_text(text, encoding="utf-8")
    (out / "report.html").write_text(_to_html(text), encoding="utf-8")
    return out / "report.md"
