"""Walking from pixels, as the paper's agents learn: the passive model seeing only the 64×64 grayscale camera.

One `embody sweep` of presets/pixels/passive_walk.yaml (and torque_walk.yaml with --torque) for the seed, through
the local executor, one job per core; then `embody eval` on level ground and the paper's slopes, `embody analyze`
into docs/results/pixels/ (its world-model section holds the open-loop predictions beside the real frames), and
docs/results/pixels.md: the state benchmark's table, gait labels and bars, the pixel run's learning curve beside
the state run of the same body and seed in one figure, and links to the open-loop strips and videos. Nothing but
the budget, the seed, the jobs and the output folder is passed to `embody run`: what trains is what the presets
say (their header gives the measured time per step: about 5 hours for 200,000 steps on one core).

Rerunning the same command resumes: a finished run is skipped, an interrupted one resumes from its checkpoint.

    python benchmarks/walk_from_pixels.py [--torque] [--seed 0] [--steps 200000] [--state-run DIR]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import time
from pathlib import Path

from embody.analysis.curves import plot_runs_beside
from embody.analysis.gait import LABEL_RULE
from embody.analysis.results import BARS, SeedRow, comparison_bars, seed_row, seed_table
from embody.analysis.rundata import read_metrics
from embody.rundir import RunDir
from embody.sweep.benchmark import (
    EVAL_EPISODES,
    analyze,
    benchmark_env,
    cpu_name,
    evaluate_once,
    preset_run,
    sweep_command,
)

ROOT = Path(__file__).resolve().parents[1]
PRESETS = {"passive": ROOT / "presets/pixels/passive_walk.yaml", "torque": ROOT / "presets/pixels/torque_walk.yaml"}
STATE_RUNS = ROOT / "runs" / "walk_from_state" / "passive_walk_state"  # benchmarks/walk_from_state.py's


def _presets(args: argparse.Namespace) -> dict[str, Path]:
    return {b: p for b, p in PRESETS.items() if b == "passive" or args.torque}


def command(args: argparse.Namespace) -> list[str]:
    """The one sweep: the bodies' pixel presets, the seed, the budget, the jobs and the folder."""
    return sweep_command(list(_presets(args).values()), args.seed, args.steps, args.jobs, args.out, args.set)


def _columns(run: RunDir) -> tuple[dict, dict]:
    metrics = read_metrics(run.metrics) if run.metrics.is_file() else {}
    return metrics, read_metrics(run.eval_log) if run.eval_log.is_file() else {}


def curves_figure(pixels: RunDir, state: RunDir, seed: int, out: Path) -> list[str]:
    """The pixel run's learning curve beside the state run's in one figure; the page's lines about it."""
    runs = {"pixels": _columns(pixels)}
    lines = []
    if len(_columns(state)[0].get("return", ())):
        runs["state"] = _columns(state)
    else:
        shown = state.path.relative_to(ROOT) if state.path.is_relative_to(ROOT) else state.path
        lines.append(f"No state run at `{shown}` (`--state-run DIR`): the figure shows the pixel run alone.")
    plot_runs_beside(f"passive walk, seed {seed}: pixels and state", runs).savefig(out, dpi=100)
    lines.insert(0, f"![learning curves from pixels and from state]({out.name})\n")
    _, evals = runs["pixels"]
    if len(evals.get("return", ())):
        best = int(evals["return"].argmax())
        lines.append(
            f"Greedy evaluations of the pixel run: best {evals['return'][best]:.1f} at env step "
            f"{evals['env_step'][best]:,.0f}, last {evals['return'][-1]:.1f} at {evals['env_step'][-1]:,.0f}."
        )
    return lines


def bar_lines(rows: list[SeedRow]) -> list[str]:
    """Each seed against each bar of a walking seed (results.BARS and the gait label), pass or MISS."""
    out = []
    for r in rows:
        bars = ", ".join(f"{k} {r.values[k]:.2f} (bar {bar:g})" for k, bar in BARS.items())
        out.append(f"- {r.body} seed {r.seed}: {bars}, gait {r.label}: {'pass' if r.walks() else 'MISS'}")
    return out


def openloop_lines(report: Path) -> list[str]:
    """Links to the open-loop strips and videos `embody analyze` wrote (real frames above the imagined)."""
    lines = [f"![open-loop predictions]({report.name}/{p.name})\n" for p in sorted(report.glob("openloop_*.png"))]
    lines += [f"[open-loop video]({report.name}/{p.name})" for p in sorted(report.glob("openloop_*.mp4"))]
    return lines or ["No open-loop prediction was written (`embody eval` writes one for a pixel agent)."]


def write_page(args: argparse.Namespace, rows: list[SeedRow], figure: list[str], wall_min: float) -> Path:
    """docs/results/pixels.md from the evaluated rows, the learning-curve figure and the report's open-loop files."""
    page = args.results / "pixels.md"
    lines = [
        "# Walking from pixels: the paper's 64×64 grayscale camera on a 2-core CPU",
        "",
        f"Written by `python benchmarks/walk_from_pixels.py` ({args.steps:,} env steps, seed {args.seed}, the "
        f"shipped presets/pixels/ with no override, {cpu_name()}, {os.cpu_count()} cores; benchmark wall time "
        f"{wall_min:.0f} min). Greedy evaluation on level ground, {EVAL_EPISODES} episodes.",
        "",
        f"Gait labels ({LABEL_RULE}). A hop or a shuffle is not a walking result, whatever its return.",
        "",
        "## Walking (1.5 m/s) from pixels",
        "",
        seed_table(rows) if rows else "No run has finished yet.",
        "",
        *bar_lines(rows),
        *(comparison_bars(rows) if len({r.body for r in rows}) > 1 else []),
        "",
        "## Learning curve beside the state run",
        "",
        *figure,
        "",
        "## The world model's open-loop predictions",
        "",
        "Real frames (top) and the world model's (bottom), imagined from 5 context frames and the actions taken:",
        "",
        *openloop_lines(args.results / "pixels"),
        "",
        "The rest of the paper's figures for these runs: [the report](pixels/report.md).",
        "",
    ]
    page.write_text("\n".join(lines))
    return page


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--torque", action="store_true", help="train the torque model beside the passive one")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=200_000, help="env steps per run")
    parser.add_argument("--jobs", type=int, help="runs at once (default: one per body, at most one per core)")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "walk_from_pixels")
    parser.add_argument("--results", type=Path, default=ROOT / "docs" / "results")
    parser.add_argument("--state-run", type=Path, help="the state run to compare (default: walk_from_state's)")
    parser.add_argument("--set", action="append", default=[], help="a recipe override for every run (tests only)")
    parser.add_argument("--dry-run", action="store_true", help="print the sweep command and stop")
    args = parser.parse_args(argv)
    args.jobs = args.jobs or min(len(_presets(args)), os.cpu_count() or 1)
    if args.dry_run:
        print(" ".join(command(args)))
        return 0
    args.results.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    print("$", " ".join(command(args)), flush=True)
    subprocess.run(command(args), cwd=ROOT, check=True, env=benchmark_env())
    runs = {body: preset_run(args.out, p, args.seed, args.set) for body, p in _presets(args).items()}
    for run in runs.values():
        evaluate_once(run, ROOT)
    analyze(list(runs.values()), args.results / "pixels", ROOT)
    state = RunDir(args.state_run or STATE_RUNS / f"seed{args.seed}")
    figure = curves_figure(runs["passive"], state, args.seed, args.results / "pixels_vs_state.png")
    rows = [seed_row(run, body, args.seed) for body, run in runs.items()]
    page = write_page(args, rows, figure, (time.perf_counter() - start) / 60)
    print(page.read_text(), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
