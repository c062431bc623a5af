"""What the walking benchmarks (from state, from pixels) share: one `embody sweep` per seed with nothing but the
budget, the seed, the jobs and the folder; the run directory of a preset; `embody eval` once per finished run on
level ground and the paper's slopes; `embody analyze`; and the machine's name for the results page."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from embody.agents.dreamerv2.precision import cpu_has_native_bf16
from embody.recipe import load
from embody.rundir import RunDir

SLOPES = ["-5", "-3", "0", "3"]  # degrees; a descending slope is negative
EVAL_EPISODES = 5


def benchmark_env() -> dict[str, str]:
    """The environment of the benchmarks' subprocesses: EGL rendering unless set, one thread per job."""
    return {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "OMP_NUM_THREADS": "1"}


def set_flags(*overrides: str) -> list[str]:
    """A `--set` flag before each `key=value` recipe override, as `embody run` and `embody sweep` take them."""
    return [arg for override in overrides for arg in ("--set", override)]


def sweep_command(
    presets: Sequence[Path], seed: int, steps: int, jobs: int, out: Path, overrides: Sequence[str] = ()
) -> list[str]:
    """One `embody sweep` of ``presets`` for one seed; ``overrides`` are `--set`s (tests only)."""
    flags = {"--seeds": seed, "--steps": steps, "--jobs": jobs, "--out": out}
    head = [sys.executable, "-m", "embody", "sweep", *map(str, presets), *map(str, sum(flags.items(), ()))]
    return [*head, *set_flags(*overrides)]


def preset_run(out: Path, preset: Path, seed: int, overrides: Sequence[str] = ()) -> RunDir:
    """The run directory `embody sweep --out OUT` trains ``preset`` into for ``seed``."""
    return RunDir(out / load(preset, list(overrides)).name / f"seed{seed}")


def evaluated(run: RunDir) -> bool:
    """Whether the run is finished and has an evaluation newer than its DONE."""
    summary, done = run.eval_summary, run.done
    return done.exists() and summary.exists() and summary.stat().st_mtime > done.stat().st_mtime


def evaluate_once(run: RunDir, cwd: Path, slopes: Sequence[str] = SLOPES, episodes: int = EVAL_EPISODES) -> None:
    """`embody eval` of a finished run, unless an evaluation newer than its DONE is there (a rerun resumes)."""
    if evaluated(run):
        return
    cmd = [sys.executable, "-m", "embody", "eval", str(run.path), "--slopes", *slopes, "--episodes", str(episodes)]
    subprocess.run(cmd, cwd=cwd, check=True, env=benchmark_env(), stdout=subprocess.DEVNULL)


def analyze(runs: Sequence[RunDir], out: Path, cwd: Path) -> None:
    """`embody analyze` over ``runs`` into the report folder ``out``."""
    cmd = [sys.executable, "-m", "embody", "analyze", *(str(r.path) for r in runs), "-o", str(out)]
    subprocess.run(cmd, cwd=cwd, check=True, env=benchmark_env(), stdout=subprocess.DEVNULL)


def cpu_name() -> str:
    """The CPU's model name as /proc/cpuinfo gives it, and whether it multiplies bf16 natively: the figures of a
    page depend on both, and the model name alone ("AMD EPYC") does not say which precision `auto` trained in."""
    try:
        line = next(line for line in Path("/proc/cpuinfo").read_text().splitlines() if "model name" in line)
        model = line.split(":", 1)[1].strip()
    except (OSError, StopIteration):
        model = platform.processor() or "unknown CPU"
    return f"{model} ({'native bf16' if cpu_has_native_bf16() else 'no native bf16: fp32'})"
