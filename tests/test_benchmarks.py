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
