"""Report sections on what the gaits achieve: energy beside the paper's, slopes, snapshots."""

from __future__ import annotations

import numpy as np

from embody.analysis import energy, media, slopes
from embody.analysis.bands import Band
from embody.analysis.report.document import FINAL_EPISODES, Report, first_file, slug, speed_title
from embody.analysis.rundata import Run, load_npz


def run_energy(run: Run) -> tuple[energy.EpisodeEnergy, str] | None:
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


def energy_section(rep: Report, groups: dict[str, list[Run]]) -> None:
    rows, sources = [], set()
    for name, runs in groups.items():
        per_run = [found for run in runs if (found := run_energy(run)) is not None]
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


def slope_section(rep: Report, groups: dict[str, list[Run]]) -> None:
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
            fig = slopes.plot_slopes(bands, shown, speed_title(speed))
            rep.save(fig, f"slopes_{speed:g}.png", f"Pelvis x on slopes, {speed_title(speed)}")
    if distances:
        rep.md.append(slopes.distance_table_markdown(distances))


def snapshots(rep: Report, groups: dict[str, list[Run]]) -> None:
    rep.section("Snapshots", "Frames of a typical level-ground episode (paper Figs. 5 and 6).")
    for name, runs in groups.items():
        if (found := first_file(rep, name, runs, "snapshots", "snapshots")) is None:
            continue
        run, data = found
        fig = media.snapshot_strip(data["frames"], run.episode_dt(data), title=f"{name} ({run.path.name})")
        rep.save(fig, f"snapshots_{slug(name)}.png", f"{name}: snapshots")
