"""The pixel walking benchmark end to end at a tiny budget: the passive pixel preset trained through `embody
sweep`, evaluated on level ground and the slopes, analysed, and the page written from those evaluations with the
learning curve beside a state run and the open-loop predictions linked; and a check that the benchmark passes
nothing but the budget, the seed, the jobs and the folder to the runs.

The real budget (200,000 env steps, about 5 hours on this 2-core CPU) is `python benchmarks/walk_from_pixels.py`."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from embody.analysis.curves import plot_runs_beside

ROOT = Path(__file__).resolve().parents[1]
BENCH = [sys.executable, "benchmarks/walk_from_pixels.py"]
SETS = [
    "train.train_ratio=8",
    "control.episode_steps=50",
    "train.prefill_episodes=1",
    "agent.batch_size=4",
    "agent.batch_length=16",
    "train.checkpoint_every=200",
    "train.eval_every=100",
    "agent.compile=false",
]
SMALL = ["--steps", "200", *(a for s in SETS for a in ("--set", s))]


def _dry(*args: str) -> list[list[str]]:
    proc = subprocess.run([*BENCH, "--dry-run", *args], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    return [line.split() for line in proc.stdout.splitlines()]


def test_the_pixel_benchmark_passes_no_agent_or_train_override() -> None:
    """One sweep of the pixel presets with the seed, the 200,000-step budget, the jobs and the folder, no more."""
    [cmd] = _dry()
    recipes = cmd[cmd.index("sweep") + 1 : cmd.index("--seeds")]
    assert [Path(r).relative_to(ROOT).as_posix() for r in recipes] == ["presets/pixels/passive_walk.yaml"]
    assert [a for a in cmd if a.startswith("--")] == ["--seeds", "--steps", "--jobs", "--out"], cmd
    assert not any(a.startswith(("agent.", "train.")) for a in cmd)
    values = [cmd[cmd.index(flag) + 1] for flag in ("--seeds", "--steps", "--jobs")]
    assert values == ["0", "200000", "1"]
    [both] = _dry("--torque", "--seed", "3")
    bodies = [Path(r).name for r in both[both.index("sweep") + 1 : both.index("--seeds")]]
    assert bodies == ["passive_walk.yaml", "torque_walk.yaml"]
    assert both[both.index("--seeds") + 1] == "3" and both[both.index("--jobs") + 1] == str(min(2, os.cpu_count()))


def _state_run(path: Path) -> None:
    """A state run's metrics.csv and eval.csv, written by hand: only its curve is read."""
    path.mkdir(parents=True)
    (path / "metrics.csv").write_text("env_step,episode,return\n500,0,-700\n1000,1,-300\n1500,2,50\n")
    (path / "eval.csv").write_text("env_step,episode,return,length\n1000,1,-200,500\n")


def test_the_pixel_benchmark_trains_evaluates_and_reports_the_passive_model(tmp_path: Path) -> None:
    runs, results, state = tmp_path / "runs", tmp_path / "results", tmp_path / "state" / "seed0"
    _state_run(state)
    env = {**os.environ, "MUJOCO_GL": "egl"}
    args = [*BENCH, *SMALL, "--out", str(runs), "--results", str(results)]
    proc = subprocess.run(
        [*args, "--state-run", str(state)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    run = runs / "passive_walk_pixels" / "seed0"
    assert (run / "DONE").exists() and not (runs / "torque_walk_pixels").exists()
    assert "observation:\n  type: pixels" in (run / "recipe.resolved.yaml").read_text()
    with (run / "eval" / "summary.csv").open(newline="") as fh:
        evals = list(csv.DictReader(fh))
    assert sorted({float(r["slope"]) for r in evals}) == [-5.0, -3.0, 0.0, 3.0]
    level = [r for r in evals if float(r["slope"]) == 0.0]
    page = (results / "pixels.md").read_text()
    [row] = [
        [c.strip() for c in line.split("|")[1:-1]] for line in page.splitlines() if line.startswith("| passive | 0")
    ]
    # the table's return and distance are the level-ground evaluation's means, not numbers of its own
    assert row[3] == f"{np.mean([float(r['return']) for r in level]):.1f}"
    assert row[4] == f"{np.mean([float(r['distance']) for r in level]):.1f}"
    assert "- passive seed 0: return " in page and "gait " + row[2] in page
    # one figure of both curves, and the world model's open-loop strip and video from `embody analyze`
    assert "![learning curves from pixels and from state](pixels_vs_state.png)" in page and "No state run" not in page
    assert (results / "pixels_vs_state.png").stat().st_size > 10_000
    strips = sorted((results / "pixels").glob("openloop_*.png"))
    videos = sorted((results / "pixels").glob("openloop_*.mp4"))
    assert strips and videos
    assert f"(pixels/{strips[0].name})" in page and f"(pixels/{videos[0].name})" in page
    # Rerunning resumes: the run is finished and skipped, its evaluation kept; without the state run the figure
    # says so.
    evaluated = (run / "eval" / "summary.csv").stat().st_mtime_ns
    again = subprocess.run(
        [*args, "--state-run", str(tmp_path / "none")], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600
    )
    assert again.returncode == 0 and "finished, skipped" in again.stdout, again.stdout[-2000:]
    assert f"No state run at `{tmp_path / 'none'}`" in (results / "pixels.md").read_text()
    assert (run / "eval" / "summary.csv").stat().st_mtime_ns == evaluated


def test_the_curves_figure_draws_each_runs_running_mean_and_its_evaluations() -> None:
    steps, returns = np.arange(1, 13) * 500.0, np.arange(12.0) * 10
    pixels = ({"env_step": steps, "return": returns}, {"env_step": np.array([3000.0]), "return": np.array([7.0])})
    state = ({"env_step": steps[:3], "return": np.array([1.0, 2.0, 6.0])}, {})
    fig = plot_runs_beside("passive", {"pixels": pixels, "state": state})
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    mean = lines["pixels: mean of last 10 episodes"]
    # episodes 1-10 return 0..90 (mean 45) by step 5,000; each later episode adds 10 to the mean
    assert list(mean.get_xdata()) == [5000, 5500, 6000] and list(mean.get_ydata()) == [45, 55, 65]
    assert list(lines["state: mean of last 3 episodes"].get_ydata()) == [3.0]
    assert list(lines["pixels: greedy evaluation"].get_ydata()) == [7.0] and "state: greedy evaluation" not in lines
    assert (
        mean.get_color()
        == lines["pixels: greedy evaluation"].get_color()
        != lines["state: mean of last 3 episodes"].get_color()
    )
