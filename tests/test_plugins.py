"""Plugins: entry points load one at a time; a broken one warns and the rest keep working."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import PRESETS, ROOT

from embody import recipe, registry
from embody.cli import main

EXAMPLE = ROOT / "plugins" / "embody-energy-penalty" / "src"


def _dist(site: Path, name: str, module: str) -> None:
    """A minimal installed distribution: METADATA plus an `embody` entry point."""
    info = site / f"{name.replace('-', '_')}-1.2.3.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.2.3\n")
    (info / "entry_points.txt").write_text(f"[embody]\n{module} = {module}\n")


@pytest.fixture
def plugin_site(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A site dir with the example plugin and a broken one, on sys.path; registry caches reset around it."""
    _dist(tmp_path, "embody-energy-penalty", "embody_energy_penalty")
    _dist(tmp_path, "broken-plugin", "broken_plugin_mod")
    (tmp_path / "broken_plugin_mod.py").write_text("raise ImportError('needs libfoo')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(EXAMPLE))
    for cached in (registry.registry, recipe.recipe_model):
        cached.cache_clear()
    yield tmp_path
    for cached in (registry.registry, recipe.recipe_model):
        cached.cache_clear()
    sys.modules.pop("embody_energy_penalty", None)


def test_plugin_types_are_listed_and_in_the_schema(plugin_site: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.warns(UserWarning, match="plugin 'broken-plugin'.*needs libfoo"):
        assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if "energy_penalty" in line)
    assert row.split() == ["reward", "energy_penalty", "embody-energy-penalty", "1.2.3"]
    assert "planar_biped" in out and "pneumatic_spring" in out  # built-ins still there
    schema_file = plugin_site / "schema.json"
    assert main(["schema", "-o", str(schema_file)]) == 0
    schema = json.loads(schema_file.read_text())
    assert "EnergyPenaltyConfig" in schema["$defs"]
    assert "PneumaticSpringConfig" in schema["$defs"]


def test_plugin_reward_term_runs_in_a_recipe(plugin_site: Path) -> None:
    from embody.sim.simulation import Simulation

    with pytest.warns(UserWarning, match="broken-plugin"):
        loaded = recipe.load(
            PRESETS / "passive_walk.yaml",
            ["rewards.energy_penalty.weight=0.01", "observation={type: state}"],
        )
    sim = Simulation(loaded)
    sim.reset()
    step = sim.step(0)
    assert step.terms["energy_penalty"] == pytest.approx(-step.diagnostics["work_abs"].sum())
    assert step.terms["energy_penalty"] < 0


def test_builtins_register_through_the_hooks() -> None:
    reg = registry.build_registry(entry_points=[])
    assert {c.dist for c in reg.all()} == {"embody"}
    assert reg.names("actuator") == ["pneumatic_spring", "quasi_direct_drive", "servo"]
    with pytest.raises(registry.UnknownComponent, match="did you mean 'servo'"):
        reg.get("actuator", "servoo")


def _dropped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, recipe_file: str, action: int = 1) -> list:
    """A recipe of plugins/embody-impact-penalty on the real passive model, dropped 10 cm with one action held
    for 40 control steps (it lands and stands within 2 s; on one foot with action 1, on both with 2): the steps."""
    import mujoco

    from embody.sim.simulation import Simulation

    _dist(tmp_path, "embody-impact-penalty", "embody_impact_penalty")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.syspath_prepend(str(ROOT / "plugins" / "embody-impact-penalty" / "src"))
    for cached in (registry.registry, recipe.recipe_model):
        cached.cache_clear()
    try:
        loaded = recipe.load(
            ROOT / "plugins" / "embody-impact-penalty" / "recipes" / recipe_file, ["control.reset_noise=0"]
        )
        sim = Simulation(loaded)
        sim.reset()
        sim.data.qpos[sim.model.joint(sim.parts.root_z).qposadr[0]] += 0.10
        mujoco.mj_forward(sim.model, sim.data)
        return [sim.step(action) for _ in range(40)]
    finally:
        for cached in (registry.registry, recipe.recipe_model):
            cached.cache_clear()
        sys.modules.pop("embody_impact_penalty", None)


def _shaping(steps: list) -> np.ndarray:
    """Each step's reward less the paper's r_v + r_h (w_v = 1 / (1.5 - 0.2), w_h = 1)."""
    rv_rh = [sum(w * s.terms[t] for t, w in (("forward_velocity", 1 / 1.3), ("pelvis_height", 1.0))) for s in steps]
    return np.array([s.reward for s in steps]) - np.array(rv_rh)


def test_the_impact_penalty_plugin_charges_a_landing_by_its_ground_force(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Per control step, the gait record's own peak 10 ms vGRF above the threshold, and nothing once it stands."""
    steps = _dropped(tmp_path, monkeypatch, "passive_walk_impact_state.yaml")
    peaks = np.array([s.diagnostics["grf"][2] for s in steps])
    terms = np.array([s.terms["impact_penalty"] for s in steps])
    np.testing.assert_allclose(terms, -np.maximum(0.0, peaks - 2.0))
    assert peaks.max() > 3.0 and terms.min() < -1.0  # the landing is charged
    assert np.all(terms[-10:] == 0.0) and np.allclose(peaks[-10:], 1.0, atol=0.2)  # standing is not
    np.testing.assert_allclose(_shaping(steps), 0.1 * terms, atol=1e-9)


def test_the_flight_penalty_plugin_charges_the_time_in_the_air(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Per control step, the gait record's share of substeps with no foot loaded: a whole step in the fall, part
    of a step while it lands and bounces, nothing once it stands."""
    steps = _dropped(tmp_path, monkeypatch, "passive_walk_flight_state.yaml")
    flight = np.array([s.diagnostics["flight"][0] for s in steps])
    terms = np.array([s.terms["flight_penalty"] for s in steps])
    np.testing.assert_allclose(terms, -flight)
    assert terms[0] == -1.0 and np.any((terms > -1.0) & (terms < 0.0))  # in the air, then part of a step
    assert np.all(terms[-20:] == 0.0)
    np.testing.assert_allclose(_shaping(steps), 1.0 * terms, atol=1e-9)


def test_the_support_balance_plugin_charges_a_gait_on_one_foot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """On the real model: each step's term is the moving averages of the gait record's own foot loads, restarted
    with the episode; standing on one foot costs the full weight, on both almost nothing. Fed by hand: a hop on
    one foot costs the full weight, an alternating gait little."""
    for action, loaded, cost in ((1, [1.0, 0.0], -1.0), (2, [1.0, 1.0], 0.0)):
        site = tmp_path / f"action{action}"
        site.mkdir()
        steps = _dropped(site, monkeypatch, "passive_walk_balance_state.yaml", action)
        loads = np.array([s.diagnostics["foot_load"] for s in steps])
        mean, expected = loads[0], []
        for k, load in enumerate(loads):
            mean = load if k == 0 else mean + (load - mean) / 20
            expected.append(-abs(mean[0] - mean[1]) / max(mean.sum(), 0.1))
        terms = np.array([s.terms["support_balance"] for s in steps])
        np.testing.assert_allclose(terms, expected, atol=1e-12)
        np.testing.assert_allclose(loads[-1], loaded)
        assert terms[-1] == pytest.approx(cost, abs=0.02)
        np.testing.assert_allclose(_shaping(steps), 0.5 * terms, atol=1e-9)

    from embody_impact_penalty import SupportBalance, SupportBalanceConfig

    from embody.rewards.base import StepState

    def episode(loads: list[tuple[float, float]]) -> list[float]:
        return [term(StepState(x=0.0, z=0.8, xdot=1.5, foot_load=load, step=k + 1)) for k, load in enumerate(loads)]

    term = SupportBalance("support_balance", SupportBalanceConfig())
    hop = episode([(float(k % 8 < 2), 0.0) for k in range(200)])  # in the air 3/4 of the time, as the hops are
    assert hop[-1] == pytest.approx(-1.0)
    alternating = episode([(float(k % 8 < 4), float(k % 8 >= 4)) for k in range(200)])
    # Each foot 200 ms in turn, as the runs' 400 ms strides: a ripple about a small mean
    assert np.mean(alternating[40:]) > -0.15 and min(alternating[40:]) > -0.25
    assert alternating[0] == -1.0  # one foot down at the first step
    assert episode([(0.5, 0.5)])[0] == 0.0  # a new episode forgets the last
    sys.modules.pop("embody_impact_penalty", None)
