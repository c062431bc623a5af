"""The slow learning check: DreamerV2 with the shipped defaults on CartPole-v1 from state reaches the issue's
per-seed floor (last-10-episode mean ≥ 350) in 20,000 env steps; a random policy gets about 22."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "learning_known_task.py"


@pytest.mark.slow
def test_dreamerv2_learns_cartpole(tmp_path: Path) -> None:
    spec = importlib.util.spec_from_file_location("learning_known_task", BENCH)
    assert spec and spec.loader
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    rows, final, _ = bench.run("CartPole-v1", steps=20_000, seed=0, out=tmp_path, threads=1)
    assert rows[-1][0] >= 20_000
    assert final >= bench.FLOOR["CartPole-v1"][0], f"mean return of the last 10 episodes: {final:.1f}"
