"""Fabricated run directories in the run-dir data contract, with synthetic gaits whose answers are known.

A run's episodes start as a random walk in joint space and become a periodic gait as training progresses, so the
limit-cycle analysis has something to find. Used by the analysis tests; usable by `embody eval` tests too.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

from embody.analysis.summary import episode_summary
from embody.recipe import dump, load
from embody.rundir import slope_name

DT = 0.05
STEPS = 500
MASS = 40.0  # [kg], the body mass eval episodes carry for the cost of transport

PRESETS = Path(__file__).resolve().parents[1] / "presets"


def gait_episode(
    period: float,
    speed: float,
    power: float,
    order: float = 1.0,
    steps: int = STEPS,
    duty: float = 0.6,
    seed: int = 0,
    one_foot: bool = False,
    stride_decay: float | None = None,
) -> dict[str, np.ndarray]:
    """One episode: a periodic gait of `period` s blended with a joint-space random walk (order 1 = periodic).

    Right contact is on for the first `duty` of each cycle (strikes at multiples of `period`), left half a
    cycle later (never, with `one_foot`: a hop). Every actuator (2) draws a constant |power| W, half of it
    positive work. The per-substep gait record follows the contacts, 1.2 body weights per loaded foot at peak.
    With `stride_decay` ρ, the gait angles of right-foot cycle k are offset by δ_k = ρ·δ_{k−1} + N(0, 0.02 rad):
    a perturbed limit cycle whose return map has the one multiplier ρ.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * DT
    phase = (t / period) % 1.0
    amp = np.radians([25.0, 35.0, 10.0])
    offset = np.radians([5.0, 30.0, 0.0])
    right = offset + amp * np.sin(2 * np.pi * phase[:, None] + np.array([0.0, 1.0, 2.0]))
    left = offset + amp * np.sin(2 * np.pi * ((phase + 0.5) % 1.0)[:, None] + np.array([0.0, 1.0, 2.0]))
    periodic = np.concatenate([right, left], axis=1)
    walk = np.cumsum(rng.normal(0.0, 0.05, size=(steps, 6)), axis=0)
    angles = order * periodic + (1.0 - order) * walk  # hip, knee, foot angle (ankle + toe) of each side
    if stride_decay is not None:
        cycle = (t / period).astype(int)  # the same t / period as the phase, so offsets change at the strikes
        offsets = np.zeros(cycle[-1] + 1)
        for k, kick in enumerate(rng.normal(0.0, 0.02, offsets.size)[1:], start=1):
            offsets[k] = stride_decay * offsets[k - 1] + kick
        angles = angles + offsets[cycle, None]
    foot = np.radians(8.0) * np.sin(2 * np.pi * phase + 0.5)
    # The planar biped's joints, per side: hip, knee, ankle, toe; its foot angle is ankle + toe.
    joints = np.stack(
        [angles[:, 0], angles[:, 1], angles[:, 2] - foot, foot, angles[:, 3], angles[:, 4], angles[:, 5] - foot, foot],
        axis=1,
    )
    contacts = np.stack([phase < duty, (((phase + 0.5) % 1.0) < duty) & (not one_foot)], axis=1)
    loaded = contacts.sum(1).astype(float)
    x = speed * t
    work_abs = np.full((steps, 2), power * DT)
    return {
        "dt": np.float64(DT),
        "joint_angles": joints,
        "angles": angles,
        "root": np.stack([x, np.full(steps, 0.9), np.full(steps, speed)], axis=1),
        "work_abs": work_abs,
        "work_pos": work_abs / 2,
        "contacts": contacts,
        "foot_load": contacts.astype(float),
        "flight": (loaded == 0).astype(float)[:, None],
        "grf": np.stack([loaded / 2, 1.2 * loaded, 1.2 * loaded], axis=1),
        "reward": np.full(steps, 0.8),
        "action": rng.integers(0, 24, size=steps),
        "mass": np.float64(MASS),
    }


def _write_losses(tb_dir: Path, tags: list[str], n: int) -> None:
    from tensorboard.compat.proto import event_pb2, summary_pb2
    from tensorboard.summary.writer.event_file_writer import EventFileWriter

    writer = EventFileWriter(str(tb_dir))
    for step in range(n):
        values = [summary_pb2.Summary.Value(tag=tag, simple_value=10.0 / (1 + step) + i) for i, tag in enumerate(tags)]
        writer.add_event(
            event_pb2.Event(wall_time=time.time(), step=step * 1000, summary=summary_pb2.Summary(value=values))
        )
    writer.close()


def make_run(
    root: Path,
    body: str,
    target: float,
    seed: int,
    period: float,
    energy_w: float,
    n_episodes: int = 8,
    loss_tags: tuple[str, ...] = ("train/rec_loss", "train/reward_loss", "train/kl_loss", "train/kl"),
    slope_speed: dict[float, float] | None = None,
    media: bool = True,
    one_foot: bool = False,
    stride_decay: float | None = None,
) -> Path:
    """Write `root/<body>_<gait>/seed<seed>/` with recipe, metrics, episodes, TensorBoard losses and eval/
    (whose episodes carry `stride_decay`)."""
    name = f"{body}_{'walk' if target < 2 else 'run'}"
    run = root / name / f"seed{seed}"
    (run / "episodes").mkdir(parents=True)
    (run / "recipe.resolved.yaml").write_text(dump(load(PRESETS / f"{name}.yaml", [f"name={name}"])))
    rows = []
    for ep in range(n_episodes):
        order = min(1.0, ep / (n_episodes - 2))
        data = gait_episode(period, target * order, energy_w, order=order, seed=seed * 100 + ep, one_foot=one_foot)
        data["env_step"] = np.int64((ep + 1) * STEPS)
        np.savez(run / "episodes" / f"ep{ep:06d}.npz", **data)
        # Passive starts lower and rises later than torque, as in the paper's Fig. 3; seeds differ a little.
        ret = float(
            400 * order ** (2.0 if body == "passive" else 0.5) - 100 * (body == "passive") * (1 - order) - 20 * seed
        )
        rows.append(
            [
                (ep + 1) * STEPS,
                ep,
                ret,
                ret,
                0.0,
                data["work_abs"].sum() / 1e3,
                data["work_pos"].sum() / 1e3,
                data["root"][-1, 0],
                STEPS,
            ]
        )
    with (run / "metrics.csv").open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(
            [
                "env_step",
                "episode",
                "return",
                "forward_velocity",
                "pelvis_height",
                "energy_kj",
                "positive_work_kj",
                "distance",
                "length",
            ]
        )
        writer.writerows(rows)
    _write_losses(run / "tb", list(loss_tags), n=20)
    summary = []
    for slope, speed in (slope_speed or {-5: target, -3: target, 0: target, 3: target}).items():
        folder = run / "eval" / slope_name(slope)
        folder.mkdir(parents=True)
        for ep in range(2):
            data = gait_episode(
                period, speed, energy_w, seed=seed * 1000 + ep, one_foot=one_foot, stride_decay=stride_decay
            )
            np.savez(folder / f"ep{ep:03d}.npz", **data)
            summary.append([slope, ep, *episode_summary(data).values()])
    with (run / "eval" / "summary.csv").open("w", newline="") as fh:
        csv.writer(fh).writerows(
            [["slope", "episode", "distance", "energy_kj", "positive_work_kj", "return"], *summary]
        )
    if media:
        frames = _blob_frames(40, seed)
        np.savez(run / "eval" / "frames_slope+0.npz", frames=frames)
        noisy = np.clip(frames.astype(int) + np.random.default_rng(seed).integers(-30, 30, frames.shape), 0, 255)
        np.savez(run / "eval" / "openloop.npz", real=frames, imagined=noisy.astype(np.uint8), context=np.int64(5))
    return run


def _blob_frames(n: int, seed: int) -> np.ndarray:
    """64×64 grayscale frames of a bright square moving to the right: a stand-in for rendered episodes."""
    frames = np.full((n, 64, 64), 40, dtype=np.uint8)
    for i in range(n):
        x = (seed * 7 + i) % 50
        frames[i, 30:50, x : x + 12] = 220
    return frames
