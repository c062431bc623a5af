"""The physics acceptance bars of `embody check`: a rigid drop, and random episodes on level ground and a slope.

Every bar is a row of the table: what was measured, the bar, and whether it passed. Peak forces under random
actions are printed, never barred: random actions are not a gait (the gait's forces are barred in the results).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel

from embody.check.drop import drop
from embody.check.survey import survey
from embody.sim.compose import build
from embody.sim.simulation import Simulation

RESTITUTION = 0.10  # a rigid drop comes back at most this share of its touchdown speed
DROP_DEPTH = 0.002  # [m] during the drop
SETTLED = 0.02  # the settled ground force within this share of the body weight
DEPTH_MAX, DEPTH_P99 = 0.010, 0.003  # [m] under random actions
SLOPE = -5.0  # [deg] the descending slope of the random survey


@dataclass(frozen=True)
class Row:
    """One line of the table."""

    check: str
    value: str
    bar: str
    passed: bool | None  # None: printed, not barred


def _state(recipe: BaseModel, **terrain: float) -> BaseModel:
    """The recipe with state observations (nothing renders) and terrain fields replaced."""
    update = {"observation": recipe.observation.model_copy(update={"type": "state"})}
    if terrain:
        update["terrain"] = recipe.terrain.model_copy(update=terrain)
    return recipe.model_copy(update=update)


def drop_rows(recipe: BaseModel) -> list[Row]:
    """The rigid 3 cm drop on the recipe's ground."""
    d = drop(build(_state(recipe)))
    share = d.settled_force / d.weight
    return [
        Row("drop: restitution", f"{d.restitution:.3f}", f"<= {RESTITUTION}", d.restitution <= RESTITUTION),
        Row("drop: flights after touchdown", str(d.flights), "0", d.flights == 0),
        Row(
            "drop: penetration",
            f"{d.penetration * 1000:.2f} mm",
            f"<= {DROP_DEPTH * 1000:g} mm",
            d.penetration <= DROP_DEPTH,
        ),
        Row("drop: settled force", f"{share:.3f} body weights", f"1 ± {SETTLED}", abs(share - 1) <= SETTLED),
    ]


def survey_rows(recipe: BaseModel, label: str, episodes: int, steps: int) -> list[Row]:
    """Random episodes with reset noise on the recipe's ground (`label` names the terrain in each row)."""
    s = survey(Simulation(recipe), episodes, steps)
    pen = np.asarray(s.foot_penetration) * 1000 if s.foot_penetration else np.zeros(1)
    stray = sorted(set(s.upright_non_foot))
    return [
        Row(
            f"{label}: finite",
            "yes" if s.nan_step is None else f"NaN at step {s.nan_step}",
            "no NaN",
            s.nan_step is None,
        ),
        Row(f"{label}: MuJoCo warnings", str(s.warnings), "0", s.warnings == 0),
        Row(
            f"{label}: foot penetration max",
            f"{pen.max():.2f} mm",
            f"<= {DEPTH_MAX * 1000:g} mm",
            pen.max() <= DEPTH_MAX * 1000,
        ),
        Row(
            f"{label}: foot penetration p99",
            f"{np.percentile(pen, 99):.2f} mm",
            f"<= {DEPTH_P99 * 1000:g} mm",
            np.percentile(pen, 99) <= DEPTH_P99 * 1000,
        ),
        Row(f"{label}: non-foot contacts while upright", ", ".join(stray) or "none", "none", not stray),
        Row(f"{label}: peak vertical ground force", f"{s.peak_force / s.weight:.0f} body weights", "printed", None),
    ]


def check(recipe: BaseModel, episodes: int = 10, steps: int = 500) -> list[Row]:
    """Every bar on the recipe: the drop, then the survey on its ground and, for a slope, on -5°."""
    rows = drop_rows(recipe)
    level = _state(recipe)
    rows += survey_rows(level, "random", episodes, steps)
    if "angle" in type(recipe.terrain).model_fields:
        rows += survey_rows(_state(recipe, angle=SLOPE), f"random {SLOPE:g}°", episodes, steps)
    return rows


def table(rows: list[Row]) -> str:
    """The rows as a Markdown table."""
    mark = {True: "pass", False: "MISS", None: ""}
    lines = ["| check | measured | bar | |", "|---|---|---|---|"]
    lines += [f"| {r.check} | {r.value} | {r.bar} | {mark[r.passed]} |" for r in rows]
    return "\n".join(lines)
