"""The GPU smoke benchmark's CPU path, so that it cannot rot: the device line, the update timed eager and compiled
(CUDA graphs skipped with the reason), a short `embody run` of the paper preset at tiny size, and a projection
that is the arithmetic of the figures it printed; and the compile seam's switch between Inductor's modes.

On a GPU: `MUJOCO_GL=egl python benchmarks/gpu_smoke.py` (docs/gpu.md)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import torch
from conftest import ROOT

from embody.agents.dreamerv2 import compile as seam
from embody.agents.dreamerv2.precision import resolve_precision
from embody.sweep.benchmark import set_flags

# small shapes so the CPU path takes about a minute; the paper's run passes none of these
SETS = ["agent.batch_size=4", "agent.batch_length=16", "control.episode_steps=50", "train.train_ratio=8"]


def test_the_cpu_path_times_updates_runs_the_preset_and_projects_from_its_figures() -> None:
    cmd = [
        sys.executable,
        "benchmarks/gpu_smoke.py",
        "--device",
        "cpu",
        "--size",
        "tiny",
        "--steps",
        "300",
        "--iters",
        "2",
        *set_flags(*SETS),
    ]
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    out = proc.stdout
    assert proc.returncode == 0, out[-3000:] + proc.stderr[-3000:]
    auto = resolve_precision("auto", torch.device("cpu"))
    assert f"({'native bf16' if auto == 'bf16' else 'no native bf16: fp32'})" in out and f"auto -> {auto}" in out
    assert "update: tiny DreamerV2, batch 4 × 16" in out
    update = {m[0]: float(m[1]) for m in re.findall(r"^\s*(eager|compiled): ([\d.]+) s per update", out, re.M)}
    assert set(update) == {"eager", "compiled"} and all(v > 0 for v in update.values())
    assert re.search(r"cudagraphs: skipped: CUDA graphs need a CUDA device", out)
    collect = float(re.search(r"collect: ([\d.]+) ms per env step", out)[1]) / 1e3
    run = re.search(r"embody run: (\d+) env steps, (\d+) updates", out)
    # 300 steps, no prefill: learning starts once a 16-step slice is stored, then 8 / 64 updates per env step
    assert run and int(run[1]) == 300 and 30 <= int(run[2]) <= 38
    per_hour = float(re.search(r"([\d,]+) env steps per hour", out)[1].replace(",", ""))
    assert per_hour == pytest.approx(3600 / (collect + 8 / 64 * update["compiled"]), rel=0.02)
    # the paper's sweep: 4 recipes × 10 seeds, 1,000,000 steps each at train_ratio 80 over 16 × 50 batches
    runs, hours = re.search(r"paper sweep paper.yaml: (\d+) runs, ([\d,.]+) device-hours", out).groups()
    expected = 40 * 1_000_000 * (collect + 80 / 800 * update["compiled"]) / 3600
    assert int(runs) == 40 and float(hours.replace(",", "")) == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize(
    ("device", "cudagraphs", "mode"), [("cuda", None, "reduce-overhead"), ("cuda", False, None), ("cpu", None, None)]
)
def test_compile_steps_runs_cuda_graphs_on_cuda_unless_told_not_to(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, device: str, cudagraphs: bool | None, mode: str | None
) -> None:
    monkeypatch.setenv("TORCHINDUCTOR_CACHE_DIR", str(tmp_path))
    modes = []
    monkeypatch.setattr(torch, "compile", lambda fn, mode=None, dynamic=None: modes.append(mode) or fn)
    world_model = SimpleNamespace(rssm=SimpleNamespace(observe_step=len), objective=len)
    behavior = SimpleNamespace(imagine_step=len, objective=len)
    seam.compile_steps(world_model, behavior, torch.device(device), "step", cudagraphs=cudagraphs)
    assert modes == [mode] * 4
