"""The slow learning check: DreamerV2 with the shipped defaults on CartPole-v1 from state reaches the issue's
per-seed floor (last-10-episode mean ≥ 350) in 20,000 env steps; a random policy gets about 22."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "learning_known_task.py"
FLOOR = 350.0  # every seed's last-10-episode mean (the benchmark's FLOOR; its mean-over-seeds bar needs 3 seeds)


@pytest.mark.slow
def test_dreamerv2_learns_cartpole(tmp_path: Path) -> None:
    cmd = [sys.executable, str(BENCH), "--seeds", "0", "--steps", "20000", "--threads", "1", "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    assert done.returncode in (0, 1), done.stderr[-3000:]  # 1: the three-seed mean bar, not this test's
    with (tmp_path / "dreamerv2" / "CartPole-v1" / "seed0" / "metrics.csv").open() as f:
        rows = [(int(r["env_step"]), float(r["return"])) for r in csv.DictReader(f)]
    final = sum(r for _, r in rows[-10:]) / 10
    assert rows[-1][0] >= 20_000
    assert final >= FLOOR, f"mean return of the last 10 episodes: {final:.1f}"
