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
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from embody import __version__
from embody.errors import RunError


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
    torch.save({"agent": agent.state_dict(), "counters": dict(counters), "rng": _rng_state()}, tmp / "state.pt")
    replay.dumps(tmp / "replay")
    os.replace(tmp, root / name)
    _write_atomic(root / "latest", name)
    done = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.endswith(".tmp"))
    for old in done[: max(0, len(done) - keep)]:
        if old.name != name:
            shutil.rmtree(old, ignore_errors=True)
    for stale in root.glob("*.tmp"):  # left by a crash in the middle of an earlier save
        shutil.rmtree(stale, ignore_errors=True) if stale.is_dir() else stale.unlink(missing_ok=True)
    return root / name


def checkpoint_dirs(root: Path) -> list[Path]:
    """Complete checkpoint directories, newest first: the one ``root/latest`` points at, then the others."""
    if not root.is_dir():
        return []
    found = sorted((p for p in root.iterdir() if p.is_dir() and not p.name.endswith(".tmp")), reverse=True)
    try:
        target = root / (root / "latest").read_text().strip()
    except (OSError, UnicodeDecodeError):  # no pointer yet, or a damaged one: the newest directory stands in
        return found
    return [target, *(p for p in found if p != target)] if target in found else found


def latest_checkpoint(root: Path) -> Path | None:
    """The newest checkpoint directory (the one ``root/latest`` points at), or None before the first one."""
    found = checkpoint_dirs(root)
    return found[0] if found else None


def read_state(path: Path, map_location: str = "cpu") -> dict[str, Any]:
    """The agent state, counters and RNG states of checkpoint directory ``path``; a RunError if unreadable."""
    file = path / "state.pt"
    try:
        state = torch.load(file, weights_only=False, map_location=map_location)  # resumable on another device
    except FileNotFoundError:
        raise RunError(f"{file}: missing") from None
    except Exception as exc:  # torch raises many types for a truncated or corrupt file
        raise RunError(f"{file}: unreadable checkpoint ({type(exc).__name__}: {_first_line(exc)})") from None
    if not isinstance(state, dict) or not {"agent", "counters", "rng"} <= state.keys():
        raise RunError(f"{file}: not an embody checkpoint (expected agent, counters and rng)")
    return state


def _first_line(exc: BaseException) -> str:
    return (str(exc).strip().splitlines() or [""])[0][:200]


def _fall_back(error: str, older: list[Path]) -> None:
    """Say, in one line, that a damaged checkpoint is skipped for the next older one."""
    then = f"; falling back to {older[0].name}" if older else ""
    print(f"warning: {error}{then}", file=sys.stderr)


def newest_state(root: Path, map_location: str = "cpu") -> tuple[Path, dict[str, Any]]:
    """The newest readable checkpoint's directory and state; damaged newer ones are skipped with a warning."""
    found = checkpoint_dirs(root)
    errors = []
    for i, path in enumerate(found):
        try:
            return path, read_state(path, map_location)
        except RunError as exc:
            errors.append(str(exc))
            _fall_back(str(exc), found[i + 1 :])
    raise RunError(f"{root}: no readable checkpoint" + (f" ({'; '.join(errors)})" if errors else ""))


def load_checkpoint(root: Path, agent: Any, replay: Any) -> dict[str, Any]:
    """Restore the newest readable checkpoint into ``agent`` and ``replay``; return its counters.

    A checkpoint whose state or replay cannot be read (truncated, corrupt) is skipped, with a warning naming the
    file, for the next older one (``train.keep_checkpoints`` keeps two by default)."""
    found = checkpoint_dirs(root)
    errors = []
    for i, path in enumerate(found):
        try:
            state = read_state(path)
            agent.load_state_dict(state["agent"])
            try:
                replay.loads(path / "replay")
            except Exception as exc:  # a damaged replay is as unusable as a damaged state
                raise RunError(
                    f"{path / 'replay'}: unreadable replay buffer ({type(exc).__name__}: {_first_line(exc)})"
                ) from None
        except RunError as exc:
            errors.append(str(exc))
            _fall_back(str(exc), found[i + 1 :])
            continue
        _set_rng_state(state["rng"])
        return dict(state["counters"])
    raise RunError(f"{root}: no readable checkpoint" + (f" ({'; '.join(errors)})" if errors else ""))


def saved_replay_capacity(root: Path) -> int | None:
    """The replay capacity of the newest checkpoint whose replay.json reads, or None without one."""
    for path in checkpoint_dirs(root):
        try:
            return int(json.loads((path / "replay" / "replay.json").read_text())["capacity"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return None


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
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True, text=True, timeout=5
        )
        return out.stdout.strip() or None if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def write_meta(path: Path, *, resume: bool = False, **extra: Any) -> None:
    """meta.json: package versions, git commit, start time, and ``extra``. A resume keeps the first start's
    record and appends its own to ``resumes``: it may run another commit on another machine, where ``auto``
    resolves differently."""
    import tensordict
    import torchrl

    meta = {
        "embody_version": __version__,
        "git_commit": git_commit(),
        "torch": torch.__version__,
        "torchrl": torchrl.__version__,
        "tensordict": tensordict.__version__,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **extra,
    }
    if resume:
        try:
            first = json.loads(path.read_text())
        except (OSError, ValueError):
            first = None  # a lost or damaged record is no reason to refuse the resume: this one starts anew
        if isinstance(first, dict):
            meta = {**first, "resumes": [*first.get("resumes", []), meta]}
    _write_atomic(path, json.dumps(meta, indent=2))


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all: a kill mid-write leaves the old file."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
