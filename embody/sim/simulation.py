"""The simulation core shared by the TorchRL and Gymnasium environments: one control step at a time, in numpy.

Each control step holds one action for `control.dt` of physics substeps, integrates the actuator work over the
substeps, computes the reward terms and the diagnostics, and renders the observation.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from pydantic import BaseModel

from embody.components import SIDES
from embody.errors import PhysicsError
from embody.rewards.base import StepState, weighted_sum
from embody.sim.compose import CAMERA, RIG, Composed, build
from embody.sim.contacts import body_weight, ground_contacts

LOADED = 0.01  # a foot carrying more than this share of the body weight is loaded
FORCE_WINDOW_S = 0.01  # the moving average of the vertical ground force, as force plates are filtered
LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)  # ITU-R BT.601
BADNESS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


@dataclass
class Step:
    """The outcome of one control step."""

    observation: np.ndarray
    reward: float
    terms: dict[str, float]
    diagnostics: dict[str, np.ndarray]
    terminated: bool
    truncated: bool


class Simulation:
    """A recipe's model with its action table, reward terms, camera and diagnostics."""

    def __init__(self, recipe: BaseModel, composed: Composed | None = None) -> None:
        self.recipe = recipe
        self.composed = composed or build(recipe)
        self.model = self.composed.model
        self.data = mujoco.MjData(self.model)
        control = recipe.control
        self.control_dt = control.dt
        self.substeps = max(1, round(control.dt / self.model.opt.timestep))
        self.episode_steps = control.episode_steps
        self.rng = np.random.default_rng()
        m, parts = self.model, self.composed.parts
        self.parts = parts
        qadr = {(s, k): m.jnt_qposadr[m.joint(parts.mounts.get(s, k)).id] for s in SIDES for k in parts.joints}
        self._angles = np.array([qadr[s, k] for s in SIDES for k in parts.joints])
        # Each named angle of each side as a row of qpos weights, so one matmul gives every angle.
        self._angle_sum = np.zeros((len(SIDES) * len(parts.angles), m.nq))
        for i, (s, joints) in enumerate((s, js) for s in SIDES for js in parts.angles.values()):
            self._angle_sum[i, [qadr[s, k] for k in joints]] = 1.0
        self._x = m.jnt_qposadr[m.joint(parts.root_x).id]
        self._vx = m.jnt_dofadr[m.joint(parts.root_x).id]
        self._root = m.body(parts.root).id
        self._ground = m.geom(self.composed.terrain.ground).id
        self._rig = m.body_mocapid[m.body(RIG).id]
        self._feet = {s: np.array([m.geom(g).id for g in parts.feet[s]]) for s in SIDES}
        # The z rows of the ground-force sensors: each side's foot geoms, then the whole body; sides sum by matrix.
        forces = self.composed.ground_force
        self._force_z = np.array([a + 2 for side in SIDES for a in forces[side]] + [forces[parts.root][0] + 2])
        self._by_side = np.zeros((len(SIDES), self._force_z.size - 1))
        col = 0
        for i, side in enumerate(SIDES):
            self._by_side[i, col : col + len(forces[side])] = 1.0
            col += len(forces[side])
        self._weight = body_weight(m)
        window = max(1, round(FORCE_WINDOW_S / m.opt.timestep))
        self._tail = np.zeros(window - 1)  # the previous step's last summed forces, for the moving average [BW]
        self._raw = np.zeros((self.substeps, self._force_z.size))  # per substep, reused: the sensors' z [N]
        self._renderer = None
        self._video: dict[tuple[int, int], mujoco.Renderer] = {}
        obs = recipe.observation
        if obs.type == "pixels":
            self._renderer = mujoco.Renderer(m, obs.height, obs.width)
        self._power = np.zeros((self.substeps, m.nu))  # per substep, reused
        self._damped = np.zeros((self.substeps, 2))  # dissipated power per substep: dof dampers, wire dampers
        self.t = 0

    @property
    def num_actions(self) -> int:
        """Size of the flat categorical action space."""
        return len(self.composed.actions)

    def observation_shape(self) -> tuple[int, ...]:
        """(C, H, W) for pixels, (n,) for state."""
        obs = self.recipe.observation
        if obs.type == "pixels":
            return (1 if obs.grayscale else 3, obs.height, obs.width)
        return (self.model.nq - 1 + self.model.nv,)

    def diagnostic_shapes(self) -> dict[str, int]:
        """The length of each diagnostic vector of a step (the per-actuator work and foot contacts included)."""
        n_angles = len(SIDES) * len(self.parts.angles)
        return {
            "joint_angles": self._angles.size,
            "angles": n_angles,
            "root": 3,
            "work_abs": self.model.nu,
            "work_pos": self.model.nu,
            "damping_work": 2,
            "contacts": len(SIDES),
            "foot_load": len(SIDES),
            "flight": 1,
            "grf": 3,
        }

    def seed(self, seed: int | None) -> None:
        """Seed the reset noise."""
        self.rng = np.random.default_rng(seed)

    def reset(self) -> np.ndarray:
        """Stand the robot on the ground (small joint noise from the seeded RNG) and observe."""
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, 0)
        noise = self.recipe.control.reset_noise
        if noise:
            d.qpos[self._angles] += self.rng.uniform(-noise, noise, size=self._angles.size)
        for component in self.composed.components:
            component.on_reset(m, d)
        mujoco.mj_forward(m, d)
        self._tail[:] = 0.0
        self.t = 0
        return self._observe()

    def step(self, action: int) -> Step:
        """Hold `action` for one control step."""
        return self.hold(self.composed.actions.control(action))

    def hold(self, ctrl: np.ndarray) -> Step:
        """Hold the control vector `ctrl` (one value per MuJoCo actuator) for one control step: the action
        table's rows, or a control no action gives, such as every actuator off (embody.check.articulated_drop)."""
        m, d = self.model, self.data
        d.ctrl[:] = ctrl
        x0 = d.qpos[self._x]
        power = self._power
        before, damped = self.composed.before_substep, self._damped
        raw, force_z = self._raw, self._force_z
        for i in range(self.substeps):
            before(d)
            # Power lost in the dampers at this substep's velocities: joint (servo viscosity, springs' dampers,
            # cylinder friction) from the qvel the step starts from, wires from the forward pass inside mj_step.
            damped[i, 0] = np.dot(m.dof_damping, np.square(d.qvel))
            mujoco.mj_step(m, d)
            # actuator_force/velocity come from the same forward pass, so F·v is the power of that substep.
            np.multiply(d.actuator_force, d.actuator_velocity, out=power[i])
            damped[i, 1] = np.dot(m.tendon_damping, np.square(d.ten_velocity)) if m.ntendon else 0.0
            raw[i] = d.sensordata[force_z]
        dt = m.opt.timestep
        work_abs, work_pos = np.abs(power).sum(0) * dt, np.maximum(power, 0.0).sum(0) * dt
        self.t += 1
        self._check_physics()
        x = float(d.qpos[self._x])
        height = float(d.xpos[self._root, 2]) - self.composed.terrain.height(x)
        gait = self._gait()
        state = StepState(
            x=x,
            z=height,
            xdot=(x - x0) / self.control_dt,
            work=float(work_abs.sum()),
            peak_grf=float(gait["grf"][2]),
            flight=float(gait["flight"][0]),
            foot_load=tuple(float(v) for v in gait["foot_load"]),
            step=self.t,
        )
        reward, terms = weighted_sum(self.composed.rewards, state)
        control = self.recipe.control
        diagnostics = {
            "joint_angles": d.qpos[self._angles].copy(),
            "angles": self._angle_sum @ d.qpos,
            "root": np.array([x, height, float(d.qvel[self._vx])]),
            "work_abs": work_abs,
            "work_pos": work_pos,
            "damping_work": damped.sum(0) * dt,  # [J] dissipated this step: joint and piston dampers, wires
            "contacts": self._contacts(),
            **gait,
        }
        return Step(
            observation=self._observe(),
            reward=reward,
            terms=terms,
            diagnostics=diagnostics,
            terminated=bool(control.terminate_on_fall and height < control.fall_height),
            truncated=self.t >= self.episode_steps,
        )

    def _follow(self) -> None:
        """Move the camera rig above the root's x, at standing height over the ground there."""
        x = float(self.data.qpos[self._x])
        self.data.mocap_pos[self._rig] = (
            x,
            0.0,
            self.composed.terrain.height(x) + self.parts.standing_height,
        )
        # mj_kinematics brings the bodies (mj_step leaves them one substep behind) and the rig to this qpos;
        # camera poses are only updated by mj_camlight.
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def _check_physics(self) -> None:
        d = self.data
        bad = [w for w in BADNESS if d.warning[w].number]
        if bad or not np.isfinite(d.qpos).all():
            what = ", ".join(mujoco.mjtWarning(w).name for w in bad) or "NaN in qpos"
            raise PhysicsError(f"physics diverged at control step {self.t} of the episode (t = {d.time:.3f} s): {what}")

    def _gait(self) -> dict[str, np.ndarray]:
        """The step's gait record from its substeps: each foot's loaded share, the share with no foot loaded, and
        the summed vertical ground force's mean, peak and peak of its 10 ms moving average [body weights].

        MuJoCo's contact sensors give the force on the ground, so the body's is its opposite."""
        z = self._raw / -self._weight
        loaded = z[:, :-1] @ self._by_side.T > LOADED
        total = z[:, -1]
        history = np.concatenate([self._tail, total])
        width = self._tail.size + 1
        moving = np.convolve(history, np.full(width, 1.0 / width), mode="valid")
        self._tail[:] = history[len(history) - self._tail.size :]
        return {
            "foot_load": loaded.mean(0),
            "flight": np.array([(~loaded.any(1)).mean()]),
            "grf": np.array([total.mean(), total.max(), moving.max()]),
        }

    def _contacts(self) -> np.ndarray:
        _, others = ground_contacts(self.data, self._ground)
        return np.array([np.isin(others, self._feet[side]).any() for side in SIDES])

    def render(self, width: int = 320, height: int = 240) -> np.ndarray:
        """An RGB frame from the tracking camera (for videos and snapshots), at any size."""
        renderer = self._video.get((width, height))
        if renderer is None:
            renderer = self._video[width, height] = mujoco.Renderer(self.model, height, width)
        self._follow()
        renderer.update_scene(self.data, camera=CAMERA)
        return renderer.render()

    def _observe(self) -> np.ndarray:
        d = self.data
        if self._renderer is None:
            return np.concatenate([d.qpos[1:], d.qvel]).astype(np.float32)
        self._follow()
        self._renderer.update_scene(d, camera=CAMERA)
        rgb = self._renderer.render()
        if not self.recipe.observation.grayscale:
            return np.ascontiguousarray(rgb.transpose(2, 0, 1))
        return (rgb @ LUMA + 0.5).astype(np.uint8)[None]

    def close(self) -> None:
        """Free the renderers."""
        for renderer in [self._renderer, *self._video.values()]:
            if renderer is not None:
                renderer.close()
        self._renderer, self._video = None, {}
