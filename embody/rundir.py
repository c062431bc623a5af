"""The run directory `<out>/<recipe name>/seed<k>/`: every file name in it, where it is made, and how it is read.

Every other module asks this one for a path, so a file is spelt once: training writes what evaluation and
analysis read, and a slope written by `embody eval` is the slope `embody analyze` finds.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from embody.errors import RunError, UserError

SAFE_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9._-]*")
SLOPE_DIR = re.compile(r"slope([+-]?\d+(?:\.\d+)?)")
RECIPE = "recipe.resolved.yaml"
METRICS = "metrics.csv"


def check_name(name: str, what: str = "name") -> str:
    """`name` if it is a safe directory name (letters, digits, `._-`, no leading dot), else a UserError."""
    if not SAFE_NAME.fullmatch(name):
        raise UserError(
            f"{what}: {name!r} is not a safe directory name (use letters, digits and ._-, not starting with a dot)"
        )
    return name


def slope_name(angle: float) -> str:
    """The eval folder of a slope in degrees: slope+0, slope-2.5, slope+3."""
    return f"slope{angle:+g}"


def _file(name: str, doc: str) -> property:
    """A RunDir attribute: the path of `name` inside the run directory."""
    return property(lambda self: self.path / name, doc=doc)


@dataclass(frozen=True)
class RunDir:
    """One run's directory and the name of every file in it."""

    path: Path

    recipe = _file(RECIPE, "The recipe with every default written out.")
    meta = _file("meta.json", "Package version, git commit, device, and what the agent resolved.")
    metrics = _file(METRICS, "One row per training episode.")
    eval_log = _file("eval.csv", "Periodic greedy evaluations during training.")
    tb = _file("tb", "TensorBoard event files.")
    checkpoints = _file("checkpoints", "Checkpoint directories and the `latest` pointer.")
    episodes = _file("episodes", "Per-episode training trajectories.")
    learning_curve = _file("learning_curve.png", "Return against env steps.")
    done = _file(
        "DONE",
        "Written when the run finished, with its final counters (train_seconds: the training time "
        "summed over the run's segments; seconds: the last segment's).",
    )
    lock = _file("LOCK", "Held by the `embody run` process that trains this run: host and PID.")
    log = _file("run.log", "Standard output and error of a run launched by a sweep.")
    eval = _file("eval", "`embody eval` output.")

    @property
    def attempts(self) -> Path:
        """One JSON line per `embody run` a sweep launched here: host, start and end times, exit code."""
        return self.path / "attempts.jsonl"

    def training_outputs(self) -> list[Path]:
        """What a fresh start removes (a forced rerun, or a run that never reached a checkpoint)."""
        names = [self.metrics, self.eval_log, self.tb, self.episodes, self.checkpoints, self.done]
        return [*names, self.learning_curve, self.path / "replay_memmap"]

    def episode(self, index: int) -> Path:
        """The npz trajectory of training episode `index`."""
        return self.episodes / f"ep{index:06d}.npz"

    def episode_files(self) -> list[Path]:
        """Saved training episodes in order."""
        return sorted(self.episodes.glob("ep*.npz"))

    def slope(self, angle: float) -> Path:
        """Trajectories of the evaluation on one slope."""
        return self.eval / slope_name(angle)

    def slope_video(self, angle: float) -> Path:
        """The evaluation video on one slope."""
        return self.eval / f"{slope_name(angle)}.mp4"

    eval_summary = _file("eval/summary.csv", "One row per evaluation episode.")

    openloop = _file("eval/" + "openloop.npz", "The world model's open-loop predictions, for agents that have one.")

    snapshots = _file(
        f"eval/frames_{slope_name(0)}.npz", "Frames of the level-ground evaluation for the snapshot strip."
    )

    def eval_slopes(self) -> dict[float, list[Path]]:
        """Evaluation episode files by slope angle in degrees (fractional slopes included)."""
        slopes = {}
        for folder in sorted(self.eval.glob("slope*")):
            match = SLOPE_DIR.fullmatch(folder.name)
            files = sorted(folder.glob("ep*.npz")) if folder.is_dir() else []
            if match and files:
                slopes[float(match.group(1))] = files
        return slopes

    def is_run(self) -> bool:
        """Whether the directory holds a resolved recipe (a run was started here)."""
        return self.recipe.is_file()

    def is_finished(self) -> bool:
        """Whether the run reached its budget."""
        return self.done.exists()


def make(out: str | Path, name: str, seed: int) -> RunDir:
    """The run directory of `name` and `seed` under `out`, refused when it would leave `out`."""
    check_name(name)
    root = Path(out).resolve()
    path = (root / name / f"seed{seed}").resolve()
    if not path.is_relative_to(root):
        raise UserError(f"run directory {path} would be outside --out {root}")
    return RunDir(path)


def open_run(path: str | Path) -> RunDir:
    """An existing run directory, or a RunError naming what is missing."""
    run = RunDir(Path(path))
    if not run.path.is_dir():
        raise RunError(f"{path}: no such directory")
    if not run.is_run():
        raise RunError(f"{path} is not a run directory: no {RECIPE}")
    return run


def find(paths: list[Path]) -> list[RunDir]:
    """Run directories at `paths`; a folder of runs (e.g. `runs/passive_walk/`) stands for every run inside."""
    found: dict[Path, RunDir] = {}
    for path in map(Path, paths):
        if not path.is_dir():
            raise RunError(f"{path}: no such directory")
        if RunDir(path).is_run():
            inner = [path]
        else:
            inner = sorted(p.parent for p in path.glob(f"*/{RECIPE}")) or sorted(
                p.parent for p in path.glob(f"*/*/{RECIPE}")
            )
        if not inner:
            raise RunError(f"{path} is not a run directory: no {RECIPE} in it or its subfolders")
        for p in inner:
            found.setdefault(p.resolve(), RunDir(p))  # a run named twice counts once
    return list(found.values())
