"""The plan of a sweep: the jobs of recipe x grid point x seed, read from a sweep file or flags."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import Field, ValidationError

from embody.config import StrictModel
from embody.errors import UserError
from embody.rundir import RunDir, make


class SlurmSection(StrictModel):
    """The `slurm:` section of a sweep file: what each array task asks SLURM for (flags override it)."""

    partition: str | None = None
    time: int | None = Field(None, gt=0, description="[min] wall-clock limit of each job")
    gpus_per_job: int | None = Field(None, ge=0)
    cpus_per_job: int | None = Field(None, gt=0)


class SweepFile(StrictModel):
    """A sweep YAML: recipes (relative to the file), seeds, a grid of recipe fields, and common overrides."""

    recipes: list[str] = Field(min_length=1)
    seeds: list[int] = [0]
    grid: dict[str, list[Any]] = {}
    set: list[str] = []
    slurm: SlurmSection = SlurmSection()


@dataclass(frozen=True)
class Job:
    """One run of a sweep."""

    recipe: Path
    name: str
    seed: int
    overrides: tuple[str, ...]

    def run_dir(self, out: str | Path) -> RunDir:
        """Where `embody run` writes this job."""
        return make(out, self.name, self.seed)

    @property
    def label(self) -> str:
        """`name/seed<k>`, as the job is called in messages and tables."""
        return f"{self.name}/seed{self.seed}"

    def argv(self, extra: list[str]) -> list[str]:
        """The `embody run` arguments of this job."""
        sets = [a for o in self.overrides for a in ("--set", o)]
        return ["run", str(self.recipe), "--seed", str(self.seed), *sets, *extra]


def _suffix(key: str, value: Any) -> str:
    return f"{key.rsplit('.', 1)[-1]}{value}"


def plan(recipes: list[Path], seeds: list[int], grid: dict[str, list[Any]], common: list[str]) -> list[Job]:
    """Every recipe x grid point x seed; a grid point renames the run, e.g. passive_walk_target2.5."""
    from embody.recipe import load
    from embody.rundir import check_name

    jobs = []
    keys = list(grid)
    for path in recipes:
        name = load(path, common).name
        for values in itertools.product(*(grid[k] for k in keys)):
            point = [f"{k}={v}" for k, v in zip(keys, values, strict=True)]
            run_name = "_".join([name, *(_suffix(k, v) for k, v in zip(keys, values, strict=True))])
            check_name(run_name, f"--grid {', '.join(point)}: run name")
            if point:
                point.append(f"name={run_name}")
            jobs.extend(Job(path, run_name, seed, (*common, *point)) for seed in seeds)
    return jobs


def read_sweep(path: Path) -> SweepFile:
    """Load a sweep YAML; recipe paths become relative to it."""
    try:
        data = SweepFile.model_validate(yaml.safe_load(path.read_text()))
    except (ValidationError, yaml.YAMLError) as exc:
        raise UserError(f"{path}: not a valid sweep file: {str(exc).splitlines()[0]}") from None
    data.recipes = [str((path.parent / r).resolve()) for r in data.recipes]
    return data


def planned_steps(job: Job, steps: int | None = None) -> int:
    """The env-step budget `job` will run with: `steps` when given (--steps), else its recipe's `train.steps`."""
    from embody.recipe import load

    return steps if steps is not None else load(job.recipe, list(job.overrides)).train.steps
