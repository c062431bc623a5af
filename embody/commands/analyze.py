"""Analyse run directories into a report: learning curves, limit cycles, gait, energy, slopes, world model.

Runs are grouped by recipe name (seeds of one recipe form a group). A folder holding run directories, such as
runs/passive_walk/, stands for all the runs in it. Writes PNG figures, report.md and report.html to -o.
Views print instead of writing a report: `--joint-speeds`, how fast the evaluated gait moves each joint against its
servo's limit; `--landings`, what stops the robot at each landing (its momentum over the peak 10 ms window);
`--world-model`, how well the world model of the newest checkpoint fits the run's replay.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from embody.errors import UserError

GAITS = ("walking", "running")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the analyze options."""
    parser.add_argument(
        "run_dirs", nargs="+", type=Path, metavar="RUN_DIR", help="run directories (or folders of them)"
    )
    parser.add_argument("-o", "--output", type=Path, metavar="REPORT_DIR", help="where to write the report")
    parser.add_argument(
        "--joint-speeds",
        action="store_true",
        help="print each run's joint speeds against its servos' limits instead of a report",
    )
    parser.add_argument(
        "--landings",
        action="store_true",
        help="print what stops each run's robot at its landings (replayed substep by substep) instead of a report",
    )
    parser.add_argument(
        "--world-model",
        action="store_true",
        help="print how well each run's world model fits its replay (its newest checkpoint) instead of a report",
    )
    parser.add_argument(
        "--human-reference",
        action="append",
        default=[],
        metavar="[GAIT=]FILE",
        help="human joint-angle CSV in the format of embody/data/*.csv; its joints replace the packaged ones. "
        "Prefix walking= or running= to use it for one gait only (default: both). Repeatable.",
    )


def _human_references(specs: list[str]) -> dict[str, Path] | None:
    """Parse `[GAIT=]FILE` specs into {gait: path}; a later spec for a gait overrides an earlier one."""
    refs: dict[str, Path] = {}
    for spec in specs:
        gait, sep, file = spec.partition("=")
        if sep and gait in GAITS:
            targets, path = (gait,), Path(file)
        else:
            targets, path = GAITS, Path(spec)
        if not path.is_file():
            raise UserError(f"--human-reference {spec}: no such file")
        refs.update(dict.fromkeys(targets, path))
    return refs or None


def run(args: argparse.Namespace) -> int:
    """Write the report and print where it is."""
    from embody.analysis.report import write_report
    from embody.analysis.rundata import RunError

    if args.joint_speeds:
        return _joint_speeds(args.run_dirs)
    if args.landings:
        return _landings(args.run_dirs)
    if args.world_model:
        return _world_model(args.run_dirs)
    if args.output is None:
        raise UserError("analyze: -o REPORT_DIR is required (or a view: --joint-speeds, --landings, --world-model)")
    refs = _human_references(args.human_reference)
    try:
        path = write_report(args.run_dirs, args.output, human_reference=refs)
    except (RunError, ValueError) as exc:
        raise UserError(str(exc).splitlines()[0]) from exc
    print(f"report: {path}")
    return 0


def _joint_speeds(run_dirs: list[Path]) -> int:
    """Print the joint-speed table of every run (a folder of runs stands for the runs inside)."""
    from embody import rundir
    from embody.analysis.joint_speeds import joint_speed_table

    for run in rundir.find(run_dirs):  # a RunError is a one-line UserError
        print(joint_speed_table(run.path) + "\n")
    return 0


def _landings(run_dirs: list[Path]) -> int:
    """Print the landing line of every run."""
    from embody import rundir
    from embody.analysis.landings import landing_line

    for run in rundir.find(run_dirs):
        print(landing_line(run.path) + "\n")
    return 0


def _world_model(run_dirs: list[Path]) -> int:
    """Print how well each run's world model fits its own replay: the newest checkpoint's weights and replay."""
    from embody import recipe as recipes
    from embody import rundir
    from embody.analysis.world_model_fit import fit_table, world_model_fit
    from embody.envs.torchrl import make_env
    from embody.training.checkpoint import load_checkpoint, saved_replay_capacity
    from embody.training.loop import make_agent
    from embody.training.replay import Replay

    for run in rundir.find(run_dirs):
        recipe = recipes.load(run.recipe)
        env = make_env(recipe, device="cpu")  # only its specs: the agent's shapes
        config = recipe.agent.model_copy(update={"compile": False})
        agent = make_agent(config, env.observation_spec, env.action_spec, "cpu")
        world_model = getattr(agent, "world_model", None)
        capacity = saved_replay_capacity(run.checkpoints)
        if world_model is None or capacity is None:
            raise UserError(f"{run.path}: no world model, or no checkpoint with a replay buffer")
        length = agent.sequence_shape[1]
        replay = Replay(capacity, world_model.obs_key, agent.num_actions, length)
        load_checkpoint(run.checkpoints, agent, replay)
        rows = replay.buffer.storage[: len(replay)]  # storage order: a wrapped ring puts one seam in one slice
        print(fit_table(str(run.path), world_model_fit(world_model, rows, agent.num_actions, length)) + "\n")
    return 0
