"""Compose a recipe's body, actuators, passive elements, terrain and camera into one MjSpec and compile it."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from pydantic import BaseModel

from embody.components import SIDES, Body, BodyParts, BuildContext, Component, MountError, Terrain
from embody.errors import RecipeError, did_you_mean
from embody.recipe import CameraConfig
from embody.registry import registry
from embody.rewards.base import RewardTerm
from embody.sim.action_table import ActionTable, ActuatorLevels

CAMERA = "tracking"
RIG = "camera_rig"


@dataclass
class Composed:
    """Everything the environment needs from a recipe."""

    spec: mujoco.MjSpec
    model: mujoco.MjModel
    actions: ActionTable
    rewards: list[RewardTerm]
    terrain: Terrain
    parts: BodyParts
    components: list[Component] = field(default_factory=list)
    # Called with (model, data) before every physics substep, e.g. to switch a slack wire's damping off.
    substep_hooks: list[Callable[[mujoco.MjModel, mujoco.MjData], None]] = field(default_factory=list)
    # sensordata addresses of the ground's net force (x, y, z) on each side's foot geoms, and on the whole body
    ground_force: dict[str, list[int]] = field(default_factory=dict)

    def before_substep(self, data: mujoco.MjData) -> None:
        """Run the components' per-substep hooks; whoever steps the model calls this before each mj_step."""
        for hook in self.substep_hooks:
            hook(self.model, data)


def scene(spec: mujoco.MjSpec, physics_dt: float) -> None:
    spec.compiler.degree = False  # every angle in the code is in radians
    spec.option.timestep = physics_dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # The exact constraint diagonal: a contact's impedance then uses the true effective mass at the contact,
    # not MuJoCo's qpos0 estimate, which high-armature rotors skew.
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_DIAGEXACT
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


@dataclass
class _Parts:
    body: Body
    terrain: Terrain
    parts: BodyParts
    actuators: list[tuple[str, Any, Component, list[str]]]
    passive: list[Component]
    rewards: list[RewardTerm]


def _mount_field(cfg: BaseModel, mount: str) -> str:
    """The config field (with list index) that names `mount`, e.g. `.route[1]`; '' when none does."""
    for key, value in cfg.model_dump().items():
        items = value if isinstance(value, list) else [value]
        for i, item in enumerate(items):
            if isinstance(item, str) and mount in item.split("@"):
                return f".{key}[{i}]" if isinstance(value, list) else f".{key}"
    return ""


@contextmanager
def _as_recipe_error(path: str, cfg: BaseModel, body: str) -> Iterator[None]:
    """Turn a component's unknown mount (or a config the body cannot honour) into a RecipeError at its path."""
    try:
        yield
    except MountError as exc:
        known = list(exc.known)
        raise RecipeError(
            f"{path}{_mount_field(cfg, exc.mount)}: body {body} has no mount '{exc.mount}'; mounts: "
            f"{', '.join(known)}{did_you_mean(exc.mount, known)}"
        ) from None
    except ValueError as exc:  # a component's own check of its config against the body
        raise RecipeError(f"{path}.{exc}") from None


def _build_components(recipe: BaseModel, spec: mujoco.MjSpec) -> _Parts:
    reg = registry()
    body = reg.get("body", recipe.body.type).factory(recipe.body)
    parts = body.build(spec)
    terrain = reg.get("terrain", recipe.terrain.type).factory(recipe.terrain)
    with _as_recipe_error("terrain", recipe.terrain, recipe.body.type):
        terrain.build(spec)
    ctx = BuildContext(spec, parts.mounts)
    actuators = []
    for name, cfg in recipe.actuators.items():
        component = reg.get("actuator", cfg.type).factory(name, cfg)
        with _as_recipe_error(f"actuators.{name}", cfg, recipe.body.type):
            actuators.append((name, cfg, component, component.build(ctx)))
    passive = []
    for name, cfg in recipe.passive.items():
        passive.append(reg.get("passive", cfg.type).factory(name, cfg))
        with _as_recipe_error(f"passive.{name}", cfg, recipe.body.type):
            passive[-1].build(ctx)
    rewards = [reg.get("reward", cfg.type).factory(name, cfg) for name, cfg in recipe.rewards.items()]
    return _Parts(body, terrain, parts, actuators, passive, rewards)


def _stand(model: mujoco.MjModel, body: Body, terrain: Terrain, parts: BodyParts) -> np.ndarray:
    """The body's standing pose for the terrain's slope, lowered along z until its feet just touch the ground."""
    data = mujoco.MjData(model)
    normal = np.asarray(terrain.normal())
    body.standing_pose(model, data.qpos, math.atan2(-normal[0], normal[2]))
    mujoco.mj_kinematics(model, data)
    ground = model.geom(terrain.ground).id
    feet = [model.geom(g).id for side in SIDES for g in parts.feet[side]]
    gap = min(mujoco.mj_geomDistance(model, data, g, ground, 10.0, None) for g in feet)
    data.qpos[model.jnt_qposadr[model.joint(parts.root_z).id]] -= gap / normal[2] - 1e-4
    return data.qpos.copy()


GROUND_FORCE = "ground_force"
_FORCE_NETFORCE = [2, 3, 1]  # MuJoCo contact sensor: data = force, reduce = net force, one result


def _ground_sensors(spec: mujoco.MjSpec, parts: BodyParts, ground: str) -> None:
    """MuJoCo contact sensors of the ground's net force on each foot geom and on the whole body, so the
    simulation reads the gait's forces from sensordata every substep instead of decoding each contact."""
    pairs = [(f"{GROUND_FORCE}:{g}", mujoco.mjtObj.mjOBJ_GEOM, g) for side in SIDES for g in parts.feet[side]]
    for name, objtype, obj in [*pairs, (f"{GROUND_FORCE}:{parts.root}", mujoco.mjtObj.mjOBJ_XBODY, parts.root)]:
        spec.add_sensor(
            name=name,
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=objtype,
            objname=obj,
            reftype=mujoco.mjtObj.mjOBJ_GEOM,
            refname=ground,
            intprm=_FORCE_NETFORCE,
        )


def _sensor_addresses(model: mujoco.MjModel, parts: BodyParts) -> dict[str, list[int]]:
    """Each side's foot sensors and the whole body's (key: the root body), as sensordata addresses."""

    def adr(name: str) -> int:
        return int(model.sensor_adr[model.sensor(f"{GROUND_FORCE}:{name}").id])

    return {**{side: [adr(g) for g in parts.feet[side]] for side in SIDES}, parts.root: [adr(parts.root)]}


def _compile(spec: mujoco.MjSpec) -> mujoco.MjModel:
    """Compile the spec; MuJoCo's refusal (a recipe no model can honour) is a RecipeError."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise RecipeError(f"the recipe's model does not compile: {str(exc).splitlines()[0]}") from None


def build(recipe: BaseModel) -> Composed:
    """Build and compile the recipe's model; components see it at the standing pose before the final compile."""
    spec = mujoco.MjSpec()
    spec.modelname = recipe.name
    scene(spec, recipe.control.physics_dt)
    built = _build_components(recipe, spec)
    _camera(spec, recipe.camera, built.parts.standing_height)
    model = _compile(spec)
    stand = _stand(model, built.body, built.terrain, built.parts)
    data = mujoco.MjData(model)
    data.qpos[:] = stand
    mujoco.mj_forward(model, data)
    components = [built.body, built.terrain, *(a[2] for a in built.actuators), *built.passive]
    for component in components:
        component.after_compile(spec, model, data)
    spec.add_key(name="stand", qpos=stand.tolist())
    _ground_sensors(spec, built.parts, built.terrain.ground)
    model = _compile(spec)
    levels = [
        ActuatorLevels(
            name,
            tuple(cfg.levels),
            tuple(model.actuator(n).id for n in names),
            tuple(component.describe(v) for v in cfg.levels),
        )
        for name, cfg, component, names in built.actuators
    ]
    actions = ActionTable(levels, model.nu)
    for component in components:
        component.bind(model)
    hooks = [c.before_substep for c in components if type(c).before_substep is not Component.before_substep]
    forces = _sensor_addresses(model, built.parts)
    return Composed(spec, model, actions, built.rewards, built.terrain, built.parts, components, hooks, forces)
