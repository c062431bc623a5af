"""Atomic training checkpoints (agent, optimisers, replay buffer, RNG states, counters) and CSV helpers.

A checkpoint is a directory written under a temporary name and renamed into place; the ``latest`` pointer file
is then replaced atomically, so a crash at any moment leaves the previous checkpoint usable.
"""

from __future__ import annotations

import csv
import json
import os
import random
import shutil
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from embody import __version__


def _rng_state() -> dict[str, Any]:
    return {"python": random.getstate(), "numpy": np.random.get_state(), "torch": torch.get_rng_state()}


def _set_rng_state(state: dict[str, Any]) -> None:
    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])


def save_checkpoint(root: Path, agent: Any, replay: Any, counters: dict[str, Any], keep: int = 1) -> Path:
    """Write a checkpoint directory, point ``root/latest`` at it, and prune all but the ``keep`` newest."""
    root.mkdir(parents=True, exist_ok=True)
    name = f"step{counters['env_step']:010d}-{time.time_ns()}"
    tmp = root / f"{name}.tmp"
    tmp.mkdir()
    torch.save(
        {"agent": agent.state_dict(), "counters": dict(counters), "rng": _rng_state()}, tmp / "state.pt"
    )
    replay.dumps(tmp / "replay")
    os.replace(tmp, root / name)
    pointer = root / "latest.tmp"
    pointer.write_text(name)
    os.replace(pointer, root / "latest")
    done = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.endswith(".tmp"))
    for old in done[: max(0, len(done) - keep)]:
        if old.name != name:
            shutil.rmtree(old, ignore_errors=True)
    for stale in root.glob("*.tmp"):  # left by a crash in the middle of an earlier save
        shutil.rmtree(stale, ignore_errors=True) if stale.is_dir() else stale.unlink(missing_ok=True)
    return root / name


def latest_checkpoint(root: Path) -> Path | None:
    """The checkpoint directory ``root/latest`` points at, or None before the first checkpoint."""
    pointer = root / "latest"
    return root / pointer.read_text().strip() if pointer.exists() else None


def load_checkpoint(root: Path, agent: Any, replay: Any) -> dict[str, Any]:
    """Restore the checkpoint ``root/latest`` points at into ``agent`` and ``replay``; return its counters."""
    path = latest_checkpoint(root)
    state = torch.load(
        path / "state.pt", weights_only=False, map_location="cpu"
    )  # resumable on another device
    agent.load_state_dict(state["agent"])
    replay.loads(path / "replay")
    _set_rng_state(state["rng"])
    return dict(state["counters"])


def saved_replay_capacity(root: Path) -> int | None:
    """The replay capacity of the checkpoint ``root/latest`` points at, or None without one."""
    path = latest_checkpoint(root)
    if path is None:
        return None
    return int(json.loads((path / "replay" / "replay.json").read_text())["capacity"])


def read_rows(path: Path, keep: Callable[[dict[str, str]], bool] | None = None) -> list[dict[str, str]]:
    """Read a CSV as dict rows; with ``keep``, atomically rewrite the file with only the kept rows."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        reader = csv.DictReader(f)
        columns, rows = reader.fieldnames, list(reader)
    if keep is None:
        return rows
    rows = [r for r in rows if keep(r)]
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, columns or [])
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp, path)
    return rows


def git_commit() -> str | None:
    """The git commit of the embody source tree, if it is a git checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True,
                             text=True, timeout=5)  # fmt: skip
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def write_meta(path: Path, **extra: Any) -> None:
    """meta.json: package versions, git commit, start time, and ``extra``."""
    import tensordict
    import torchrl

    meta = {"embody_version": __version__, "git_commit": git_commit(), "torch": torch.__version__,
            "torchrl": torchrl.__version__, "tensordict": tensordict.__version__,
            "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"), **extra}  # fmt: skip
    path.write_text(json.dumps(meta, indent=2))
