"""Compose a recipe's body, actuators, passive elements, terrain and camera into one MjSpec and compile it."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from pydantic import BaseModel

from embody.actions import ActionTable, ActuatorLevels
from embody.components import SIDES, BuildContext, Mounts
from embody.recipe import CameraConfig
from embody.registry import registry
from embody.rewards.base import RewardTerm

CAMERA = "tracking"
RIG = "camera_rig"


@dataclass
class Composed:
    """Everything the environment needs from a recipe."""

    spec: mujoco.MjSpec
    model: mujoco.MjModel
    actions: ActionTable
    rewards: list[RewardTerm]
    terrain: Any
    mounts: Mounts
    camera_height: float
    sole_geoms: dict[str, list[int]] = field(default_factory=dict)
    # Called with (model, data) before every physics substep, e.g. to switch a slack wire's damping off.
    substep_hooks: list[Callable[[mujoco.MjModel, mujoco.MjData], None]] = field(default_factory=list)

    def before_substep(self, data: mujoco.MjData) -> None:
        """Run the components' per-substep hooks; whoever steps the model calls this before each mj_step."""
        for hook in self.substep_hooks:
            hook(self.model, data)


def _scene(spec: mujoco.MjSpec, physics_dt: float) -> None:
    spec.compiler.degree = False  # every angle in the code is in radians
    spec.option.timestep = physics_dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.quality.offsamples = 0  # ~5x faster small offscreen frames, no visible loss at 64x64
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=64,
        height=64,
        rgb1=[0.55, 0.55, 0.55],
        rgb2=[0.78, 0.78, 0.78],
    )
    # A 0.5 m checker lets forward motion show in the pixels; its two light grays keep the darker robot visible.
    spec.add_material(name="grid", textures=["", "grid"], texrepeat=[2, 2], texuniform=True)
    # No shadows: at 64x64 they add little and cost most of the frame time on a software renderer.
    spec.worldbody.add_light(
        pos=[0, 0, 4],
        dir=[0, 0, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.8, 0.8, 0.8],
        castshadow=False,
    )


def _camera(spec: mujoco.MjSpec, cfg: CameraConfig, height: float) -> None:
    """A camera on a mocap rig that the simulation keeps above the pelvis's x at standing height.

    Following x only (not the pelvis's z) keeps a fall visible as a fall, rather than as the ground rising.
    """
    az, el = math.radians(cfg.azimuth), math.radians(cfg.elevation)
    target = np.array([0.0, 0.0, cfg.lookat_height])
    offset = cfg.distance * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    forward = -offset / np.linalg.norm(offset)
    right = np.cross(forward, [0, 0, 1])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rig = spec.worldbody.add_body(name=RIG, mocap=True, pos=[0, 0, height])
    rig.add_camera(
        name=CAMERA, pos=(target + offset).tolist(), fovy=cfg.fovy, quat=_quat_from_axes(right, up, -forward)
    )


def _quat_from_axes(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([x, y, z]).flatten())
    return quat.tolist()


def _build_components(recipe: BaseModel, spec: mujoco.MjSpec) -> tuple[Any, Any, Mounts, list, list]:
    reg = registry()
    body = reg.get("body", recipe.body.type).factory(recipe.body)
    mounts = body.build(spec)
    terrain = reg.get("terrain", recipe.terrain.type).factory(recipe.terrain)
    terrain.build(spec)
    ctx = BuildContext(spec, mounts)
    actuators = []
    for name, cfg in recipe.actuators.items():
        component = reg.get("actuator", cfg.type).factory(name, cfg)
        actuators.append((name, cfg, component, component.build(ctx)))
    for name, cfg in recipe.passive.items():
        reg.get("passive", cfg.type).factory(name, cfg).build(ctx)
    rewards = [reg.get("reward", cfg.type).factory(name, cfg) for name, cfg in recipe.rewards.items()]
    return body, terrain, mounts, actuators, rewards


def _sole_clearance(
    model: mujoco.MjModel, data: mujoco.MjData, geoms: list[int], normal: np.ndarray, terrain: Any
) -> float:
    """Smallest distance from the sole capsules to the ground plane (negative: penetration)."""
    lowest = math.inf
    for g in geoms:
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        half, radius = model.geom_size[g][1], model.geom_size[g][0]
        for end in (data.geom_xpos[g] + half * axis, data.geom_xpos[g] - half * axis):
            surface = np.array([end[0], end[1], terrain.height(end[0])])
            lowest = min(lowest, float(np.dot(end - surface, normal)) - radius)
    return lowest


def _stand(model: mujoco.MjModel, terrain: Any, mounts: Mounts, sole: list[int]) -> np.ndarray:
    """Standing pose: straight legs, feet parallel to the slope, soles just touching the ground."""
    data = mujoco.MjData(model)
    normal = np.asarray(terrain.normal())
    slope = math.atan2(-normal[0], normal[2])
    for side in SIDES:
        ankle = model.joint(mounts.get(side, "ankle")).id
        data.qpos[model.jnt_qposadr[ankle]] = slope  # an ascending slope dorsiflexes the ankle
    mujoco.mj_kinematics(model, data)
    zid = model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "pelvis_z")]
    data.qpos[zid] -= _sole_clearance(model, data, sole, normal, terrain) / normal[2] - 1e-4
    return data.qpos.copy()


def build(recipe: BaseModel) -> Composed:
    """Build and compile the recipe's model; pneumatic wires get their rest length on the standing pose."""
    spec = mujoco.MjSpec()
    spec.modelname = recipe.name
    _scene(spec, recipe.control.physics_dt)
    body, terrain, mounts, actuators, rewards = _build_components(recipe, spec)
    _camera(spec, recipe.camera, body.standing_height())
    model = spec.compile()
    sole = {side: [model.geom(n).id for n in mounts.get(side, "sole").split()] for side in SIDES}
    stand = _stand(model, terrain, mounts, sole["r"] + sole["l"])
    data = mujoco.MjData(model)
    data.qpos[:] = stand
    mujoco.mj_kinematics(model, data)
    mujoco.mj_tendon(model, data)
    for _, _, component, _ in actuators:
        # Optional lifecycle hook: components that depend on the standing pose (e.g. wire rest lengths).
        calibrate = getattr(component, "calibrate", None)
        if calibrate is not None:
            calibrate(spec, model, data)
    # The terrain's contact law depends on each body's inverse weight, known only once compiled.
    terrain_calibrate = getattr(terrain, "calibrate", None)
    if terrain_calibrate is not None:
        terrain_calibrate(spec, model)
    spec.add_key(name="stand", qpos=stand.tolist())
    model = spec.compile()
    levels = [
        ActuatorLevels(
            name,
            tuple(cfg.levels),
            tuple(model.actuator(n).id for n in names),
            tuple(component.describe(v) for v in cfg.levels),
        )
        for name, cfg, component, names in actuators
    ]
    actions = ActionTable(levels, model.nu)
    hooks = []
    for _, _, component, _ in actuators:
        bind = getattr(component, "bind", None)
        if bind is not None:
            bind(model)
            hooks.append(component.switch_damping)
    return Composed(spec, model, actions, rewards, terrain, mounts, body.standing_height(), sole, hooks)
