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
    return {
        n.value
        for n in ast.walk(ast.parse(path.read_text()))
        if isinstance(n, ast.Constant) and isinstance(n.value, str)
    }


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


# Stages in the order data flows (DESIGN.md): a module may import its own layer and the ones before it.
LAYERS = [
    ("embody", "embody.errors", "embody.config", "embody.hookspecs", "embody.rundir", "embody.runlock"),
    ("embody.components", "embody.registry"),
    (
        "embody.bodies",
        "embody.actuators",
        "embody.passive",
        "embody.terrains",
        "embody.rewards",
        "embody.builtins",
    ),
    ("embody.training.config", "embody.agents.dreamerv2.config", "embody.recipe_source", "embody.recipe"),
    ("embody.recipe_schema",),  # what a recipe holds, read and described
    ("embody.sim",),
    ("embody.envs",),
    ("embody.agents",),
    # Analysis is pure functions over episode arrays and readers of run dirs: training writes metrics.csv rows
    # with its episode summary, so the summary has one home.
    ("embody.analysis",),
    ("embody.check",),  # physics acceptance checks: simulations measured with the gait analysis
    ("embody.training",),
    ("embody.evaluate", "embody.sweep"),
    ("embody.commands", "embody.cli", "embody.__main__"),
]


def _layer(module: str) -> int:
    """The layer of the longest prefix of `module` named in LAYERS."""
    best = max((p for layer in LAYERS for p in layer if module == p or module.startswith(p + ".")), key=len)
    return next(i for i, layer in enumerate(LAYERS) if best in layer)


def _imports(path: Path) -> set[str]:
    """Every embody module `path` imports, at module level or inside functions."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in found if m == "embody" or m.startswith("embody.")}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def test_no_stage_imports_a_later_one() -> None:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    upward = []
    for name, path in modules.items():
        for target in _imports(path):
            target = max((m for m in modules if target == m or target.startswith(m + ".")), key=len, default=None)
            if target is not None and _layer(target) > _layer(name):
                upward.append(f"{name} -> {target}")
    assert upward == []


def test_no_circular_imports_at_module_level() -> None:
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        top = [n for n in ast.parse(path.read_text()).body if isinstance(n, ast.Import | ast.ImportFrom)]
        targets = set()
        for node in top:
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
            targets |= {m for m in modules for n in names if n == m and m != name}
        graph[name] = targets
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                cycles.append(" -> ".join([*stack[stack.index(nxt) :], nxt]))
            elif nxt not in state:
                visit(nxt, [*stack, nxt])
        state[node] = 2

    for module in graph:
        if module not in state:
            visit(module, [module])
    assert cycles == []


def test_nothing_imports_a_benchmark() -> None:
    """Benchmarks are scripts a user runs; code they share with the package or the tests lives in embody/."""
    names = {p.stem for p in (ROOT / "benchmarks").rglob("*.py")}
    sources = [
        p for folder in ("embody", "tests", "plugins", "benchmarks", "tools") for p in (ROOT / folder).rglob("*.py")
    ]
    importers = []
    for path in sources:
        for node in ast.walk(ast.parse(path.read_text())):
            imported = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.level == 0:
                imported = [node.module or ""]
            if any(n.split(".")[0] in names or n.startswith("benchmarks") for n in imported):
                importers.append(str(path.relative_to(ROOT)))
    assert importers == [] and '"benchmarks"' not in (ROOT / "tests" / "conftest.py").read_text()
