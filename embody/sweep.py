"""Sweeps: the runs of body x speed x seed (or any grid of recipe fields), planned from a sweep file or flags."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from embody.errors import UserError


class SweepFile(BaseModel):
    """A sweep YAML: recipes (relative to the file), seeds, a grid of recipe fields, and common overrides."""

    model_config = ConfigDict(extra="forbid")
    recipes: list[str] = Field(min_length=1)
    seeds: list[int] = [0]
    grid: dict[str, list[Any]] = {}
    set: list[str] = []


@dataclass(frozen=True)
class Job:
    """One run of a sweep."""

    recipe: Path
    name: str
    seed: int
    overrides: tuple[str, ...]

    def run_dir(self, out: str | Path) -> Path:
        """Where `embody run` writes this job (refused if it would leave `out`)."""
        from embody.rundir import make

        return make(out, self.name, self.seed).path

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
