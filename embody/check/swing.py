"""The hung swing: how fast a body can bend one joint and bring it back with its own action table.

The pelvis is held in the air (its slides are reset every physics substep), so the legs move under gravity with
no ground under them. The right leg's joint is driven by the action-table row that turns it `angle` soonest, then
by the row that returns it soonest. Rows, not single actuators, because a policy only ever chooses rows. The
out-and-back time bounds from below a swing phase that bends the joint that far: a leg whose knee takes longer
than a step to fold and unfold cannot clear the ground by its knee at that step rate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from embody.components import SIDES
from embody.sim.simulation import Simulation

HANG_HEIGHT = 0.5  # [m] above the standing pose: the feet stay clear of the ground however the legs bend


@dataclass(frozen=True)
class Swing:
    """One joint's fastest out-and-back: the rows that drive it, and the times [s]."""

    mount: str
    direction: str  # the body's word for the way out, e.g. "flexion"
    angle: float  # [rad] turned on the way out
    out_action: int
    out_s: float  # until the joint has turned `angle`
    back_action: int | None  # None: no row brings it back within the time limit
    total_s: float | None  # until it is back within `tolerance` of where it started


class _Hanger:
    """The robot held by its pelvis, `HANG_HEIGHT` above its standing pose, one physics substep at a time."""

    def __init__(self, sim: Simulation) -> None:
        self.sim, m = sim, sim.model
        self.root = [m.joint(j) for j in (sim.parts.root_x, sim.parts.root_z)]
        sim.reset()
        sim.data.qpos[self.root[1].qposadr[0]] += HANG_HEIGHT
        mujoco.mj_forward(m, sim.data)
        self.held = sim.data.qpos[[j.qposadr[0] for j in self.root]].copy()
        self.kind = mujoco.mjtState.mjSTATE_INTEGRATION
        self.start = self.save()

    def save(self) -> np.ndarray:
        m, d = self.sim.model, self.sim.data
        state = np.empty(mujoco.mj_stateSize(m, self.kind))
        mujoco.mj_getState(m, d, state, self.kind)
        return state

    def load(self, state: np.ndarray) -> None:
        mujoco.mj_setState(self.sim.model, self.sim.data, state, self.kind)

    def drive(self, action: int, done: Callable[[], bool], limit_s: float) -> float | None:
        """Hold `action` until `done()`; the time it took, or None if not within `limit_s`."""
        sim = self.sim
        m, d = sim.model, sim.data
        d.ctrl[:] = sim.composed.actions.control(action)
        for i in range(1, round(limit_s / m.opt.timestep) + 1):
            sim.composed.before_substep(d)
            mujoco.mj_step(m, d)
            for joint, q in zip(self.root, self.held, strict=True):
                d.qpos[joint.qposadr[0]], d.qvel[joint.dofadr[0]] = q, 0.0
            if done():
                return i * m.opt.timestep
        return None


def hung_swing(
    sim: Simulation, mount: str, direction: str, angle: float, limit_s: float = 2.0, tolerance: float = 0.05
) -> Swing | None:
    """The fastest out-and-back of the right leg's `mount` joint by `angle` [rad] in `direction` (a word of the
    body's, e.g. "flexion"), over every row of the action table, each way within `limit_s`; None if no row turns
    it that far. Leaves `sim` hung; the next reset stands it again."""
    words = sim.parts.mounts.directions.get(mount)
    if words is None or direction not in words:
        raise ValueError(f"mount '{mount}' has no direction '{direction}'; it has {words or 'none'}")
    sign = 1.0 if direction == words[0] else -1.0
    hanger = _Hanger(sim)
    d = sim.data
    q = sim.model.joint(sim.parts.mounts.get(SIDES[0], mount)).qposadr[0]
    q0 = float(d.qpos[q])

    def turned() -> float:
        return sign * (float(d.qpos[q]) - q0)

    def fastest(start: np.ndarray, done: Callable[[], bool]) -> tuple[int, float, np.ndarray] | None:
        """The row that reaches `done` soonest from `start`: (action, time, the state it reached)."""
        best = None
        for action in range(len(sim.composed.actions)):
            hanger.load(start)
            t = hanger.drive(action, done, limit_s)
            if t is not None and (best is None or t < best[1]):
                best = (action, t, hanger.save())
        return best

    out = fastest(hanger.start, lambda: turned() >= angle)
    if out is None:
        return None
    back = fastest(out[2], lambda: turned() <= tolerance)
    if back is None:
        return Swing(mount, direction, angle, out[0], out[1], None, None)
    return Swing(mount, direction, angle, out[0], out[1], back[0], out[1] + back[1])
