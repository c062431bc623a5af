"""The layout rules of the package: the core reads bodies through their contract, functions stay short,
and no stage imports a later one."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import mujoco
import pytest
from conftest import ROOT

from embody.bodies.planar_biped import PlanarBiped, PlanarBipedConfig

PACKAGE = ROOT / "embody"
# The paper's reward term is named after the pelvis, and the human data names its joints; neither is a
# lookup of a body part.
ALLOWED = {PACKAGE / "rewards" / "pelvis_height.py", PACKAGE / "analysis" / "human.py"}


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "bodies" not in p.relative_to(PACKAGE).parts)


def _strings(path: Path) -> set[str]:
    return {n.value for n in ast.walk(ast.parse(path.read_text())) if isinstance(n, ast.Constant) and isinstance(n.value, str)}


def test_no_module_outside_bodies_names_a_body_part() -> None:
    spec = mujoco.MjSpec()
    parts = PlanarBiped(PlanarBipedConfig()).build(spec)
    model = spec.compile()
    names = {model.body(i).name for i in range(model.nbody)} | {model.joint(i).name for i in range(model.njnt)}
    names |= {model.geom(i).name for i in range(model.ngeom)} | {model.site(i).name for i in range(model.nsite)}
    names |= {"pelvis", "pelvis_x", "pelvis_z", "ankle", "sole"}
    names -= {"", "ground"}  # the ground is the terrain's, which declares it
    assert parts.root in names  # the probe knows the body's real element names
    found = {str(p.relative_to(ROOT)): sorted(_strings(p) & names) for p in _modules() if p not in ALLOWED}
    assert {k: v for k, v in found.items() if v} == {}


def test_no_function_is_longer_than_60_lines() -> None:
    long = []
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.end_lineno - node.lineno >= 60:
                long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1})")
    assert long == []


@pytest.mark.parametrize("recipe", ["presets/passive_walk.yaml", "presets/state/torque_walk.yaml"])
def test_validate_does_not_import_torch(recipe: str) -> None:
    code = (
        "import sys; from embody.cli import main; rc = main(['validate', sys.argv[1]]);"
        "heavy = sorted(m for m in ('torch', 'torchrl', 'tensordict', 'tensorboard') if m in sys.modules);"
        "print(heavy); sys.exit(rc or bool(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code, str(ROOT / recipe)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
