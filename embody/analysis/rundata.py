"""Reading run directories: the resolved recipe, metrics.csv, saved episodes, eval/ output and TensorBoard losses.

This is the only analysis module that reads files; the others take the arrays it returns.
"""

from __future__ import annotations

import csv
import io
import re
import sys
import zipfile
import zlib
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from embody import rundir
from embody.errors import RunError
from embody.rundir import RunDir

PAPER_PRESET = re.compile(r"(passive|torque)_(walk|run)(_state)?")


def paper_model(recipe: dict[str, Any]) -> str | None:
    """'passive' or 'torque' for a run of one of the paper's four presets (or its state variant), else None.

    Runs are grouped by recipe name; only the paper's own presets are compared with the paper's numbers.
    """
    match = PAPER_PRESET.fullmatch(str(recipe.get("name", "")))
    return match.group(1) if match else None


def target_speed(recipe: dict[str, Any]) -> float:
    """The forward-velocity target v_d (m/s) from `rewards.forward_velocity.target`."""
    try:
        return float(recipe["rewards"]["forward_velocity"]["target"])
    except (KeyError, TypeError, ValueError) as exc:
        raise RunError(f"recipe '{recipe.get('name')}' has no rewards.forward_velocity.target") from exc


def read_metrics(path: Path) -> dict[str, np.ndarray]:
    """metrics.csv as one float array per column (empty cells are NaN).

    A last row cut mid-line (a run killed while writing it) is left out with a one-line warning; any other
    malformed row is a RunError naming the file and the line."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise RunError(f"{path}: unreadable ({type(exc).__name__})") from None
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n") and len(lines) > 1:
        print(f"warning: {path}: line {len(lines)} is cut off mid-line (interrupted write?); left out", file=sys.stderr)
        lines = lines[:-1]
    rows = list(csv.reader(io.StringIO("".join(lines))))
    if len(rows) < 2:
        return {}
    header, body = rows[0], rows[1:]
    values = np.full((len(body), len(header)), np.nan)
    for n, row in enumerate(body):
        if len(row) != len(header):
            raise RunError(f"{path}: line {n + 2} has {len(row)} fields, the header {len(header)}")
        for k, cell in enumerate(row):
            if cell != "":
                try:
                    values[n, k] = float(cell)
                except ValueError:
                    raise RunError(f"{path}: line {n + 2}, column {header[k]}: not a number ({cell!r})") from None
    return {key: values[:, k] for k, key in enumerate(header)}


# Trailing shapes of the per-step arrays of an episode file (None: any size); all share the first axis, T.
EPISODE_ARRAYS: dict[str, tuple[int | None, ...]] = {
    "joint_angles": (None,),
    "angles": (None,),
    "root": (3,),
    "work_abs": (None,),
    "work_pos": (None,),
    "contacts": (2,),
    "reward": (),
    "action": (),
}


def _check_episode(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """RunError naming the file and the array when an episode's arrays have the wrong shapes."""
    steps = None
    for key, array in arrays.items():
        trailing = EPISODE_ARRAYS.get(key, () if key.startswith("reward_terms/") else None)
        if trailing is None:
            continue
        expected = "(T" + "".join(f", {d if d is not None else 'n'}" for d in trailing) + ")"
        sizes = array.shape[1:]
        if len(sizes) != len(trailing) or any(d not in (None, n) for d, n in zip(trailing, sizes, strict=True)):
            raise RunError(f"{path}: '{key}' has shape {array.shape}, expected {expected}")
        if steps is not None and array.shape[0] != steps[1]:
            raise RunError(f"{path}: '{key}' has {array.shape[0]} steps, '{steps[0]}' has {steps[1]}")
        steps = steps or (key, array.shape[0])
    if "dt" in arrays and (arrays["dt"].size != 1 or not float(arrays["dt"]) > 0):
        raise RunError(f"{path}: 'dt' must be one positive number, got shape {arrays['dt'].shape}")


def load_npz(path: Path) -> dict[str, np.ndarray]:
    """An npz file as a plain dict of arrays (loaded eagerly, so the file is closed); an episode's shapes are
    checked. A damaged file, or arrays of the wrong shape, are a RunError naming the file."""
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: data[key] for key in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error, KeyError) as exc:
        raise RunError(f"{path}: unreadable npz ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})") from None
    _check_episode(path, arrays)
    return arrays


def read_losses(tb_dir: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Scalars whose tag contains 'loss', as (steps, values) by tag; empty when there are none."""
    if not tb_dir.is_dir() or not any(tb_dir.rglob("events.out.tfevents*")):
        return {}
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    losses = {}
    for events in sorted({p.parent for p in tb_dir.rglob("events.out.tfevents*")}):
        acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags().get("scalars", []):
            if "loss" in tag.lower():
                scalars = acc.Scalars(tag)
                losses[tag] = (np.array([s.step for s in scalars], float), np.array([s.value for s in scalars]))
    return losses


@dataclass
class Run:
    """One run directory `runs/<recipe name>/seed<k>/`."""

    path: Path
    recipe: dict[str, Any]

    @property
    def name(self) -> str:
        """The recipe name, which groups runs (seeds) together."""
        return str(self.recipe.get("name") or self.path.parent.name)

    @cached_property
    def body(self) -> str | None:
        """The paper model this run reproduces ('passive' or 'torque'), None for any other recipe."""
        return paper_model(self.recipe)

    @property
    def label(self) -> str:
        """What the report's model column shows: the paper model, or a dash for any other recipe."""
        return self.body or "—"

    @cached_property
    def angle_names(self) -> tuple[str, ...]:
        """The names of the body's gait angles (its declared contract), read by building the body alone."""
        import mujoco

        from embody.recipe import load
        from embody.registry import registry

        config = load(RunDir(self.path).recipe).body
        return tuple(registry().get("body", config.type).factory(config).build(mujoco.MjSpec()).angles)

    @cached_property
    def speed(self) -> float:
        """Target speed v_d in m/s."""
        return target_speed(self.recipe)

    @property
    def dt(self) -> float:
        """Control step in seconds from the recipe's `control.dt` (the paper's 50 ms when absent)."""
        return float((self.recipe.get("control") or {}).get("dt", 0.05))

    def episode_dt(self, episode: dict[str, np.ndarray]) -> float:
        """Control step of an episode: its own `dt`, else the recipe's."""
        return float(episode["dt"]) if "dt" in episode else self.dt

    @cached_property
    def metrics(self) -> dict[str, np.ndarray]:
        """metrics.csv by column."""
        return read_metrics(RunDir(self.path).metrics)

    def episode_files(self) -> list[Path]:
        """Saved training episodes in order."""
        return RunDir(self.path).episode_files()

    def episode_env_step(self, path: Path, episode: dict[str, np.ndarray]) -> float:
        """Env step of a saved episode: its own `env_step`, else metrics.csv's row of that episode index."""
        if "env_step" in episode:
            return float(episode["env_step"])
        index = int(re.sub(r"\D", "", path.stem))
        rows = np.flatnonzero(self.metrics.get("episode", np.array([])) == index)
        return float(self.metrics["env_step"][rows[0]]) if rows.size else float(index)

    def eval_slopes(self) -> dict[float, list[Path]]:
        """eval/slope{±g}/ep*.npz files by slope angle in degrees, fractional slopes (slope-2.5) included."""
        return RunDir(self.path).eval_slopes()


def load_run(path: Path) -> Run:
    """Open a run directory; RunError when it lacks the resolved recipe or metrics.csv."""
    run = RunDir(path)
    for required in (run.recipe, run.metrics):
        if not required.is_file():
            raise RunError(f"{path} is not a run directory: no {required.name}")
    try:
        recipe = yaml.safe_load(run.recipe.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise RunError(f"{run.recipe}: not valid YAML ({str(exc).splitlines()[0]})") from exc
    if not isinstance(recipe, dict):
        raise RunError(f"{run.recipe}: expected a mapping")
    return Run(path, recipe)


def find_runs(paths: Iterable[Path]) -> list[Run]:
    """Runs at the given paths; a folder of runs (e.g. `runs/passive_walk/`) stands for all runs inside it."""
    runs = [load_run(found.path) for found in rundir.find(list(paths))]  # rundir knows where runs are
    for run in runs:
        _ = run.speed  # fail early, with the run's name, on a recipe we cannot classify
    return runs
