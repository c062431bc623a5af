"""Hostile input: bad recipes and damaged run directories give one clear line, never a traceback.

Damaged checkpoints, a metrics.csv cut mid-line, npz files of the wrong shape; `embody run` and `embody eval`
fall back to the previous good checkpoint; fractional slopes go from `embody eval` into the report; and every
command (compose, eval, analyze, run) refuses a bad input with exit code 2 and no traceback.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import PRESETS
from synthetic_runs import make_run

from embody.cli import main
from embody.errors import RunError
from embody.sweep.benchmark import set_flags
from embody.training.checkpoint import checkpoint_dirs, load_checkpoint, save_checkpoint
from embody.training.replay import Replay

# A real run, as small as it gets: state observations, 25-step episodes, checkpoints at steps 75 and 100.
TINY_RUN = [
    "--size",
    "tiny",
    "--steps",
    "100",
    "--no-progress",
    *set_flags(
        "observation={type: state}",
        "control.episode_steps=25",
        "train.prefill_episodes=2",
        "train.train_ratio=4",
        "train.checkpoint_every=60",
        "train.eval_every=0",
        "train.log_every=50",
        "agent.batch_size=4",
        "agent.batch_length=10",
        "train.torch_threads=1",
        "train.replay_capacity=1000",
        "agent.compile=false",
    ),
]


def _no_traceback(err: str) -> None:
    assert "Traceback" not in err, err


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("runs")
    assert main(["run", str(PRESETS / "passive_walk.yaml"), "--out", str(out), *TINY_RUN]) == 0
    return out


def _copy(trained: Path, tmp_path: Path) -> Path:
    shutil.copytree(trained, tmp_path / "runs")
    return tmp_path / "runs" / "passive_walk" / "seed0"


def _damage_newest(run: Path) -> tuple[Path, Path]:
    """Truncate the newest checkpoint's state.pt to half; return it and the older checkpoint."""
    newest, older = checkpoint_dirs(run / "checkpoints")[:2]
    state = newest / "state.pt"
    state.write_bytes(state.read_bytes()[: state.stat().st_size // 2])
    return state, older


def test_two_checkpoints_are_kept_by_default(trained: Path) -> None:
    dirs = checkpoint_dirs(trained / "passive_walk" / "seed0" / "checkpoints")
    steps = [torch.load(d / "state.pt", weights_only=False)["counters"]["env_step"] for d in dirs]
    assert steps == [100, 75]


def test_run_resumes_from_the_previous_checkpoint_when_the_latest_is_truncated(
    trained: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = _copy(trained, tmp_path)
    (run / "DONE").unlink()  # as if the process died after its last checkpoint
    state, older = _damage_newest(run)
    before = (run / "metrics.csv").read_text().splitlines()
    code = main(["run", str(PRESETS / "passive_walk.yaml"), "--out", str(tmp_path / "runs"), *TINY_RUN])
    err = capsys.readouterr().err
    assert code == 0, err
    _no_traceback(err)
    assert f"warning: {state}: unreadable checkpoint" in err and f"falling back to {older.name}" in err
    after = (run / "metrics.csv").read_text().splitlines()
    # Episodes 0-2 came before the step-75 checkpoint and are kept; episode 3 was run again, not duplicated.
    assert after[:4] == before[:4] and [r.split(",")[1] for r in after[1:]] == ["0", "1", "2", "3"]
    assert (run / "DONE").is_file()


def test_eval_falls_back_and_fractional_slopes_reach_the_report(
    trained: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = _copy(trained, tmp_path)
    state, older = _damage_newest(run)
    assert main(["eval", str(run), "--slopes", "-2.5", "1.5"]) == 0
    err = capsys.readouterr().err
    assert f"warning: {state}: unreadable checkpoint" in err and older.name in err
    assert (run / "eval" / "slope-2.5" / "ep000.npz").is_file() and (run / "eval" / "slope+1.5" / "ep000.npz").is_file()
    report = tmp_path / "report"
    assert main(["analyze", str(run), "-o", str(report)]) == 0
    text = (report / "report.md").read_text()
    assert "| -2.5 |" in text and "| +1.5 |" in text, text


def test_eval_with_every_checkpoint_damaged_is_one_error_naming_the_files(
    trained: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = _copy(trained, tmp_path)
    for d in checkpoint_dirs(run / "checkpoints"):
        (d / "state.pt").write_bytes(b"not a checkpoint")
    assert main(["eval", str(run), "--slopes", "0"]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    errors = [ln for ln in err.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 1 and "no readable checkpoint" in errors[0]
    assert all(str(d / "state.pt") in errors[0] for d in checkpoint_dirs(run / "checkpoints"))


class _Agent(torch.nn.Module):
    """The smallest thing with an agent's state_dict: one linear layer."""

    def __init__(self) -> None:
        super().__init__()
        self.net = torch.nn.Linear(3, 2)


def _two_checkpoints(root: Path) -> tuple[Path, Path, _Agent]:
    replay = Replay(100, "observation", 2, slice_len=2)
    replay.add(torch.zeros(5, 3), torch.zeros(5), torch.zeros(5), torch.zeros(5), torch.zeros(5))
    agent = _Agent()
    with torch.no_grad():
        agent.net.weight.fill_(1.0)
    old = save_checkpoint(root, agent, replay, {"env_step": 10, "episode": 1}, keep=2)
    with torch.no_grad():
        agent.net.weight.fill_(2.0)
    new = save_checkpoint(root, agent, replay, {"env_step": 20, "episode": 2}, keep=2)
    return old, new, agent


@pytest.mark.parametrize(
    "damage",
    [
        lambda p: (p / "state.pt").write_bytes((p / "state.pt").read_bytes()[:100]),
        lambda p: (p / "state.pt").write_bytes(b"\x00" * 64),
        lambda p: (p / "state.pt").unlink(),
        lambda p: torch.save([1, 2, 3], p / "state.pt"),
        lambda p: (p / "replay" / "replay.json").write_text("{"),
    ],
    ids=["truncated", "garbage", "missing", "not-an-embody-checkpoint", "replay-json"],
)
def test_load_checkpoint_falls_back(tmp_path: Path, capsys: pytest.CaptureFixture[str], damage) -> None:
    old, new, _ = _two_checkpoints(tmp_path)
    damage(new)
    agent = _Agent()
    replay = Replay(100, "observation", 2, slice_len=2)
    counters = load_checkpoint(tmp_path, agent, replay)
    assert counters == {"env_step": 10, "episode": 1}
    assert torch.all(agent.net.weight == 1.0) and len(replay) == 5
    warning = capsys.readouterr().err.strip()
    assert warning.count("\n") == 0 and str(new) in warning and f"falling back to {old.name}" in warning


def test_load_checkpoint_with_nothing_readable_is_a_run_error(tmp_path: Path) -> None:
    old, new, _ = _two_checkpoints(tmp_path)
    for d in (old, new):
        (d / "state.pt").write_bytes(b"")
    with pytest.raises(RunError, match="no readable checkpoint"):
        load_checkpoint(tmp_path, _Agent(), Replay(100, "observation", 2, slice_len=2))


def test_a_damaged_latest_pointer_falls_back_to_the_newest_directory(tmp_path: Path) -> None:
    _, new, _ = _two_checkpoints(tmp_path)
    (tmp_path / "latest").write_text("step-that-does-not-exist")
    assert checkpoint_dirs(tmp_path)[0] == new


def test_save_prunes_to_keep_and_clears_crash_leftovers_and_the_pointer_wins(tmp_path: Path) -> None:
    root = tmp_path / "not" / "yet" / "there"  # save_checkpoint creates the parents
    old, new, agent = _two_checkpoints(root)
    # The pointer names the checkpoint to resume, even when a newer directory exists (a crash before its update).
    (root / "latest").write_text(old.name)
    assert checkpoint_dirs(root) == [old, new]
    # Leftovers of a crash in the middle of a save: a directory and a file, both named *.tmp.
    (root / "step9999999999-0.tmp").mkdir()
    (root / "step9999999999-0.tmp" / "state.pt").write_bytes(b"")
    (root / "junk.tmp").write_text("x")
    assert checkpoint_dirs(root) == [old, new]  # a *.tmp directory is never a checkpoint
    replay = Replay(100, "observation", 2, slice_len=2)
    replay.add(torch.zeros(5, 3), torch.zeros(5), torch.zeros(5), torch.zeros(5), torch.zeros(5))
    third = save_checkpoint(root, agent, replay, {"env_step": 30, "episode": 3})  # keep defaults to 1
    assert sorted(p.name for p in root.iterdir()) == sorted([third.name, "latest"])
    assert (root / "latest").read_text() == third.name
    assert checkpoint_dirs(root) == [third]


@pytest.fixture
def synthetic(tmp_path: Path) -> Path:
    return make_run(tmp_path / "runs", "passive", 1.5, 0, period=1.0, energy_w=50.0, n_episodes=4, media=False)


def test_metrics_cut_mid_line_is_left_out_with_a_warning(
    synthetic: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    metrics = synthetic / "metrics.csv"
    text = metrics.read_text()
    metrics.write_text(text[: len(text) - 12])  # the last row loses its tail and its newline
    assert main(["analyze", str(synthetic), "-o", str(tmp_path / "report")]) == 0
    warnings = [ln for ln in capsys.readouterr().err.splitlines() if str(metrics) in ln]
    assert len(warnings) == 1 and "line 5 is cut off mid-line" in warnings[0]


def _edit_line(path: Path, index: int, edit) -> None:
    lines = path.read_text().splitlines()
    lines[index] = ",".join(edit(lines[index].split(",")))
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (lambda m: _edit_line(m, 2, lambda cells: [*cells, "oops"]), "line 3 has 10 fields, the header 9"),
        (
            lambda m: _edit_line(m, 2, lambda cells: [cells[0], "x", *cells[2:]]),
            "line 3, column episode: not a number",
        ),
    ],
    ids=["extra-field", "not-a-number"],
)
def test_metrics_with_a_bad_row_is_one_error_naming_it(
    synthetic: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], damage, expected: str
) -> None:
    damage(synthetic / "metrics.csv")
    assert main(["analyze", str(synthetic), "-o", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert err.count("\n") == 1 and f"{synthetic / 'metrics.csv'}: {expected}" in err, err


@pytest.mark.parametrize(
    ("damage", "expected"),
    [
        (
            lambda p: np.savez(p, **{**dict(np.load(p)), "root": np.zeros((10, 2))}),
            "'root' has shape (10, 2)",
        ),
        (lambda p: np.savez(p, **{**dict(np.load(p)), "reward": np.zeros(7)}), "'reward' has 7 steps"),
        (
            lambda p: np.savez(p, **{**dict(np.load(p)), "contacts": np.zeros(5)}),
            "'contacts' has shape (5,), expected (T, 2)",
        ),
        (lambda p: p.write_bytes(p.read_bytes()[:200]), "unreadable npz"),
    ],
    ids=["root-columns", "steps-differ", "contacts-1d", "truncated"],
)
def test_an_npz_of_the_wrong_shape_is_one_error_naming_it(
    synthetic: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], damage, expected: str
) -> None:
    path = synthetic / "eval" / "slope+0" / "ep000.npz"
    damage(path)
    assert main(["analyze", str(synthetic), "-o", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err
    _no_traceback(err)
    assert err.count("\n") == 1 and f"{path}: {expected}" in err, err


def test_every_command_refuses_bad_input_without_a_traceback(tmp_path: Path) -> None:
    """The console entry point of compose, run, eval and analyze, each on a bad input: exit 2, one line."""
    bad_mount = tmp_path / "mount.yaml"
    bad_mount.write_text(f"extends: {PRESETS / 'torque_walk.yaml'}\nactuators: {{hip: {{mount: elbow}}}}\n")
    evil = tmp_path / "evil.yaml"
    evil.write_text(f"extends: {PRESETS / 'passive_walk.yaml'}\nname: '../../evil'\n")
    out = tmp_path / "deep" / "runs"
    cases = [
        (["compose", str(bad_mount), "-o", str(tmp_path / "m.xml")], f"{bad_mount}: actuators.hip.mount"),
        (["run", str(evil), "--out", str(out), "--steps", "10"], f"{evil}: name: '../../evil' is not a safe"),
        (["eval", str(tmp_path), "--slopes", "-2.5"], "is not a run directory"),
        (["analyze", str(tmp_path / "nowhere"), "-o", str(tmp_path / "r")], "no such directory"),
    ]
    for argv, expected in cases:
        result = subprocess.run([sys.executable, "-m", "embody", *argv], capture_output=True, text=True, timeout=300)
        assert result.returncode == 2, (argv, result.stderr[-2000:])
        _no_traceback(result.stderr)
        assert result.stderr.count("\n") == 1 and expected in result.stderr, (argv, result.stderr)
    assert not (tmp_path / "m.xml").exists() and not out.exists() and not (tmp_path / "evil").exists()
