"""Plugins: entry points load one at a time; a broken one warns and the rest keep working."""

from __future__ import annotations

import json
import sys
from pathlib import Path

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
