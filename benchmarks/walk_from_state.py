"""Walking, shown: trains the paper's passive and torque walkers from proprioceptive state, side by side.

One `embody run` process per body (presets/state/, the paper's bodies, action tables and rewards unchanged),
the same agent settings for both; then `embody eval` on level ground and the paper's slopes and `embody analyze`
on both. Prints a table per body and writes into docs/results/: the learning curves of both bodies in one
figure, a strip of frames of each learned gait, and results.md (the table, the settings and the wall times).

    .venv/bin/python benchmarks/walk_from_state.py [--steps 100000] [--out runs/walk_from_state]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from embody.analysis import gait, media  # noqa: E402
from embody.analysis.rundata import load_npz, read_metrics  # noqa: E402
from embody.recipe import load  # noqa: E402
from embody.rundir import RunDir  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BODIES = {"passive": "presets/state/passive_walk.yaml", "torque": "presets/state/torque_walk.yaml"}
COLOURS = {"passive": "tab:red", "torque": "tab:blue"}
SLOPES = ["-5", "-3", "0", "3"]
EVAL_EPISODES = 5
TRAIN_RATIO = 128.0
# The same for both bodies. DreamerV2's Atari learning rates (actor 4e-5) are tuned for 10^8 frames; at this
# budget the actor barely moves in a few thousand updates.
# The last three keep the agent defaults its recorded figures were made with (docs/results/walk_from_state.md),
# from before the CartPole check changed them.
AGENT = ("agent.model_lr=3e-4", "agent.actor_lr=2e-4", "agent.critic_lr=2e-4", "agent.return_norm=true",
         "agent.actor_entropy=3e-2", "agent.kl_free=1.0", "agent.obs_norm=false",
         "agent.slow_critic_update=100")  # fmt: skip
WHY = (
    "A tiny state update with its env steps took 0.23-0.27 s per process with both cores to the benchmark (0.7 s",
    "when shared with other jobs), so 128 replayed steps per env step (16,000 updates, ~65 min) fits 90 minutes",
    "with evaluation on an otherwise idle machine; the agent size stays tiny for the same reason. At 64 (8,000",
    "updates) the passive walker stayed upright 88 % (seed 0) and 91 % (seed 1) of the time: it never fell, but its",
    "crouched gait dipped under z0, so the remaining budget went to more updates per env step. The learning rates",
    "are raised from DreamerV2's Atari values (model 2e-4, actor 4e-5, critic 1e-4), which are tuned for",
    "10^8 frames, to 3e-4, 2e-4 and 2e-4; the same for both bodies. Returns are normalised (agent.return_norm,",
    "DreamerV3's): without it both bodies' policies collapsed onto a single action within 7,000-9,000 env",
    "steps (entropy 3.1 -> 0.2 nats), because the paper's dense rewards make advantages ~100x the entropy bonus.",
    "With it and the Atari entropy scale 1e-3 they still collapsed by 11,000 steps (0.01 nats; the passive model",
    "then stood still): the entropy scale is 3e-2, under which an action 0.2 (normalised) better is still",
    "preferred ~800:1.",
)


def _train(args: argparse.Namespace) -> dict[str, float]:
    """Start both runs at once (one process and one thread each) and wait; returns each run's wall time."""
    procs, started = {}, {}
    for body, recipe in BODIES.items():
        cmd = [sys.executable, "-m", "embody", "run", recipe, "--steps", str(args.steps), "--out", str(args.out),
               "--no-progress", "--set", "train.torch_threads=1", *sum((["--set", s] for s in _overrides(args)), [])]  # fmt: skip
        log = open(args.out / f"{body}.log", "a")  # noqa: SIM115 (closed when the process ends)
        print("$", " ".join(cmd), flush=True)
        started[body] = time.perf_counter()
        procs[body] = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, env=_env())
    wall = {}
    for body, proc in procs.items():
        if proc.wait() != 0:
            raise SystemExit(f"{body}: embody run failed, see {args.out / f'{body}.log'}")
        wall[body] = time.perf_counter() - started[body]
    return wall


def _overrides(args: argparse.Namespace) -> list[str]:
    """The same overrides for both bodies: the replay ratio, then the user's."""
    return [f"train.train_ratio={args.train_ratio}", *AGENT, *args.set]


def _commit() -> str:
    return subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()


def _env() -> dict[str, str]:
    return {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "OMP_NUM_THREADS": "1"}


def _run_dir(args: argparse.Namespace, body: str) -> RunDir:
    recipe = load(ROOT / BODIES[body], _overrides(args))
    return RunDir(args.out / recipe.name / f"seed{recipe.train.seed}")


def _evaluate(args: argparse.Namespace, runs: dict[str, RunDir]) -> None:
    for run in runs.values():
        cmd = [sys.executable, "-m", "embody", "eval", str(run.path), "--slopes", *SLOPES,
               "--episodes", str(EVAL_EPISODES)]  # fmt: skip
        subprocess.run(cmd, cwd=ROOT, check=True, env=_env(), stdout=subprocess.DEVNULL)
    report = args.out / "report"
    subprocess.run([sys.executable, "-m", "embody", "analyze", *(str(r.path) for r in runs.values()), "-o",
                    str(report)], cwd=ROOT, check=True, env=_env(), stdout=subprocess.DEVNULL)  # fmt: skip


def _run_minutes(run: RunDir) -> float:
    """The run's training time summed over its segments (``DONE``'s ``train_seconds``), so a resumed run counts
    its training and not the gap between the segments; a run from before that counter: its start to its DONE."""
    seconds = json.loads(run.done.read_text()).get("train_seconds")
    if seconds is not None:
        return float(seconds) / 60
    started = datetime.strptime(json.loads(run.meta.read_text())["started"], "%Y-%m-%dT%H:%M:%S%z")
    return (run.done.stat().st_mtime - started.timestamp()) / 60


def _row(run: RunDir, wall_s: float) -> dict[str, float]:
    """The level-ground greedy evaluation of a run, from its eval files."""
    recipe = load(run.recipe)
    z0 = recipe.rewards["pelvis_height"].z0
    with run.eval_summary.open(newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if float(r["slope"]) == 0]
    episodes = [load_npz(p) for p in run.eval_slopes()[0.0]]
    # Strikes of each foot (r, l), per episode: a one-legged hop shows as strikes on one foot only. The period
    # is that of the foot that strikes more often, a stride in a walk and a hop in a hop.
    feet = [[gait.foot_strikes(e["contacts"][:, k]) for k in range(2)] for e in episodes]
    strikes = np.array([[len(s) for s in ep] for ep in feet])
    periods = [gait.gait_period(max(ep, key=len), recipe.control.dt).mean_s for ep in feet]
    return {
        "return": float(np.mean([float(r["return"]) for r in rows])),
        "distance_m": float(np.mean([float(r["distance"]) for r in rows])),
        "episode_s": recipe.control.episode_steps * recipe.control.dt,
        "upright": float(np.mean([np.mean(e["root"][:, 1] >= z0) for e in episodes])),
        "energy_kj": float(np.mean([float(r["energy_kj"]) for r in rows])),
        "positive_work_kj": float(np.mean([float(r["positive_work_kj"]) for r in rows])),
        "period_s": float(np.nanmean(periods)) if np.isfinite(periods).any() else float("nan"),
        "strikes_r": float(strikes[:, 0].mean()),
        "strikes_l": float(strikes[:, 1].mean()),
        "wall_min": _run_minutes(run) if run.done.exists() else wall_s / 60,
        "updates": float(json.loads(run.done.read_text()).get("updates", "nan"))
        if run.done.exists()
        else float("nan"),
    }


def _figures(runs: dict[str, RunDir], results: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for body, run in runs.items():
        m = read_metrics(run.metrics)
        ax.plot(m["env_step"], m["return"], color=COLOURS[body], alpha=0.3)
        k = min(10, len(m["return"]))
        smooth = np.convolve(m["return"], np.ones(k) / k, mode="valid")
        ax.plot(m["env_step"][k - 1 :], smooth, color=COLOURS[body], label=f"{body} (running mean of {k})")
    ax.set(xlabel="env steps", ylabel="episode return", title="Learning from state, 2-core CPU")
    ax.legend()
    fig.tight_layout()
    fig.savefig(results / "learning_curves.png", dpi=100)
    plt.close(fig)
    for body, run in runs.items():
        data = load_npz(run.snapshots)
        fig = media.snapshot_strip(
            data["frames"], float(data["dt"]), title=f"{body}: learned gait, level ground"
        )
        fig.savefig(results / f"gait_{body}.png", dpi=100)
        plt.close(fig)


def _table(rows: dict[str, dict[str, float]]) -> str:
    episode_s = max(r["episode_s"] for r in rows.values())  # both bodies run the same episode length
    head = (f"| body | greedy return (5 ep.) | distance in {episode_s:g} s (m) | upright | Σ\\|F·v\\|dt (kJ) | positive work (kJ) "
            "| foot strikes r / l | gait period (s) | wall time (min) | updates |")  # fmt: skip
    lines = [head, "|---|---|---|---|---|---|---|---|---|---|"]
    for body, r in rows.items():
        lines.append(f"| {body} | {r['return']:.1f} | {r['distance_m']:.1f} | {100 * r['upright']:.0f} % | "
                     f"{r['energy_kj']:.2f} | {r['positive_work_kj']:.2f} | {r['strikes_r']:.0f} / {r['strikes_l']:.0f} | {r['period_s']:.2f} | {r['wall_min']:.0f} | {r['updates']:.0f} |")  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    """Train, evaluate, analyse, and print and save the table and figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="env steps per body")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "walk_from_state")
    parser.add_argument("--results", type=Path, default=ROOT / "docs" / "results")
    parser.add_argument("--set", action="append", default=[], help="recipe override for both bodies")
    parser.add_argument("--train-ratio", type=float, default=TRAIN_RATIO, help="replayed steps per env step")
    parser.add_argument("--skip-training", action="store_true", help="evaluate finished runs only")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    args.results.mkdir(parents=True, exist_ok=True)
    agent = load(ROOT / BODIES["passive"], _overrides(args)).agent
    train = load(ROOT / BODIES["passive"], _overrides(args)).train
    settings = (f"agent: {agent.type} size {agent.size}, {agent.model_dump(exclude_defaults=True, exclude={'type', 'size'})}; train: {args.steps} env steps, "
                f"{train.model_dump(exclude_defaults=True, exclude={'steps'})}; one process and one torch thread per body. "
                f"Why: {' '.join(line.strip('# ') for line in WHY)}")  # fmt: skip
    print(settings, flush=True)
    start = time.perf_counter()
    wall = {b: 0.0 for b in BODIES} if args.skip_training else _train(args)
    runs = {body: _run_dir(args, body) for body in BODIES}
    _evaluate(args, runs)
    rows = {body: _row(run, wall[body]) for body, run in runs.items()}
    _figures(runs, args.results)
    total = (time.perf_counter() - start) / 60
    table = _table(rows)
    print(table)
    what = "evaluation and figures only (--skip-training)" if args.skip_training else "benchmark"
    print(f"{what} wall time: {total:.0f} min")
    (args.results / "walk_from_state.md").write_text(
        f"{table}\n\nSettings: {settings}.\n\nWall time of the {what}: {total:.0f} min "
        f"(`python benchmarks/walk_from_state.py --steps {args.steps}`, commit {_commit()}).\n"
    )


if __name__ == "__main__":
    main()
