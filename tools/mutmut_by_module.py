"""Run mutmut over the modules where a silent bug changes a result, one module at a time, each with the tests
that exercise it, and print the score per module (see docs/testing.md).

    PYTHONPATH=<dir with mutmut> python tools/mutmut_by_module.py [module ...] [--work /tmp/embody-mutmut]

Each module gets its own copy of the tree under ``--work`` with ``[tool.mutmut]`` narrowed to that module and
its tests: mutmut runs, per mutant, only the selected tests that reached the mutated function, so a narrow
selection is what makes the run fit on two shared cores. ``results.json`` in the work directory collects the
counts and every surviving mutant's name for the survivors' list in docs/testing.md.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from worktree import copy_worktree

ROOT = Path(__file__).resolve().parents[1]

# module → the test files that exercise it (fast ones; none that start the CLI in a subprocess).
MODULES = {
    "embody/rewards/*": ["tests/test_rewards.py", "tests/test_wiring_reward.py"],
    "embody/sim/action_table.py": ["tests/test_actions.py", "tests/test_wiring_actions.py"],
    "embody/training/episode.py": ["tests/test_wiring_learner.py", "tests/test_wiring_records.py"],
    "embody/training/replay.py": ["tests/test_train_replay.py", "tests/test_wiring_learner.py"],
    "embody/analysis/energy.py": ["tests/test_analysis_energy.py", "tests/test_wiring_records.py"],
    "embody/agents/dreamerv2/behavior.py": ["tests/test_wiring_learner.py", "tests/test_dreamer_model.py"],
    "embody/agents/dreamerv2/world_model.py": ["tests/test_wiring_learner.py", "tests/test_dreamer_model.py"],
    "embody/sim/simulation.py": [
        "tests/test_wiring_reward.py",
        "tests/test_wiring_envs.py",
        "tests/test_env.py",
        "tests/test_simulation.py",
        "tests/test_physics_energy.py",
    ],
    "embody/analysis/gait.py": ["tests/test_analysis_gait.py", "tests/test_analysis_gait_plot.py"],
    "embody/training/checkpoint.py": ["tests/test_checkpoint.py", "tests/test_wiring_learner.py"],
}
STATUS = re.compile(
    r"^\s*(\S+): (killed|survived|no tests|timeout|suspicious|skipped|segfault|check was interrupted"
    r" by user|not checked|caught by type check)\s*$"
)


def config(module: str, tests: list[str]) -> str:
    """The [tool.mutmut] table for one module."""
    quoted = ", ".join(f'"{t}"' for t in tests)
    return (
        "[tool.mutmut]\n"
        'source_paths = ["embody/"]\n'
        f'only_mutate = ["{module}"]\n'
        'also_copy = ["presets/", "plugins/", "benchmarks/", "tools/"]\n'
        'process_isolation = "forkserver"\n'
        # Import the heavy libraries before the fork, not by a pytest collection: torchrl's log handler would
        # otherwise hold the collection's closed capture stream, and every capsys test would fail (a false kill).
        'forkserver_warmup = "import"\n'
        'preload_modules_file = "tools/mutmut_preload.txt"\n'
        # mutmut's wall timeout is 15 × the tests' clean time; on a shared machine a starved run would be a "timeout".
        "timeout_multiplier = 60.0\n"
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-k", "not parallel"]\n'
        f"pytest_add_cli_args_test_selection = [{quoted}]\n"
    )


def mutmut_tree(dest: Path, module: str, tests: list[str]) -> None:
    """The working tree (tracked and untracked, not ignored) with pyproject's [tool.mutmut] for ``module``."""
    copy_worktree(dest)
    pyproject = (dest / "pyproject.toml").read_text()
    pyproject = pyproject.split("\n# Mutation testing")[0].split("\n[tool.mutmut]")[0]
    (dest / "pyproject.toml").write_text(pyproject.rstrip() + "\n\n" + config(module, tests))


def run_module(work: Path, module: str) -> dict:
    """mutmut run + results for one module → counts, survivors and seconds."""
    tree = work / re.sub(r"[^A-Za-z0-9]+", "_", module).strip("_")
    shutil.rmtree(tree, ignore_errors=True)
    mutmut_tree(tree, module, MODULES[module])
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    # The copy's mutants/ must be what the tests import: drop this checkout from PYTHONPATH (mutmut may sit there).
    paths = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and Path(p).resolve() != ROOT]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    t0 = time.time()
    run = subprocess.run(
        [sys.executable, "-m", "mutmut", "run", "--max-children", "2"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
    )
    seconds = time.time() - t0
    out = subprocess.run(
        [sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=tree, env=env, capture_output=True, text=True
    ).stdout
    counts: dict[str, int] = {}
    survivors = []
    for line in out.splitlines():
        m = STATUS.match(line)
        if m:
            counts[m.group(2)] = counts.get(m.group(2), 0) + 1
            if m.group(2) in ("survived", "no tests", "timeout", "suspicious"):
                survivors.append(f"{m.group(1)}: {m.group(2)}")
    if not counts or counts.get("not checked"):
        tail = "\n".join((run.stdout + run.stderr).replace("\r", "\n").splitlines()[-15:])
        print(f"{module}: mutmut produced no results (exit {run.returncode})\n{tail}", file=sys.stderr)
    killed = counts.get("killed", 0) + counts.get("timeout", 0)
    total = sum(counts.values())
    return {
        "module": module,
        "counts": counts,
        "killed": killed,
        "total": total,
        "seconds": round(seconds),
        "survivors": survivors,
    }


def main() -> int:
    """Run the named modules (default: all, in order) and write results.json."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("modules", nargs="*", help=f"some of: {', '.join(MODULES)} (default: all)")
    parser.add_argument("--work", type=Path, default=Path("/tmp/embody-mutmut"))
    args = parser.parse_args()
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        parser.error(f"unknown module(s) {unknown}; known: {', '.join(MODULES)}")
    args.work.mkdir(parents=True, exist_ok=True)
    results_file = args.work / "results.json"
    results = json.loads(results_file.read_text()) if results_file.exists() else {}
    for module in args.modules or list(MODULES):
        r = run_module(args.work, module)
        results[module] = r
        results_file.write_text(json.dumps(results, indent=2))
        score = f"{100 * r['killed'] / r['total']:.0f} %" if r["total"] else "—"
        print(f"{module}: {r['killed']}/{r['total']} killed ({score}) in {r['seconds']} s; {r['counts']}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
