"""Recipes: extends, overrides, and one clear line for each kind of mistake (exit code 2, no traceback)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import PRESETS, preset

from embody.cli import main
from embody.recipe import RecipeError, load

BASE = PRESETS / "passive_walk.yaml"


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _error(capsys: pytest.CaptureFixture[str], path: Path) -> str:
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    return err


def test_extends_is_relative_to_the_file_and_deep_merges() -> None:
    run = preset("passive_run")
    assert run.name == "passive_run"
    assert run.rewards["forward_velocity"].target == 2.5
    assert run.rewards["forward_velocity"].v0 == 0.2  # kept from the base
    assert list(run.actuators) == ["vas", "gas", "hip"]


def test_set_overrides_a_nested_field() -> None:
    recipe = load(BASE, ["rewards.forward_velocity.target=2.5", "terrain.angle=-3"])
    assert recipe.rewards["forward_velocity"].target == 2.5
    assert recipe.terrain.angle == -3
    with pytest.raises(RecipeError, match="expected KEY=VALUE"):
        load(BASE, ["rewards.forward_velocity.target"])


def test_every_preset_validates(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in PRESETS.rglob("*.yaml") if p.parent.name != "sweeps")
    assert main(["validate", *files]) == 0
    assert capsys.readouterr().out.count("ok: ") == len(files)


def test_unknown_type_suggests_the_closest(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", f"extends: {BASE}\nactuators:\n  vas: {{type: pnuematic_spring}}\n")
    err = _error(capsys, path)
    assert "actuators.vas.type: unknown actuator 'pnuematic_spring'" in err
    # every built-in, sorted (an installed plugin's types, e.g. embody-sea's series_elastic, may sit among them)
    assert re.search(r"known: pneumatic_spring, quasi_direct_drive, (\w+, )*servo\b", err), err
    assert "(did you mean 'pneumatic_spring'?)" in err


def test_misspelled_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", f"extends: {BASE}\nactuators:\n  vas: {{stifness: 8000}}\n")
    err = _error(capsys, path)
    assert "actuators.vas.stifness: unknown key" in err
    assert "stiffness, damping" in err and "(did you mean 'stiffness'?)" in err


def test_string_where_a_number_belongs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", f"extends: {BASE}\nactuators:\n  vas: {{stiffness: stiff}}\n")
    err = _error(capsys, path)
    assert "actuators.vas.stiffness:" in err and "valid number" in err and "'stiff'" in err


def test_missing_required_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", f"extends: {BASE}\nrewards:\n  forward_velocity: {{target: null}}\n")
    assert "rewards.forward_velocity.target: required field missing" in _error(capsys, path)


def test_missing_extends_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", "extends: nothere.yaml\nname: x\n")
    err = _error(capsys, path)
    assert "extends: 'nothere.yaml' not found" in err and str(tmp_path / "nothere.yaml") in err


def test_cyclic_extends(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _write(tmp_path, "b.yaml", "extends: a.yaml\n")
    path = _write(tmp_path, "a.yaml", "extends: b.yaml\n")
    assert "cyclic extends: a.yaml -> b.yaml -> a.yaml" in _error(capsys, path)


def test_yaml_syntax_error_gives_the_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path, "r.yaml", "name: x\nbody: [1, 2\nterrain: 3\n")
    assert f"{path}:3:" in _error(capsys, path)


def test_cli_error_has_no_traceback(tmp_path: Path) -> None:
    path = _write(tmp_path, "r.yaml", f"extends: {BASE}\nterrain: {{type: slope, angle: steep}}\n")
    proc = subprocess.run(
        [sys.executable, "-m", "embody", "validate", str(path)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "terrain.angle:" in proc.stderr and "'steep'" in proc.stderr


def test_changing_a_component_type_drops_the_old_types_fields() -> None:
    # The pixel fields (width, height, grayscale) mean nothing to a state observation.
    recipe = load(PRESETS / "passive_walk.yaml", ["observation.type=state"])
    assert recipe.observation.type == "state"
    state = load(PRESETS / "state" / "passive_walk.yaml")
    assert state.observation.type == "state" and state.name == "passive_walk_state"
    assert state.actuators == load(PRESETS / "passive_walk.yaml").actuators  # the paper's body, unchanged
