"""`embody schema` serves editors: every shipped recipe, the plugins' included, validates against the written JSON
Schema (written with every plugin under plugins/ on the path), and a misspelt type does not."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import jsonschema
import pytest
import yaml
from conftest import PRESETS, ROOT


def _recipes() -> list[Path]:
    """Shipped recipes: presets (runs, ablations) and plugin recipes; sweep files (a `recipes:` list) are not."""
    files = sorted([*PRESETS.rglob("*.yaml"), *(ROOT / "plugins").rglob("*.yaml")])
    return [f for f in files if "recipes" not in (yaml.safe_load(f.read_text()) or {})]


def _plugin_site(site: Path) -> list[Path]:
    """Make every package under plugins/ visible as installed (dist-info with its `embody` entry points) without
    building it: the metadata goes to `site`; return the folders to put on PYTHONPATH."""
    paths = [site]
    for project in sorted((ROOT / "plugins").glob("*/pyproject.toml")):
        meta = tomllib.loads(project.read_text())["project"]
        points = meta.get("entry-points", {}).get("embody", {})
        info = site / f"{meta['name'].replace('-', '_')}-{meta.get('version', '0')}.dist-info"
        info.mkdir(parents=True)
        (info / "METADATA").write_text(
            f"Metadata-Version: 2.1\nName: {meta['name']}\nVersion: {meta.get('version', '0')}\n"
        )
        (info / "entry_points.txt").write_text("[embody]\n" + "".join(f"{k} = {v}\n" for k, v in points.items()))
        paths.append(project.parent / "src")
    return paths


@pytest.fixture(scope="module")
def validator(tmp_path_factory: pytest.TempPathFactory) -> jsonschema.Draft202012Validator:
    """The schema as `embody schema` writes it with every plugin under plugins/ installed."""
    tmp = tmp_path_factory.mktemp("schema")
    path = tmp / "recipe.schema.json"
    pythonpath = os.pathsep.join(map(str, [*_plugin_site(tmp / "site"), ROOT]))
    out = subprocess.run(
        [sys.executable, "-m", "embody", "schema", "-o", str(path)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": pythonpath},
        timeout=300,
    )
    assert out.returncode == 0 and "failed to load" not in out.stderr, out.stderr
    schema = json.loads(path.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def _errors(validator: jsonschema.Draft202012Validator, recipe: dict) -> list[str]:
    return [f"{'.'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(recipe)]


def test_the_shipped_recipes_include_extends_recipes() -> None:
    recipes = _recipes()
    assert len(recipes) >= 7
    assert any("plugins" in f.parts for f in recipes)
    assert sum("extends" in yaml.safe_load(f.read_text()) for f in recipes) >= 3


@pytest.mark.parametrize("path", _recipes(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_recipe_validates(validator: jsonschema.Draft202012Validator, path: Path) -> None:
    assert _errors(validator, yaml.safe_load(path.read_text())) == []


@pytest.mark.parametrize("name", ["passive_walk.yaml", "ablations/springs_servo_hip.yaml"])
def test_a_misspelt_type_fails(validator: jsonschema.Draft202012Validator, name: str) -> None:
    recipe = yaml.safe_load((PRESETS / name).read_text())
    assert _errors(validator, recipe) == []
    bad = copy.deepcopy(recipe)
    bad["actuators"]["hip"]["type"] = "sevro"
    assert _errors(validator, bad)


def test_the_schema_has_the_plugin_types(validator: jsonschema.Draft202012Validator) -> None:
    types = {
        d["properties"]["type"].get("const")
        for d in validator.schema["$defs"].values()
        if "type" in d.get("properties", {})
    }
    assert {"series_elastic", "telescopic_biped", "pneumatic_spring", "planar_biped"} <= types


def test_a_complete_recipe_must_be_complete_and_a_partial_one_need_not(
    validator: jsonschema.Draft202012Validator,
) -> None:
    recipe = yaml.safe_load((PRESETS / "passive_walk.yaml").read_text())
    del recipe["name"]
    assert any("'name' is a required property" in e for e in _errors(validator, recipe))
    partial = {
        "extends": "../passive_walk.yaml",
        "passive": None,
        "rewards": {"forward_velocity": {"target": 2.5}},
    }
    assert _errors(validator, partial) == []
    assert _errors(validator, {**partial, "nmae": "x"})  # unknown keys still fail a partial recipe
    assert _errors(validator, {**partial, "terrain": {"angle": 45}})  # and so do ranges
