"""Train an agent on a recipe: `embody run RECIPE`; running it again resumes an unfinished run.

The run directory is runs/<recipe name>/seed<k>/ (recipe.resolved.yaml, meta.json, metrics.csv, eval.csv, tb/,
checkpoints/, episodes/, learning_curve.png, DONE; LOCK while a process trains it). A finished run is kept unless
--force is given. Ctrl-C (or SIGTERM) saves a checkpoint first. Full scale on a GPU is `--device cuda --size paper`.
"""

from __future__ import annotations

import argparse
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from embody.commands.common import add_recipe_arguments, compose
from embody.errors import UserError
from embody.rundir import RunDir


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The `embody run` flags."""
    add_recipe_arguments(parser)
    parser.add_argument("--size", choices=["tiny", "dmc", "paper"], help="agent size preset (agent.size)")
    parser.add_argument("--steps", type=int, help="env-step budget (train.steps)")
    parser.add_argument("--seed", type=int, help="seed (train.seed); also names the run dir seed<k>")
    parser.add_argument(
        "--device",
        choices=["auto", "cpu", "cuda"],
        default="auto",
        help="where the agent learns; auto = cuda if available (the simulator stays on the CPU)",
    )
    parser.add_argument("--out", default="runs", help="root of the run directories (default: runs/)")
    parser.add_argument("--force", action="store_true", help="overwrite a finished (or any existing) run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def resolve_device(name: str) -> str:
    """``auto`` → cuda if available, else cpu; ``cuda`` without a GPU is a user error."""
    import torch

    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise UserError("--device cuda: no CUDA device is available")
    return name


@contextmanager
def _sigterm_as_ctrl_c() -> Iterator[None]:
    """SIGTERM (scancel, preemption, a stopped Ray task) saves a checkpoint and frees the lock, as Ctrl-C does."""

    def interrupt(signum: int, frame: object) -> None:
        from embody.training.interrupt import request_stop  # imported by then: train() runs inside this block

        request_stop()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def run(args: argparse.Namespace) -> int:
    """Load the recipe, apply the flags, and train (or resume) its run directory."""
    from embody import recipe as recipes
    from embody import rundir, runlock
    from embody.envs.torchrl import make_env
    from embody.training.loop import train

    overrides = list(args.overrides)
    if args.size:
        overrides.append(f"agent.size={args.size}")
    if args.steps is not None:
        overrides.append(f"train.steps={args.steps}")
    if args.seed is not None:
        overrides.append(f"train.seed={args.seed}")
    recipe = recipes.load(args.recipe, overrides)
    compose(recipe, args.recipe)  # every recipe error surfaces before the run directory is touched
    device = resolve_device(args.device)
    run = rundir.make(args.out, recipe.name, recipe.train.seed)
    run_dir = run.path

    def env_factory():  # the physics runs on the CPU whatever the learner's device
        return make_env(recipe, device="cpu")

    try:
        with runlock.hold(run.lock), _sigterm_as_ctrl_c():  # a second process exits 2 naming us
            summary = train(
                env_factory,
                recipe.agent,
                recipe.train,
                run_dir,
                device=device,
                recipe_yaml=recipes.dump(recipe),
                force=args.force,
                progress=not args.no_progress,
            )
    except KeyboardInterrupt:
        write_learning_curve(run)
        print(f"\ninterrupted: checkpoint saved in {run_dir}; run the same command to resume")
        return 130
    curve = write_learning_curve(run)
    print(
        f"{run_dir}: {summary['env_step']} env steps, {summary['episode']} episodes, "
        f"{summary['updates']} updates, {summary['steps_per_second']:.1f} steps/s"
    )
    if curve is not None:
        print(f"learning curve: {curve}")
    if learned := learning_summary(run, summary["prefill_episodes"]):
        print(learned)
    print(f"run directory: {run_dir} (next: embody eval {run_dir}; embody analyze {run_dir} -o report)")
    return 0


def learning_summary(run: RunDir, prefill_episodes: int) -> str | None:
    """The random policy's mean return (the prefill episodes) against the last greedy evaluation's, in a line."""
    from embody.analysis.rundata import read_metrics

    metrics = read_metrics(run.metrics) if run.metrics.is_file() else {}
    evals = read_metrics(run.eval_log) if run.eval_log.is_file() else {}
    random_returns = metrics.get("return", [])[:prefill_episodes]
    if not len(random_returns) or not len(evals.get("return", [])):
        return None
    return (
        f"return: random policy {random_returns.mean():.1f} (mean of the {len(random_returns)} prefill "
        f"episodes); greedy policy {evals['return'][-1]:.1f} (evaluation at env step {evals['env_step'][-1]:.0f})"
    )


def write_learning_curve(run: RunDir) -> Path | None:
    """Draw the run's ``learning_curve.png`` from its metrics.csv and eval.csv; None before its first episode.

    The command draws it, not the training loop: the plot is analysis of the run directory, a stage above
    training, and the loop does not import upward."""
    from embody.analysis.curves import plot_run_curve
    from embody.analysis.rundata import read_metrics

    metrics = read_metrics(run.metrics) if run.metrics.is_file() else {}
    if not metrics:
        return None
    evals = read_metrics(run.eval_log) if run.eval_log.is_file() else {}
    plot_run_curve(f"{run.path.parent.name}/{run.path.name}", metrics, evals).savefig(run.learning_curve, dpi=100)
    return run.learning_curve
