"""Third-party plugins: `plugins/embody-sea` (an actuator) and `plugins/embody-telescopic` (a body) installed as
packages, found through their entry points, and their recipes trained, evaluated and analysed by the CLI.

Both packages are pip-installed into a temporary target directory that only the subprocesses see (PYTHONPATH),
so the running venv and the other tests are untouched; they are built from copies, so the checkout stays clean.
The packages' own test suites run here too, against the installed packages, so CI runs them.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from importlib import metadata
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import yaml
from conftest import ROOT

from embody.sweep.benchmark import set_flags

PLUGINS = ROOT / "plugins"
# package -> (component kind, type name, recipe, run name, observable joints per side, actuators)
PACKAGES = {
    "embody-sea": ("actuator", "series_elastic", "recipes/passive_sea_hip.yaml", "passive_sea_hip", 4, 6),
    "embody-telescopic": (
        "body",
        "telescopic_biped",
        "recipes/telescopic_walk.yaml",
        "telescopic_walk",
        2,
        4,
    ),
}
STEPS, EPISODE = 300, 100
TINY = [
    "--size",
    "tiny",
    "--steps",
    str(STEPS),
    "--no-progress",
    *set_flags(
        "observation={type: state}",
        f"control.episode_steps={EPISODE}",
        "train.prefill_episodes=1",
        "train.train_ratio=8",
        "train.checkpoint_every=300",
        "train.eval_every=300",
        "train.log_every=100",
        "agent.batch_size=4",
        "agent.batch_length=20",
        "train.torch_threads=1",
        "train.replay_capacity=1000",
        "agent.compile=false",
    ),
]


def _run(args: list[str], env: dict[str, str], timeout: int = 300) -> subprocess.CompletedProcess[str]:
    """Run a command; fail with its output if it fails."""
    proc = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert proc.returncode == 0, f"{' '.join(args)} -> {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc


def _setuptools_version() -> tuple[int, ...]:
    try:
        return tuple(int(p) for p in metadata.version("setuptools").split(".")[:2] if p.isdigit())
    except metadata.PackageNotFoundError:
        return ()


def _embody(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return _run([sys.executable, "-m", "embody", *args], env)


@pytest.fixture(scope="module")
def env(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """An environment whose Python sees both plugins installed (entry points included) in a temporary site."""
    root = tmp_path_factory.mktemp("plugins")
    site = root / "site"
    # The venv's own setuptools builds offline when it meets the packages' `setuptools>=68`; else (a fresh 3.11
    # venv bundles 65) pip's isolated build fetches one, as CI's own `pip install -e .` does.
    isolation = ["--no-build-isolation"] if _setuptools_version() >= (68,) else []
    for package in PACKAGES:
        source = shutil.copytree(
            PLUGINS / package, root / package, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__")
        )
        _run(
            [sys.executable, "-m", "pip", "install", "-q", "--no-deps", *isolation, "--target", str(site), str(source)],
            dict(os.environ),
        )
    path = [str(site), str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]
    return dict(os.environ, PYTHONPATH=os.pathsep.join(path), MUJOCO_GL="egl", OMP_NUM_THREADS="1")


@pytest.mark.parametrize("package", list(PACKAGES))
def test_embody_check_passes_on_the_plugin_recipe(env: dict[str, str], package: str) -> None:
    """The physics acceptance bars a plugin author runs: the drop and random actions on level and -5°, 4 seeds of
    500 each as for the core's ablations (`embody check`'s default is 10)."""
    proc = _embody("check", str(PLUGINS / package / PACKAGES[package][2]), "--episodes", "4", env=env)
    assert "every bar met" in proc.stdout and "| drop: restitution |" in proc.stdout, proc.stdout


@pytest.fixture(scope="module")
def work(env: dict[str, str], tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """Both recipes trained and evaluated side by side, the packages' own tests beside them, one report after."""
    out = tmp_path_factory.mktemp("runs")

    def train_and_eval(package: str) -> Path:
        recipe = PLUGINS / package / PACKAGES[package][2]
        _embody("run", str(recipe), "--out", str(out), *TINY, env=env)
        run = out / PACKAGES[package][3] / "seed0"
        _embody("eval", str(run), "--slopes", "0", env=env)
        return run

    def own_tests(package: str) -> str:
        tests = PLUGINS / package / "tests"
        return _run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tests)], env).stdout

    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = {p: pool.submit(train_and_eval, p) for p in PACKAGES}
        tests = {p: pool.submit(own_tests, p) for p in PACKAGES}
        runs = {p: f.result() for p, f in runs.items()}
        tests = {p: f.result() for p, f in tests.items()}
    report = out / "report"
    _embody("analyze", *map(str, runs.values()), "-o", str(report), env=env)
    listing = _embody("plugins", env=env).stdout
    return {"runs": runs, "tests": tests, "report": report, "plugins": listing}


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


def test_plugins_are_found_through_their_entry_points(work: dict) -> None:
    rows = {tuple(line.split()) for line in work["plugins"].splitlines()}
    for package, (kind, name, *_) in PACKAGES.items():
        assert (kind, name, package, "0.1.0") in rows, work["plugins"]


@pytest.mark.parametrize("package", PACKAGES)
def test_the_packages_own_tests_pass_against_the_installed_package(work: dict, package: str) -> None:
    summary = work["tests"][package].strip().splitlines()[-1]
    assert " passed" in summary and "failed" not in summary and "error" not in summary, summary


@pytest.mark.parametrize("package", PACKAGES)
def test_run_trains_the_plugin_recipe(work: dict, package: str) -> None:
    kind, name, _, run_name, joints, actuators = PACKAGES[package]
    run = work["runs"][package]
    for file in ("recipe.resolved.yaml", "metrics.csv", "learning_curve.png", "DONE"):
        assert (run / file).is_file(), file
    resolved = yaml.safe_load((run / "recipe.resolved.yaml").read_text())
    assert resolved["name"] == run_name
    types = [resolved["body"]["type"]] if kind == "body" else [a["type"] for a in resolved["actuators"].values()]
    assert name in types
    rows = _rows(run / "metrics.csv")
    assert [int(r["env_step"]) for r in rows] == [EPISODE, 2 * EPISODE, 3 * EPISODE]
    assert all(float(r["energy_kj"]) > 0 and np.isfinite(float(r["return"])) for r in rows)
    episode = np.load(sorted((run / "episodes").glob("ep*.npz"))[-1])
    assert episode["joint_angles"].shape == (EPISODE, 2 * joints)  # the body's declared joints, both sides
    assert episode["work_abs"].shape == (EPISODE, actuators)
    assert float(rows[-1]["energy_kj"]) == pytest.approx(episode["work_abs"].sum() / 1000, rel=1e-5)


@pytest.mark.parametrize("package", PACKAGES)
def test_eval_runs_the_trained_policy(work: dict, package: str) -> None:
    run = work["runs"][package]
    (row,) = _rows(run / "eval" / "summary.csv")
    assert float(row["slope"]) == 0.0
    episode = np.load(run / "eval" / "slope+0" / "ep000.npz")
    assert episode["root"].shape == (EPISODE, 3) and np.isfinite(episode["root"]).all()
    assert float(row["energy_kj"]) == pytest.approx(episode["work_abs"].sum() / 1000, rel=1e-5)
    assert float(row["distance"]) == pytest.approx(episode["root"][-1, 0] - episode["root"][0, 0], abs=0.2)


def test_analyze_reports_both_plugin_recipes(work: dict) -> None:
    report = work["report"]
    text = (report / "report.md").read_text()
    for package in PACKAGES:
        name = PACKAGES[package][3]
        assert f"| {name} |" in text
        for figure in (f"snapshots_{name}.png", f"gait_{name}.png"):
            image = iio.imread(report / figure)
            assert image.ndim == 3 and image.astype(float).std() > 3, figure
    assert (report / "report.html").is_file() and (report / "learning_curves.png").is_file()
    # The human-reference table lists each body's declared angles: the telescopic legs have a hip and no ankle.
    assert "| telescopic_walk | walking | hip | **none: not compared**" in text
    assert "| telescopic_walk | walking | ankle |" not in text and "| telescopic_walk | walking | knee |" not in text
    assert "| passive_sea_hip | walking | ankle | human_walking_ankle_fukuchi2018.csv" in text
