"""What stops the robot at each landing (`embody analyze --landings`).

A learned gait's peak vertical ground force per stride (10 ms moving average, embody.analysis.gait) can be a
light foot stopped by a stiff ground, or the whole robot's fall reversed within 10 ms, a jump. Momentum tells them
apart: over any window the mean ground force is m·Δv_com/Δt + m·g, so the centre of mass's vertical speed at
the start and the end of the stride's peak window says which. The level-ground evaluation episode 0 is replayed
one physics substep at a time from the same seeded reset with its recorded actions; the replay is checked against
the recorded pelvis track.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from embody.analysis.gait import foot_strikes
from embody.analysis.rundata import load_npz
from embody.errors import RunError
from embody.recipe import load
from embody.rundir import open_run
from embody.sim.contacts import body_weight
from embody.sim.simulation import FORCE_WINDOW_S, Simulation

EVAL_SEED = 0  # embody eval's seed: the same reset noise


@dataclass(frozen=True)
class Substeps:
    """Per physics substep of a replayed episode."""

    dt: float  # physics step [s]
    per_control: int  # substeps per control step
    gravity: float  # [m/s²], the model's
    # As MuJoCo's forward pass of each substep sees them: the state it starts from, the force it applies.
    grf: np.ndarray  # summed vertical ground force on the body [body weights]
    vz: np.ndarray  # the centre of mass's vertical speed [m/s]
    height: np.ndarray  # pelvis height [m]
    limits: list[tuple[str, ...]]  # the joints whose limit or end stop carries force


@dataclass(frozen=True)
class Landing:
    """One stride's peak 10 ms window of the vertical ground force."""

    window_bw: float  # the window's mean force [body weights]
    momentum_bw: float  # m·Δv_com/Δt + m·g over the window [body weights]
    vz_before: float  # the centre of mass's vertical speed as the window opens [m/s]
    vz_after: float  # ... and as it closes
    drop_mm: float  # how far the pelvis sinks over the window
    peak_bw: float  # the window's largest substep force
    limits: tuple[str, ...]  # limits carrying force at that substep
    stride_ms: float  # the stride, strike to strike of the same foot
    contact_ms: float  # the unbroken ground contact (any vertical force) that holds the window's peak
    contact_share: float  # that contact's share of the stride's ground impulse
    stride_impulse_bw_s: float  # the stride's ground impulse [body weights · s]


def replay(recipe: Any, actions: np.ndarray, root_x: np.ndarray, seed: int = EVAL_SEED) -> Substeps:
    """Replay `actions` from the seeded reset, one substep at a time; a RunError if the pelvis leaves `root_x`
    (the recorded x after each control step), which means the episode was not recorded from this reset."""
    sim = Simulation(recipe)
    sim.seed(seed)
    sim.reset()
    m, d, parts = sim.model, sim.data, sim.parts
    weight = body_weight(m)
    force_z = sim.composed.ground_force[parts.root][0] + 2  # the whole body's ground-force sensor, z row
    root, x_adr = m.body(parts.root).id, m.jnt_qposadr[m.joint(parts.root_x).id]
    grf, vz, height, limits = [], [], [], []
    for t, action in enumerate(actions):
        d.ctrl[:] = sim.composed.actions.control(int(action))
        for _ in range(sim.substeps):
            sim.composed.before_substep(d)
            mujoco.mj_step(m, d)
            mujoco.mj_subtreeVel(m, d)  # from the step's forward pass (cvel): the speed the substep started at
            grf.append(-d.sensordata[force_z] / weight)
            vz.append(float(d.subtree_linvel[0, 2]))
            height.append(float(d.xpos[root, 2]))
            n = d.nefc
            held = (d.efc_type[:n] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT) & (np.abs(d.efc_force[:n]) > 1e-6)
            limits.append(tuple(sorted({m.joint(int(j)).name for j in d.efc_id[:n][held]})))
        if abs(float(d.qpos[x_adr]) - float(root_x[t])) > 1e-6:
            raise RunError(f"the replay left the recorded pelvis track at control step {t}")
    sim.close()
    gravity = float(-m.opt.gravity[2])
    return Substeps(m.opt.timestep, sim.substeps, gravity, np.array(grf), np.array(vz), np.array(height), limits)


def main_strikes(foot_load: np.ndarray) -> np.ndarray:
    """The control steps at which the foot that strikes more touches down (`foot_load` (T, 2))."""
    return np.asarray(max((foot_strikes(foot_load[:, k] > 0) for k in range(2)), key=len))


def landings(rec: Substeps, foot_load: np.ndarray) -> list[Landing]:
    """One Landing per stride of the foot that strikes more (`foot_load` (T, 2) from the episode record)."""
    width = max(1, round(FORCE_WINDOW_S / rec.dt))
    moving = np.convolve(rec.grf, np.full(width, 1.0 / width), mode="valid")  # [i]: substeps i .. i + width - 1
    main = main_strikes(foot_load)
    out = []
    for s, e in zip(main[:-1], main[1:], strict=True):
        lo, hi = s * rec.per_control, min(e * rec.per_control, len(moving) - 1)
        if hi <= lo:
            continue
        i = lo + int(np.argmax(moving[lo:hi]))
        j = i + width  # the first substep after the window
        peak = i + int(np.argmax(rec.grf[i:j]))
        # The forces of substeps i .. j-1 take the speed from the start of substep i to the start of substep j.
        dv = rec.vz[j] - rec.vz[i]
        # Over a periodic stride the ground's impulse is the weight's, m·g·T: what one short contact must carry.
        begin, end = peak, peak
        while begin > lo and rec.grf[begin - 1] > 0:
            begin -= 1
        while end < hi - 1 and rec.grf[end + 1] > 0:
            end += 1
        stride = float(rec.grf[lo:hi].sum() * rec.dt)
        out.append(
            Landing(
                window_bw=float(moving[i]),
                momentum_bw=float(dv / (width * rec.dt) / rec.gravity + 1.0),
                vz_before=float(rec.vz[i]),
                vz_after=float(rec.vz[j]),
                drop_mm=float((rec.height[i] - rec.height[j]) * 1000),
                peak_bw=float(rec.grf[peak]),
                limits=rec.limits[peak],
                stride_ms=(hi - lo) * rec.dt * 1000,
                contact_ms=(end - begin + 1) * rec.dt * 1000,
                contact_share=float(rec.grf[begin : end + 1].sum() * rec.dt / stride) if stride > 0 else 0.0,
                stride_impulse_bw_s=stride,
            )
        )
    return out


def run_landings(path: Path) -> list[Landing]:
    """The landings of a run's level-ground evaluation episode 0."""
    run = open_run(path)
    files = run.eval_slopes().get(0.0, [])
    if not files:
        raise RunError(f"{path}: no level-ground evaluation; run `embody eval {path}` first")
    episode = load_npz(files[0])
    rec = replay(load(run.recipe), episode["action"], episode["root"][:, 0])
    return landings(rec, episode["foot_load"])


def landing_line(path: Path, label: str | None = None) -> str:
    """One sentence of medians over a run's landings (Markdown)."""
    rows = run_landings(path)
    if not rows:
        return f"{label or path}: no stride to measure."

    def med(name: str) -> float:
        return float(np.median([getattr(r, name) for r in rows]))

    stops = Counter(name for r in rows for name in r.limits)
    held = ", ".join(f"{k} {v}/{len(rows)}" for k, v in stops.most_common(4)) or "none"
    return (
        f"{label or path}: {len(rows)} strides, medians. Peak 10 ms window {med('window_bw'):.1f} BW: within it "
        f"the centre of mass's vertical speed goes from {med('vz_before'):+.2f} to {med('vz_after'):+.2f} m/s "
        f"(momentum balance {med('momentum_bw'):.1f} BW) while the pelvis sinks {med('drop_mm'):.1f} mm. Largest "
        f"substep force {med('peak_bw'):.0f} BW; limits or end stops carrying force at it: {held}. The contact "
        f"holding the peak lasts {med('contact_ms'):.0f} ms of the {med('stride_ms'):.0f} ms stride and carries "
        f"{med('contact_share'):.0%} of its ground impulse, which over a steady stride is the weight's, m·g·T."
    )
