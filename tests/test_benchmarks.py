"""The user benchmarks run as a user runs them, in a subprocess (nothing imports a benchmark)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import torch

from embody.agents.dreamerv2.precision import resolve_precision

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def test_learner_throughput_times_the_precision_auto_picks_and_profiles_a_real_update() -> None:
    cmd = [
        sys.executable,
        str(BENCHMARKS / "learner_throughput.py"),
        "--obs",
        "state",
        "--sizes",
        "tiny",
        "--threads",
        "1",
        "--iters",
        "1",
        "--variants",
        "eager",
        "--profile",
        "50",
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=True).stdout
    auto = resolve_precision("auto", torch.device("cpu"))
    assert f"precision auto -> {auto}: bf16 is {'native' if auto == 'bf16' else 'emulated'}" in out
    rows = re.findall(r"^\s+tiny\s+(bf16|fp32)\s", out, flags=re.M)
    assert rows == [auto]  # the other precision is not timed
    # the profile of the unfused update: operators costliest first, the dense layers among them
    listed = out.split("costliest operators: ")[1].splitlines()[0].split(", ")
    ops = [re.fullmatch(r"(\S+) (\d+) ms \((\d+)%\)", item) for item in listed]
    assert all(ops) and {"mm", "addmm"} <= {m.group(1) for m in ops}
    ms = [int(m.group(2)) for m in ops]
    assert ms == sorted(ms, reverse=True) and len(ms) == len({m.group(1) for m in ops}) > 10


def _torque_rows(diagnostic: str, *sets: str) -> list[list[str]]:
    """A benchmarks/diagnostics script as a user runs it on the torque model's state preset: its table's cells."""
    script = str(BENCHMARKS / "diagnostics" / diagnostic)
    recipe = str(BENCHMARKS.parent / "presets" / "state" / "torque_walk.yaml")
    out = subprocess.run([sys.executable, script, recipe, *sets], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return [line.split("|")[1:-1] for line in out.stdout.splitlines() if line.startswith("| torque_walk |")]


def test_landing_stiffness_prints_each_drop_and_a_softer_ground_lands_softer() -> None:
    """The diagnostic as a user runs it, on the shipped ground and on a recipe override of it."""

    def peaks(*sets: str) -> list[float]:
        rows = _torque_rows("landing_stiffness.py", *sets)
        assert [r[1].strip() for r in rows] == ["0", "1", "2", "5", "10", "20", "30"]
        return [float(r[3]) for r in rows]

    shipped, soft = peaks(), peaks("--set", "terrain.timeconst=0.02", "--set", "terrain.dampratio=1")
    assert 2.9 < shipped[2] < 3.3 and all(s < h for s, h in zip(soft[1:], shipped[1:], strict=True))


def test_swing_time_prints_every_joint_and_an_override_reaches_the_servos() -> None:
    """The diagnostic as a user runs it: the torque knee's out-and-back rows, and a lighter rotor swings faster."""

    def knee(*sets: str) -> list[float]:
        rows = _torque_rows("swing_time.py", *sets)
        assert [r[1].strip() for r in rows] == ["hip flexion"] * 2 + ["knee flexion"] * 3 + ["ankle plantarflexion"] * 2
        return [float(r[4]) for r in rows if r[1].strip() == "knee flexion"]

    shipped, light = knee(), knee("--set", "actuators.knee.armature=2")
    assert shipped == sorted(shipped) and 0.7 < shipped[1] < 0.9  # 0.6 rad out and back
    assert all(a < 0.7 * s for a, s in zip(light, shipped, strict=True))  # the damper still caps it at τ/c
