"""Report sections on training: learning curves, the world model's losses and predictions, limit cycles."""

from __future__ import annotations

from embody.analysis import curves, limit_cycles, media
from embody.analysis.bands import Band
from embody.analysis.report.document import FINAL_EPISODES, Report, first_file, pm, slug, speed_title, table
from embody.analysis.rundata import Run, load_npz, read_losses
from embody.rundir import RunDir

UMAP_EPISODES = 12  # saved episodes per UMAP panel, evenly spread over training
EXPECTED_LOSSES = ("reconstruction", "reward", "kl")


def learning_curves(rep: Report, groups: dict[str, list[Run]]) -> None:
    panels: dict[str, dict[str, tuple[str, Band]]] = {}
    for name, runs in groups.items():
        series = [(r.metrics["env_step"], r.metrics["return"]) for r in runs if len(r.metrics.get("return", []))]
        if series:
            panels.setdefault(speed_title(runs[0].speed), {})[name] = (rep.colours[name], curves.seed_band(series))
        else:
            rep.missing.append(f"{name}: metrics.csv has no episodes, no learning curve")
    rep.section("Learning curves", "Episode return against env steps, mean ± sd over seeds (paper Fig. 3).")
    if panels:
        rep.save(
            curves.plot_learning_curves(panels), "learning_curves.png", "Learning curves: passive red, torque blue"
        )


def world_model(rep: Report, groups: dict[str, list[Run]]) -> None:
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
        if (found := first_file(rep, name, runs, "openloop", "open-loop predictions")) is None:
            continue
        run, data = found
        context = int(data.get("context", 5))
        fig = media.openloop_strip(data["real"], data["imagined"], context, title=f"{name} ({run.path.name})")
        rep.save(
            fig,
            f"openloop_{slug(name)}.png",
            f"{name}: real (top) and imagined (bottom) from {context} context frames",
        )
        media.write_openloop_video(data["real"], data["imagined"], rep.out / f"openloop_{slug(name)}.mp4")
        rep.md.append(f"[open-loop video](openloop_{slug(name)}.mp4)")


def limit_cycle_section(rep: Report, groups: dict[str, list[Run]]) -> None:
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
        rows.append([name, runs[0].label, len(runs), pm(first, ".3f"), pm(final, ".3f")])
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
            table(["group", "model", "runs", "recurrence, first episodes", "recurrence, final episodes"], rows)
        )
    if panels:
        rep.save(limit_cycles.plot_limit_cycles(panels), "limit_cycles.png", "Trajectories across training (UMAP)")
