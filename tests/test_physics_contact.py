"""One ground for every body: `embody check`'s rigid drop and random-action survey on every shipped preset (the
paper's four and the ablations), its bars failing where they should, and a foot without coincident contacts.
"""

from __future__ import annotations

import subprocess
import sys

import mujoco
import numpy as np
import pytest
from conftest import PAPER_PRESETS, PRESETS, ROOT
from presets_sim import ALL_PRESETS, simulation, state_recipe

from embody.check.acceptance import RESTITUTION, check, drop_rows, table
from embody.check.drop import drop
from embody.errors import RecipeError
from embody.sim.compose import build


def _physics(name: str) -> str:
    """What `embody check` measures of a preset: everything but its reward, name, agent and budget."""
    return state_recipe(name).model_dump_json(exclude={"name", "description", "rewards", "agent", "train"})


# One preset per model, the first of each: a running preset is its walking one with another target speed.
FIRST_OF_MODEL: dict[str, str] = {}
for _name in ALL_PRESETS:
    FIRST_OF_MODEL.setdefault(_physics(_name), _name)
MODELS = list(FIRST_OF_MODEL.values())


def test_every_model_among_the_presets_is_checked_once() -> None:
    assert {"passive_walk", "torque_walk"} <= set(MODELS) and not {"passive_run", "torque_run"} & set(MODELS)
    assert len(MODELS) == len(ALL_PRESETS) - 2  # every ablation is a model of its own


@pytest.mark.parametrize("name", MODELS)
def test_embody_check_passes_on_every_model(name: str) -> None:
    """The check: the drop, then random actions with reset noise on level ground and -5°, 500 each, over
    `embody check`'s 10 seeds for the paper's two bodies and 4 for each ablation (the suite's time budget)."""
    rows = check(state_recipe(name), episodes=10 if name in PAPER_PRESETS else 4)
    assert [r.check for r in rows if r.passed is False] == [], table(rows)
    assert sum(r.passed is None for r in rows) == 2  # the peak forces, printed for both terrains


def test_both_paper_bodies_come_back_alike_from_the_drop() -> None:
    """The same ground for a back-drivable and a servo body: restitution within 0.05, settled on their weight."""
    drops = [drop(build(state_recipe(n))) for n in ("passive_walk", "torque_walk")]
    assert all(d.restitution <= RESTITUTION and d.flights == 0 for d in drops), drops
    assert abs(drops[0].restitution - drops[1].restitution) <= 0.05
    assert all(d.touchdown_speed == pytest.approx(np.sqrt(2 * 9.81 * 0.03), rel=0.03) for d in drops)


def test_an_underdamped_ground_misses_the_drop_bars() -> None:
    """The bars can fail: a damping ratio of 0.5 bounces the rigid body back into the air."""
    d = drop(build(state_recipe("torque_walk", ["terrain.dampratio=0.5"])))
    assert d.restitution > 0.3 and d.flights >= 1
    rows = {r.check: r.passed for r in drop_rows(state_recipe("torque_walk", ["terrain.dampratio=0.5"]))}
    assert rows["drop: restitution"] is False and rows["drop: flights after touchdown"] is False


def test_a_time_constant_under_two_physics_steps_is_a_recipe_error() -> None:
    with pytest.raises(RecipeError, match=r"terrain\.timeconst: 0\.0005 s is shorter than 2 physics steps"):
        build(state_recipe("passive_walk", ["terrain.timeconst=0.0005"]))


def test_the_cli_exits_1_naming_the_missed_bar() -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "embody",
            "check",
            str(PRESETS / "torque_walk.yaml"),
            "--set",
            "terrain.dampratio=0.5",
            "--episodes",
            "1",
            "--steps",
            "20",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert proc.returncode == 1, proc.stderr
    assert "| drop: restitution |" in proc.stdout and "MISS" in proc.stdout
    assert "bar(s) missed: drop: restitution" in proc.stdout


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_no_two_geoms_of_one_foot_touch_the_ground_at_one_point(name: str) -> None:
    """The ankle segment stops a radius short of the toe joint: the ball of the foot is one contact, not two."""
    sim = simulation(name)
    m, d, c = sim.model, sim.data, sim.composed
    ground = m.geom("ground").id
    rng = np.random.default_rng(0)
    closest = np.inf
    for seed in range(3):
        sim.seed(seed)
        sim.reset()
        for _ in range(150):
            d.ctrl[:] = c.actions.control(int(rng.integers(len(c.actions))))
            for _ in range(sim.substeps):
                c.before_substep(d)
                mujoco.mj_step(m, d)
                for side in c.parts.feet.values():
                    feet = {m.geom(g).id for g in side}
                    pos = [(d.contact.geom[i][d.contact.geom[i] != ground][0], d.contact.pos[i]) for i in range(d.ncon)]
                    pos = [(g, p) for g, p in pos if g in feet]
                    for i, (g1, p1) in enumerate(pos):
                        for g2, p2 in pos[i + 1 :]:
                            if g1 != g2:
                                closest = min(closest, float(np.linalg.norm(p1 - p2)))
    assert closest >= 0.9 * sim.recipe.body.radius, f"{closest * 1000:.1f} mm"
