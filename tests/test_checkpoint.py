"""The checkpoint module on its own: directory layout, the ``latest`` pointer, pruning, crash leftovers, the
fall-back over damaged checkpoints, RNG states, the replay capacity, CSV rewriting and meta.json.

Fast (no training run): a one-layer module stands in for the agent, with a real ``Replay``.
"""

from __future__ import annotations

import json
import random
import subprocess
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pytest
import tensordict
import torch
import torchrl

import embody
from embody.errors import RunError
from embody.training import checkpoint as ck
from embody.training.replay import Replay


class _Agent(torch.nn.Module):
    def __init__(self, value: float = 0.0) -> None:
        super().__init__()
        self.net = torch.nn.Linear(3, 2)
        with torch.no_grad():
            self.net.weight.fill_(value)


def _replay(rows: int = 5, capacity: int = 100) -> Replay:
    replay = Replay(capacity, "observation", 2, slice_len=2)
    if rows:
        obs = torch.arange(rows * 3, dtype=torch.float32).reshape(rows, 3)
        replay.add(obs, torch.zeros(rows), torch.ones(rows), torch.zeros(rows), torch.zeros(rows))
    return replay


def _save(root: Path, step: int, value: float, keep: int = 5, rows: int = 5, capacity: int = 100) -> Path:
    return ck.save_checkpoint(root, _Agent(value), _replay(rows, capacity), {"env_step": step, "v": value}, keep)


def _dirs(root: Path) -> list[str]:
    return sorted(p.name for p in root.iterdir())


# ---------------------------------------------------------------- save: layout, pointer, pruning, leftovers


def test_save_writes_a_named_directory_and_points_latest_at_it(tmp_path: Path) -> None:
    root = tmp_path / "a" / "b"  # parents are created
    path = _save(root, 42, 1.0)
    assert path.parent == root and path.is_dir()
    assert path.name.startswith("step0000000042-")  # zero-padded, so names sort by step
    assert (root / "latest").read_text() == path.name
    assert _dirs(root) == sorted([path.name, "latest"])  # no pointer.tmp or *.tmp left
    state = torch.load(path / "state.pt", weights_only=False)
    assert state["counters"] == {"env_step": 42, "v": 1.0}
    assert torch.all(state["agent"]["net.weight"] == 1.0)
    assert json.loads((path / "replay" / "replay.json").read_text()) == {"count": 5, "capacity": 100}
    again = _save(root, 43, 2.0)  # a second save into the existing root
    assert ck.checkpoint_dirs(root) == [again, path]


@pytest.mark.parametrize("keep", [1, 2, 3])
def test_save_keeps_the_keep_newest(tmp_path: Path, keep: int) -> None:
    saved = [_save(tmp_path, step, float(step), keep=keep) for step in (9, 10, 11, 100)]
    assert ck.checkpoint_dirs(tmp_path) == saved[::-1][:keep]


def test_keep_defaults_to_one(tmp_path: Path) -> None:
    _save(tmp_path, 1, 1.0)
    last = ck.save_checkpoint(tmp_path, _Agent(), _replay(), {"env_step": 2})
    assert ck.checkpoint_dirs(tmp_path) == [last]


def test_the_new_checkpoint_survives_pruning_when_a_later_named_one_exists(tmp_path: Path) -> None:
    # A resume from an older checkpoint saves a step below that of a directory left by the crashed run.
    later = _save(tmp_path, 50, 5.0)
    new = _save(tmp_path, 30, 3.0, keep=1)
    assert (tmp_path / "latest").read_text() == new.name
    assert ck.checkpoint_dirs(tmp_path) == [new, later] and ck.latest_checkpoint(tmp_path) == new


def test_save_clears_tmp_leftovers_of_a_crash(tmp_path: Path) -> None:
    (tmp_path / "step0000000001-1.tmp").mkdir()
    (tmp_path / "step0000000001-1.tmp" / "state.pt").write_bytes(b"half")
    (tmp_path / "latest.tmp").write_text("step0000000001-1")
    (tmp_path / "other.tmp").write_text("x")
    path = _save(tmp_path, 2, 1.0)
    assert _dirs(tmp_path) == sorted([path.name, "latest"])


# ---------------------------------------------------------------- which checkpoints, in which order


def test_checkpoint_dirs_without_a_root_or_a_checkpoint(tmp_path: Path) -> None:
    assert ck.checkpoint_dirs(tmp_path / "missing") == []
    assert ck.latest_checkpoint(tmp_path / "missing") is None
    (tmp_path / "file").write_text("x")
    assert ck.checkpoint_dirs(tmp_path / "file") == []
    assert ck.latest_checkpoint(tmp_path) is None


def test_checkpoint_dirs_put_the_pointer_first_then_newest_first(tmp_path: Path) -> None:
    a, b, c = (_save(tmp_path, s, float(s)) for s in (1, 2, 3))
    (tmp_path / "stepzzz.tmp").mkdir()  # an unfinished save is never a checkpoint
    assert ck.checkpoint_dirs(tmp_path) == [c, b, a]
    (tmp_path / "latest").write_text(a.name + "\n")  # a trailing newline is not part of the name
    assert ck.checkpoint_dirs(tmp_path) == [a, c, b]
    assert ck.latest_checkpoint(tmp_path) == a
    (tmp_path / "latest").write_text("step-gone")
    assert ck.checkpoint_dirs(tmp_path) == [c, b, a]
    (tmp_path / "latest").write_bytes(b"\xff\xfe\x00")  # not UTF-8
    assert ck.checkpoint_dirs(tmp_path) == [c, b, a]
    (tmp_path / "latest").unlink()
    assert ck.checkpoint_dirs(tmp_path) == [c, b, a]


# ---------------------------------------------------------------- reading, and falling back


def test_read_state_returns_the_saved_state(tmp_path: Path) -> None:
    path = _save(tmp_path, 7, 4.0)
    state = ck.read_state(path)
    assert set(state) == {"agent", "counters", "rng"} and state["counters"] == {"env_step": 7, "v": 4.0}


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda f: f.unlink(), r"state\.pt: missing$"),
        (lambda f: f.write_bytes(b"\x00" * 64), r"state\.pt: unreadable checkpoint \(\w+Error: .+\)$"),
        (lambda f: torch.save([1, 2], f), r"state\.pt: not an embody checkpoint \(expected agent, counters"),
        (lambda f: torch.save({"agent": {}, "counters": {}}, f), r"not an embody checkpoint"),
    ],
    ids=["missing", "garbage", "a-list", "no-rng"],
)
def test_read_state_names_the_file_and_the_fault(tmp_path: Path, damage, message: str) -> None:
    path = _save(tmp_path, 1, 1.0)
    damage(path / "state.pt")
    with pytest.raises(RunError, match=message) as info:
        ck.read_state(path)
    assert str(info.value).startswith(str(path / "state.pt") + ": ")


def test_first_line_of_an_error() -> None:
    assert ck._first_line(ValueError("  one\ntwo\n")) == "one"
    assert ck._first_line(ValueError("")) == ""
    assert ck._first_line(ValueError("x" * 300)) == "x" * 200


def _three_damaged_two(root: Path) -> tuple[Path, Path, Path]:
    old, mid, new = (_save(root, s, float(s), capacity=100 * s) for s in (1, 2, 3))
    (new / "state.pt").write_bytes(b"")
    (mid / "state.pt").write_bytes(b"\x00" * 8)
    return old, mid, new


def test_newest_state_skips_damaged_ones_naming_each_and_the_next(tmp_path: Path, capsys) -> None:
    old, mid, new = _three_damaged_two(tmp_path)
    path, state = ck.newest_state(tmp_path)
    assert path == old and state["counters"] == {"env_step": 1, "v": 1.0}
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 2
    assert lines[0].startswith(f"warning: {new / 'state.pt'}: unreadable checkpoint (")
    assert lines[0].endswith(f"; falling back to {mid.name}")
    assert lines[1].startswith(f"warning: {mid / 'state.pt'}: unreadable checkpoint (")
    assert lines[1].endswith(f"; falling back to {old.name}")


def test_newest_state_with_nothing_readable(tmp_path: Path, capsys) -> None:
    with pytest.raises(RunError) as info:
        ck.newest_state(tmp_path)
    assert str(info.value) == f"{tmp_path}: no readable checkpoint"
    old, mid, new = _three_damaged_two(tmp_path)
    (old / "state.pt").unlink()
    capsys.readouterr()
    with pytest.raises(RunError) as info:
        ck.newest_state(tmp_path)
    msg = str(info.value)
    assert msg.startswith(f"{tmp_path}: no readable checkpoint ({new / 'state.pt'}: unreadable")
    assert f"; {mid / 'state.pt'}: unreadable" in msg and msg.endswith(f"; {old / 'state.pt'}: missing)")
    last = capsys.readouterr().err.splitlines()[-1]
    assert last == f"warning: {old / 'state.pt'}: missing"  # nothing older to fall back to


def test_load_checkpoint_restores_agent_replay_counters_and_rng(tmp_path: Path) -> None:
    random.seed(1)
    np.random.seed(1)
    torch.manual_seed(1)
    ck.save_checkpoint(tmp_path, _Agent(3.0), _replay(7), {"env_step": 70, "episode": 2})
    expected = (random.random(), float(np.random.rand()), float(torch.rand(1)))
    random.seed(2)
    np.random.seed(2)
    torch.manual_seed(2)
    agent, replay = _Agent(0.0), _replay(0)
    counters = ck.load_checkpoint(tmp_path, agent, replay)
    assert counters == {"env_step": 70, "episode": 2} and type(counters) is dict
    assert (random.random(), float(np.random.rand()), float(torch.rand(1))) == expected
    assert torch.all(agent.net.weight == 3.0) and len(replay) == 7 and replay.count == 7


def test_load_checkpoint_falls_back_past_a_damaged_replay(tmp_path: Path, capsys) -> None:
    old = _save(tmp_path, 1, 1.0, rows=3)
    new = _save(tmp_path, 2, 2.0, rows=6)
    (new / "replay" / "replay.json").write_text("{")
    agent, replay = _Agent(), _replay(0)
    assert ck.load_checkpoint(tmp_path, agent, replay) == {"env_step": 1, "v": 1.0}
    assert torch.all(agent.net.weight == 1.0) and len(replay) == 3
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"warning: {new / 'replay'}: unreadable replay buffer (JSONDecodeError: ")
    assert err.endswith(f"; falling back to {old.name}") and "\n" not in err


def test_load_checkpoint_with_nothing_readable_names_every_file(tmp_path: Path, capsys) -> None:
    with pytest.raises(RunError) as info:
        ck.load_checkpoint(tmp_path, _Agent(), _replay(0))
    assert str(info.value) == f"{tmp_path}: no readable checkpoint"
    old, mid, new = _three_damaged_two(tmp_path)
    (old / "replay" / "replay.json").unlink()
    with pytest.raises(RunError) as info:
        ck.load_checkpoint(tmp_path, _Agent(), _replay(0))
    msg = str(info.value)
    assert msg.startswith(f"{tmp_path}: no readable checkpoint ({new / 'state.pt'}: unreadable")
    assert f"; {mid / 'state.pt'}: unreadable" in msg
    assert msg.endswith(
        f"; {old / 'replay'}: unreadable replay buffer (FileNotFoundError: "
        f"[Errno 2] No such file or directory: '{old / 'replay' / 'replay.json'}'))"
    )
    lines = capsys.readouterr().err.splitlines()
    assert [ln.rsplit("falling back to ", 1)[-1] for ln in lines[:2]] == [mid.name, old.name]


# ---------------------------------------------------------------- the replay's capacity


def test_saved_replay_capacity_is_the_newest_readable_one(tmp_path: Path) -> None:
    assert ck.saved_replay_capacity(tmp_path) is None
    old, mid, new = (_save(tmp_path, s, 0.0, capacity=100 * s) for s in (1, 2, 3))
    assert ck.saved_replay_capacity(tmp_path) == 300
    for bad in ("{", "[1]", '{"count": 1}', '{"capacity": "many"}'):  # JSON, type, key, value faults
        (new / "replay" / "replay.json").write_text(bad)
        assert ck.saved_replay_capacity(tmp_path) == 200
    (mid / "replay" / "replay.json").unlink()
    assert ck.saved_replay_capacity(tmp_path) == 100
    (old / "replay" / "replay.json").unlink()
    assert ck.saved_replay_capacity(tmp_path) is None


# ---------------------------------------------------------------- CSV rows


def test_read_rows_reads_and_rewrites_only_the_kept_rows(tmp_path: Path) -> None:
    path = tmp_path / "metrics.csv"
    assert ck.read_rows(path) == []
    assert not path.exists()
    path.write_text("episode,reward\n0,1.5\n1,2.5\n2,3.5\n")
    assert ck.read_rows(path) == [
        {"episode": "0", "reward": "1.5"},
        {"episode": "1", "reward": "2.5"},
        {"episode": "2", "reward": "3.5"},
    ]
    assert path.read_text() == "episode,reward\n0,1.5\n1,2.5\n2,3.5\n"  # reading alone leaves the file
    kept = ck.read_rows(path, keep=lambda r: int(r["episode"]) < 2)
    assert kept == [{"episode": "0", "reward": "1.5"}, {"episode": "1", "reward": "2.5"}]
    assert path.read_bytes() == b"episode,reward\r\n0,1.5\r\n1,2.5\r\n"  # the csv module's line ends
    assert ck.read_rows(path) == kept and sorted(p.name for p in tmp_path.iterdir()) == ["metrics.csv"]


def test_read_rows_keeps_a_quoted_line_break_inside_a_field(tmp_path: Path) -> None:
    path = tmp_path / "notes.csv"
    path.write_bytes(b'id,note\r\n1,"two\r\nlines"\r\n2,x\r\n')
    assert ck.read_rows(path) == [{"id": "1", "note": "two\r\nlines"}, {"id": "2", "note": "x"}]
    assert ck.read_rows(path, keep=lambda r: r["id"] == "1") == [{"id": "1", "note": "two\r\nlines"}]
    assert path.read_bytes() == b'id,note\r\n1,"two\r\nlines"\r\n'


def test_read_rows_rewrites_an_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "eval.csv"
    path.write_text("")
    assert ck.read_rows(path, keep=lambda r: True) == []
    assert ck.read_rows(path) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["eval.csv"]


# ---------------------------------------------------------------- git commit and meta.json


def _git(cwd: Path, *args: str) -> str:
    cmd = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false", *args]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=True).stdout.strip()


def test_git_commit_is_the_source_trees_head_or_none(tmp_path: Path, monkeypatch) -> None:
    repo = tmp_path / "repo"
    (repo / "pkg").mkdir(parents=True)
    _git(repo, "init", "-q")
    _git(repo, "commit", "-q", "--allow-empty", "-m", "x")
    head = _git(repo, "rev-parse", "HEAD")
    monkeypatch.setattr(ck, "__file__", str(repo / "pkg" / "checkpoint.py"))
    assert ck.git_commit() == head and len(head) == 40
    (tmp_path / "plain").mkdir()
    monkeypatch.setattr(ck, "__file__", str(tmp_path / "plain" / "checkpoint.py"))
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))  # do not find a repository above tmp_path
    assert ck.git_commit() is None


def test_write_meta_records_versions_commit_start_time_and_extra(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(ck, "git_commit", lambda: "abc123")
    before = datetime.now(UTC).replace(microsecond=0)
    ck.write_meta(tmp_path / "meta.json", device="cpu", seed=3)
    meta = json.loads((tmp_path / "meta.json").read_text())
    started = datetime.fromisoformat(meta.pop("started"))
    assert before <= started <= datetime.now(UTC)
    assert meta == {
        "embody_version": embody.__version__,
        "git_commit": "abc123",
        "torch": torch.__version__,
        "torchrl": torchrl.__version__,
        "tensordict": tensordict.__version__,
        "device": "cpu",
        "seed": 3,
    }


def test_a_resume_appends_its_record_and_keeps_the_first(tmp_path: Path, monkeypatch) -> None:
    path = tmp_path / "meta.json"
    ck.write_meta(path, resume=True, device="cpu")  # nothing to keep: a resume without a record starts one
    assert json.loads(path.read_text())["device"] == "cpu" and "resumes" not in json.loads(path.read_text())
    monkeypatch.setattr(ck, "git_commit", lambda: "def456")
    ck.write_meta(path, resume=True, device="cuda", agent={"precision": "bf16"})
    ck.write_meta(path, resume=True, device="cpu", agent={"precision": "fp32"})
    meta = json.loads(path.read_text())
    assert meta["device"] == "cpu" and meta["git_commit"] != "def456"  # the first start's record stays
    assert [(r["device"], r["agent"], r["git_commit"]) for r in meta["resumes"]] == [
        ("cuda", {"precision": "bf16"}, "def456"),
        ("cpu", {"precision": "fp32"}, "def456"),
    ]
    ck.write_meta(path, device="cpu")  # a fresh start replaces the history
    assert "resumes" not in json.loads(path.read_text())
    path.write_text("{not json")
    ck.write_meta(path, resume=True, device="cpu")
    assert json.loads(path.read_text())["device"] == "cpu"
