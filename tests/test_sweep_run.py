"""Sweeps that run: the local, Ray and SLURM (submitit) executors on tiny real jobs, kill and resume, the run lock.

Every job is a real `embody run` subprocess of a state-observation passive walker at the tiny size, 100 to 600
env steps of 50-step episodes, one thread each.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import PRESETS, ROOT

from embody import runlock
from embody.cli import main
from embody.rundir import RunDir
from embody.sweep.local import GpuPool, visible_gpus

TINY = [
    "observation={type: state}",
    "control.episode_steps=50",
    "train.prefill_episodes=1",
    "train.train_ratio=4",
    "train.checkpoint_every=50",
    "train.eval_every=0",
    "train.log_every=50",
    "agent.batch_size=4",
    "agent.batch_length=10",
    "train.torch_threads=1",
    "train.replay_capacity=2000",
    "agent.compile=false",
]
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}


@pytest.fixture(autouse=True)
def _importable(monkeypatch: pytest.MonkeyPatch) -> None:
    """Jobs are subprocesses (and Ray or submitit workers): they import this checkout's embody."""
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    monkeypatch.setenv("OMP_NUM_THREADS", "1")


def _sweep_file(tmp_path: Path, seeds: list[int], grid: dict | None = None, slurm: dict | None = None) -> Path:
    data = {"recipes": [str(PRESETS / "passive_walk.yaml")], "seeds": seeds, "set": TINY, "grid": grid or {}}
    if slurm:
        data["slurm"] = slurm
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _attempts(run: Path) -> list[dict]:
    return [json.loads(line) for line in RunDir(run).attempts.read_text().splitlines()]


def _rows(run: Path) -> list[dict[str, str]]:
    with RunDir(run).metrics.open() as f:
        return list(csv.DictReader(f))


def _most_at_once(intervals: list[tuple[float, float]]) -> int:
    events = sorted([(s, 1) for s, _ in intervals] + [(e, -1) for _, e in intervals], key=lambda x: (x[0], x[1]))
    running = most = 0
    for _, change in events:
        running += change
        most = max(most, running)
    return most


def test_local_runs_two_at_once_finishes_all_and_a_rerun_starts_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep, out = _sweep_file(tmp_path, [0, 1, 2, 3]), tmp_path / "runs"
    argv = ["sweep", str(sweep), "--out", str(out), "--size", "tiny", "--steps", "50", "--jobs", "2"]
    assert main([*argv, "--executor", "local"]) == 0
    runs = [out / "passive_walk" / f"seed{k}" for k in range(4)]
    assert all(RunDir(r).is_finished() for r in runs)
    assert all(int(_rows(r)[-1]["env_step"]) == 50 for r in runs)
    attempts = [a for r in runs for a in _attempts(r)]
    assert len(attempts) == 4 and all(a["rc"] == 0 and a["launcher"] == os.getpid() for a in attempts)
    assert _most_at_once([(a["start"], a["end"]) for a in attempts]) == 2  # two at a time, never three
    assert not any(RunDir(r).lock.exists() for r in runs)  # every embody run released its lock
    capsys.readouterr()

    assert main(argv) == 0  # the rerun
    printed = capsys.readouterr().out
    assert printed.count("finished, skipped") == 4 and "to run" not in printed
    assert sum(len(_attempts(r)) for r in runs) == 4

    assert main([*argv, "--status"]) == 0
    table = capsys.readouterr().out
    for k, run in enumerate(runs):
        line = next(row for row in table.splitlines() if row.startswith(f"passive_walk/seed{k} "))
        assert line.split()[1:5] == ["finished", "50", "/", "50"]
        assert f"{float(_rows(run)[-1]['return']):.2f}" in line and socket.gethostname() in line
        assert line.split()[-1].endswith(f"seed{k}/run.log")
    assert "4 finished, 0 running, 0 failed, 0 pending of 4 jobs" in table


def test_two_sweeps_over_the_same_run_train_it_once(tmp_path: Path) -> None:
    sweep, out = _sweep_file(tmp_path, [0]), tmp_path / "runs"
    argv = [
        sys.executable,
        "-m",
        "embody",
        "sweep",
        str(sweep),
        "--out",
        str(out),
        "--size",
        "tiny",
        "--steps",
        "50",
    ]
    sweeps = [
        subprocess.Popen(argv, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for _ in range(2)
    ]
    printed = [p.communicate(timeout=180)[0] for p in sweeps]
    assert [p.returncode for p in sweeps] == [0, 0], printed
    run = out / "passive_walk" / "seed0"
    codes = sorted(a["rc"] for a in _attempts(run))
    assert codes.count(0) == 1 and set(codes) <= {0, 2}, codes  # trained once; any other start exited 2
    assert [int(r["episode"]) for r in _rows(run)] == [0]
    other = ("left to another process", "finished by another process", "running as PID", "finished, skipped")
    assert sum(any(o in p for o in other) for p in printed) == 1, printed  # one sweep left the run to the other


def test_gpus_go_to_the_least_loaded(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "2,3")
    assert visible_gpus() == ["2", "3"]  # the sweep's own share of the GPUs is what it shares out
    monkeypatch.setenv("CUDA_VISIBLE_DEVICES", "")
    assert visible_gpus() == []
    pool = GpuPool(["0", "1"])
    with pool.take() as a, pool.take() as b:
        assert {a["CUDA_VISIBLE_DEVICES"], b["CUDA_VISIBLE_DEVICES"]} == {"0", "1"}
        with pool.take() as c:
            assert c["CUDA_VISIBLE_DEVICES"] in {"0", "1"}
    with pool.take() as a:
        with pool.take() as b:
            assert a != b
    with GpuPool([]).take() as none:
        assert none == {}


def test_ray_runs_two_jobs_as_tasks(tmp_path: Path) -> None:
    ray = pytest.importorskip("ray", reason="the ray extra is not installed: pip install -e '.[ray]'")
    sweep, out = _sweep_file(tmp_path, [0, 1]), tmp_path / "runs"
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        code = main(
            [
                "sweep",
                str(sweep),
                "--out",
                str(out),
                "--size",
                "tiny",
                "--steps",
                "50",
                "--executor",
                "ray",
                "--cpus-per-job",
                "1",
                "--retries",
                "0",
            ]
        )
    finally:
        ray.shutdown()
    assert code == 0
    for k in (0, 1):
        run = out / "passive_walk" / f"seed{k}"
        assert RunDir(run).is_finished() and int(_rows(run)[-1]["env_step"]) == 50
        (attempt,) = _attempts(run)
        assert attempt["rc"] == 0 and attempt["launcher"] != os.getpid()  # launched by a Ray worker process


def test_slurm_path_runs_through_submitits_local_executor(tmp_path: Path) -> None:
    pytest.importorskip("submitit", reason="the slurm extra is not installed: pip install -e '.[slurm]'")
    sweep, out = _sweep_file(tmp_path, [0, 1]), tmp_path / "runs"
    code = main(
        [
            "sweep",
            str(sweep),
            "--out",
            str(out),
            "--size",
            "tiny",
            "--steps",
            "50",
            "--executor",
            "slurm",
            "--slurm-cluster",
            "local",
            "--jobs",
            "2",
            "--time",
            "10",
        ]
    )
    assert code == 0
    launchers = set()
    for k in (0, 1):
        run = out / "passive_walk" / f"seed{k}"
        assert RunDir(run).is_finished() and int(_rows(run)[-1]["env_step"]) == 50
        (attempt,) = _attempts(run)
        assert attempt["rc"] == 0
        launchers.add(attempt["launcher"])
    assert os.getpid() not in launchers and len(launchers) == 2  # each job in its own submitit process
    assert list((out / ".submitit").glob("*_log.out"))


def test_slurm_batch_script_takes_flags_over_the_sweep_files_section(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("submitit", reason="the slurm extra is not installed: pip install -e '.[slurm]'")
    bin_dir, captured = tmp_path / "bin", tmp_path / "sbatch_script.sh"
    bin_dir.mkdir()
    (bin_dir / "sbatch").write_text(f'#!/bin/sh\ncp "$1" {captured}\necho "Submitted batch job 4242"\n')
    (bin_dir / "srun").write_text("#!/bin/sh\nexit 0\n")
    for tool in ("sbatch", "srun"):
        (bin_dir / tool).chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    slurm = {"partition": "gpu-long", "time": 30, "cpus_per_job": 3}
    sweep, out = _sweep_file(tmp_path, [0, 1, 2], slurm=slurm), tmp_path / "runs"
    code = main(
        [
            "sweep",
            str(sweep),
            "--out",
            str(out),
            "--executor",
            "slurm",
            "--jobs",
            "2",
            "--time",
            "720",
            "--gpus-per-job",
            "1",
        ]
    )
    assert code == 0
    script = captured.read_text()
    for line in ("--partition=gpu-long", "--time=720", "--gpus-per-node=1", "--cpus-per-task=3", "--array=0-2%2"):
        assert f"#SBATCH {line}\n" in script, line
    assert "job 4242" in capsys.readouterr().out
    assert not (out / "passive_walk" / "seed0").exists()  # nothing ran: the fake sbatch only kept the script
    assert main(["sweep", str(sweep), "--out", str(out), "--executor", "slurm", "--gpus-per-job", "0.5"]) == 2
    assert "SLURM gives whole GPUs" in capsys.readouterr().err


def _wait(condition, proc: subprocess.Popen, what: str, timeout: float = 600) -> None:
    t0 = time.time()
    while not condition():
        assert proc.poll() is None, f"exited {proc.returncode} before {what}"
        assert time.time() - t0 < timeout, f"no {what} after {timeout} s"
        time.sleep(0.05)


def _checkpoint_step(run: RunDir) -> int:
    return int((run.checkpoints / "latest").read_text().split("-")[0].removeprefix("step"))


def test_sigkill_retries_then_a_rerun_resumes_and_leaves_the_finished_job(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep, out = _sweep_file(tmp_path, [0], grid={"train.steps": [50, 300]}), tmp_path / "runs"
    argv = ["sweep", str(sweep), "--out", str(out), "--size", "tiny", "--jobs", "2", "--retries", "1"]
    short, long = (
        RunDir(out / "passive_walk_steps50" / "seed0"),
        RunDir(out / "passive_walk_steps300" / "seed0"),
    )
    proc = subprocess.Popen(
        [sys.executable, "-m", "embody", *argv], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    killed = []
    for _ in range(2):  # the first kill is retried (resuming), the second uses up --retries 1
        # a periodic checkpoint, under the budget: the final one (300) would let the job finish before the kill
        _wait(
            lambda: (
                (long.checkpoints / "latest").exists()
                and runlock.holder(long.lock) is not None
                and runlock.holder(long.lock).pid not in killed
                and max([s for _, s in killed], default=0) < _checkpoint_step(long) < 300
            ),
            proc,
            "periodic checkpoint",
        )
        killed.append((runlock.holder(long.lock).pid, _checkpoint_step(long)))
        if len(killed) == 1:
            first_episode = long.episode(0).stat().st_mtime_ns  # a fresh start would delete and rewrite it
        os.kill(killed[-1][0], signal.SIGKILL)  # the job's own `embody run`, named by its lock
    killed_pids = [pid for pid, _ in killed]
    assert killed[-1][1] < 300
    printed = proc.communicate(timeout=120)[0]
    assert proc.returncode == 2 and "passive_walk_steps300/seed0: FAILED, exit -9 after 2 attempts" in printed
    assert short.is_finished() and not long.is_finished() and long.lock.exists()  # a stale lock is left
    assert [a["pid"] for a in _attempts(long.path)] == killed_pids

    assert main([*argv, "--status"]) == 0
    table = capsys.readouterr().out
    assert " failed " in next(r for r in table.splitlines() if r.startswith("passive_walk_steps300/"))
    assert " finished " in next(r for r in table.splitlines() if r.startswith("passive_walk_steps50/"))

    kept = {p: p.stat().st_mtime_ns for p in (short.done, short.metrics, short.meta)}
    short_attempts = _attempts(short.path)
    first_start = json.loads(long.meta.read_text())["started"]
    assert main(argv) == 0  # the rerun
    printed = capsys.readouterr().out
    assert "finished, skipped" in printed and "resume: " in printed
    assert long.is_finished() and not long.lock.exists()  # the stale lock was taken over, then released
    assert long.episode(0).stat().st_mtime_ns == first_episode
    assert {p: p.stat().st_mtime_ns for p in kept} == kept and _attempts(short.path) == short_attempts
    rows = _rows(long.path)
    assert [int(r["episode"]) for r in rows] == list(range(len(rows))) and int(rows[-1]["env_step"]) == 300
    assert [a["rc"] for a in _attempts(long.path)] == [-9, -9, 0]
    meta = json.loads(long.meta.read_text())  # the retry and the rerun each resumed: neither started afresh
    assert meta["started"] == first_start and len(meta["resumes"]) == 2


# The lock that `embody run` takes.

RUN = [
    sys.executable,
    "-m",
    "embody",
    "run",
    str(PRESETS / "passive_walk.yaml"),
    "--size",
    "tiny",
    "--no-progress",
    *[a for s in TINY for a in ("--set", s)],
]


HOLD = (
    "import sys; from pathlib import Path; from embody import runlock\n"
    "with runlock.hold(Path(sys.argv[1])):\n    print('held', flush=True); sys.stdin.read()"
)


def test_a_second_embody_run_on_a_run_in_use_exits_2_naming_the_holder(tmp_path: Path) -> None:
    run = RunDir(tmp_path / "passive_walk" / "seed0")
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(run.lock)], env=ENV, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline() == "held\n"  # the lock `embody run` takes, held by another process
        second = subprocess.run(
            [*RUN, "--out", str(tmp_path), "--steps", "50"], env=ENV, capture_output=True, text=True, timeout=120
        )
        assert second.returncode == 2
        assert f"held by PID {holder.pid} on {socket.gethostname()}" in second.stderr, second.stderr
        assert not run.done.exists() and not run.metrics.exists()  # it trained nothing
        assert runlock.holder(run.lock).pid == holder.pid  # and left the holder's lock alone
    finally:
        holder.communicate("")  # end the holder; it releases its lock
    assert holder.returncode == 0 and not run.lock.exists()


def test_embody_run_takes_over_a_stale_lock(tmp_path: Path) -> None:
    run = RunDir(tmp_path / "passive_walk" / "seed0")
    gone = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"from embody import runlock; import sys; runlock.acquire(__import__('pathlib').Path({str(run.lock)!r}))",
        ],
        env=ENV,
    )
    assert gone.wait() == 0
    stale = runlock.holder(run.lock)
    assert stale is not None and stale.pid == gone.pid and stale.alive() is False
    result = subprocess.run(
        [*RUN, "--out", str(tmp_path), "--steps", "50"], env=ENV, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert run.is_finished() and not run.lock.exists()


def test_sigterm_saves_a_checkpoint_and_frees_the_lock(tmp_path: Path) -> None:
    run = RunDir(tmp_path / "passive_walk" / "seed0")
    proc = subprocess.Popen(
        [*RUN, "--out", str(tmp_path), "--steps", "5000"],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    _wait(lambda: (run.checkpoints / "latest").exists(), proc, "checkpoint")
    periodic = (run.checkpoints / "latest").read_text()
    proc.send_signal(signal.SIGTERM)  # what scancel and a SLURM preemption send
    printed = proc.communicate(timeout=60)[0]
    assert proc.returncode == 130 and "interrupted: checkpoint saved" in printed, printed[-2000:]
    assert (run.checkpoints / "latest").read_text() != periodic  # a checkpoint written on the way out
    assert not run.lock.exists() and not run.is_finished()


def test_lock_unit_rules(tmp_path: Path) -> None:
    path = tmp_path / "run" / "LOCK"
    me = runlock.acquire(path)
    assert runlock.holder(path) == me and me.host == socket.gethostname() and me.pid == os.getpid()
    with pytest.raises(runlock.LockHeld, match=f"PID {os.getpid()}"):
        runlock.acquire(path)  # held, even by this very process
    runlock.release(path, runlock.Holder("other", 1, "then"))
    assert path.exists()  # not released by one that does not hold it
    runlock.release(path, me)
    assert not path.exists()

    path.write_text(json.dumps({"host": "elsewhere", "pid": os.getpid(), "since": "then"}))
    with pytest.raises(runlock.LockHeld, match="held by PID .* on elsewhere .*delete the lock file"):
        runlock.acquire(path)  # another host's PID cannot be checked: never taken over
    recycled = {"host": socket.gethostname(), "pid": os.getppid(), "since": "then", "start_ticks": 1}
    path.write_text(json.dumps(recycled))  # a live PID that started at another time: not the holder
    assert runlock.holder(path).alive() is False
    assert runlock.acquire(path).pid == os.getpid()
