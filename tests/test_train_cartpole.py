"""The slow learning check: DreamerV2 (tiny) on CartPole-v1 from state reaches ≥ 300 in 20,000 env steps."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "learning_known_task.py"


@pytest.mark.slow
def test_dreamerv2_learns_cartpole(tmp_path: Path) -> None:
    import torch

    torch.set_num_threads(1)
    spec = importlib.util.spec_from_file_location("learning_known_task", BENCH)
    assert spec and spec.loader
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    rows, final = bench.run(steps=20_000, seed=0, out=tmp_path, progress=False)
    assert rows[-1][0] >= 20_000
    assert final >= 300, f"mean return of the last 10 episodes: {final:.1f}"
