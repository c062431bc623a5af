"""The paper's planar lower body (Table 1): pelvis on x/z slides, two legs of femur, tibia, ankle and toe.

Angles follow the human conventions of the gait data: hip flexion +, knee flexion +, ankle and toe
dorsiflexion +. x points forward, z up, the left leg is at +y.
"""

from __future__ import annotations

from typing import Annotated, Literal

import mujoco
import numpy as np
from pydantic import Field, field_validator

from embody.components import SIDES, Body, BodyParts, ComponentConfig, Mounts

# Geom groups: bodies collide with the ground (contype 1) but never with each other (contype 2 & conaffinity 1).
BODY_CONTYPE, BODY_CONAFFINITY = 2, 1
FLEX = [0.0, -1.0, 0.0]  # rotation axis for which + is flexion / dorsiflexion with the foot pointing along +x
KNEE_FLEX = [0.0, 1.0, 0.0]
JOINTS = ("hip", "knee", "ankle", "foot")  # per side, in the order of the diagnostics' joint angles
KNEE_WRAP_RADIUS = 0.035  # [m]: the VAS moment arm at the knee while the wire wraps
# What a positive and a negative angle of each joint mean, in words (for actuator signs and the action table).
DIRECTIONS = {
    "hip": ("flexion", "extension"),
    "knee": ("flexion", "extension"),
    "ankle": ("dorsiflexion", "plantarflexion"),
    "foot": ("dorsiflexion", "plantarflexion"),
}


class Segment(ComponentConfig):
    """One link: length between joints, mass, and inertia about the pitch axis at the centre of mass."""

    length: float = Field(gt=0, le=2, description="[m]")
    mass: float = Field(gt=0, le=100, description="[kg]")
    inertia: float = Field(gt=0, le=10, description="[kg·m²]")


class PlanarBipedConfig(ComponentConfig):
    """Parameters of `planar_biped`; the defaults are the paper's Table 1."""

    type: Literal["planar_biped"] = "planar_biped"
    pelvis_mass: float = Field(2.77, gt=0, le=1000)
    femur: Segment = Segment(length=0.345, mass=1.4, inertia=1.1e-2)
    tibia: Segment = Segment(length=0.447, mass=0.22, inertia=3.0e-3)
    ankle: Segment = Segment(length=0.036, mass=0.076, inertia=6.1e-5)
    toe: Segment = Segment(length=0.072, mass=0.083, inertia=9.0e-5)
    hip_width: float = Field(0.16, gt=0, le=1, description="lateral distance between the hips [m]")
    heel: float = Field(0.03, ge=0, le=0.2, description="heel lever behind the ankle axis, GAS insertion [m]")
    radius: float = Field(0.018, gt=0, le=0.1, description="capsule radius of the leg links [m]")
    tibia_clearance: float = Field(
        0.05,
        gt=0,
        le=0.4,
        description="the tibia's collision capsule stops this far above the ankle axis: the foot carries the load [m]",
    )
    limit_solref: tuple[Annotated[float, Field(gt=0, le=1)], Annotated[float, Field(gt=0, le=10)]] = Field(
        (0.005, 1.0), description="joint-limit stiffness (time constant, damping ratio)"
    )
    joint_range_deg: dict[
        Literal["hip", "knee", "ankle", "foot"],
        tuple[Annotated[float, Field(ge=-180, le=180)], Annotated[float, Field(ge=-180, le=180)]],
    ] = {
        "hip": (-30.0, 50.0),
        "knee": (0.0, 140.0),
        "ankle": (-50.0, 40.0),
        "foot": (-40.0, 60.0),
    }

    @field_validator("joint_range_deg")
    @classmethod
    def _ranges(cls, value: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
        """A recipe may give some joints' ranges; the others keep Table 1's. Each range must be lo < hi."""
        for joint, (lo, hi) in value.items():
            if lo >= hi:
                raise ValueError(f"{joint}: the range must be (lower, upper) with lower < upper, got ({lo}, {hi})")
        return {**cls.model_fields["joint_range_deg"].default, **value}


def _inertial(body: mujoco.MjsBody, seg: Segment, com: list[float]) -> None:
    body.explicitinertial = True
    body.mass = seg.mass
    body.ipos = com
    # Planar robot: only the pitch (y) inertia matters; the others just need to be physically valid.
    body.inertia = [seg.inertia, seg.inertia, 0.1 * seg.inertia]


class PlanarBiped(Body):
    """Builds the pelvis and both legs into the spec and declares their parts."""

    def __init__(self, config: PlanarBipedConfig) -> None:
        self.config = config

    def standing_height(self) -> float:
        """Hip height above flat ground with straight legs and flat feet."""
        c = self.config
        return c.femur.length + c.tibia.length + c.radius

    def build(self, spec: mujoco.MjSpec) -> BodyParts:
        """Add the body to `spec.worldbody`; pelvis position is set by the terrain later."""
        c = self.config
        pelvis = spec.worldbody.add_body(name="pelvis", pos=[0, 0, self.standing_height()])
        pelvis.explicitinertial = True
        pelvis.mass = c.pelvis_mass
        pelvis.inertia = [0.02, 0.02, 0.02]
        pelvis.ipos = [0, 0, 0]  # an unset (NaN) ipos would drop the inertial from the exported MJCF
        for axis, name in (([1, 0, 0], "pelvis_x"), ([0, 0, 1], "pelvis_z")):
            pelvis.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        pelvis.add_geom(
            name="pelvis",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.06, c.hip_width / 2 + 0.03, 0.04],
            pos=[0, 0, 0.05],
            contype=BODY_CONTYPE,
            conaffinity=BODY_CONAFFINITY,
            rgba=[0.35, 0.35, 0.4, 1],
        )
        mounts = Mounts(directions=dict(DIRECTIONS))
        for side in SIDES:
            mounts.sides[side] = self._leg(spec, pelvis, side)
        return BodyParts(
            root="pelvis",
            root_x="pelvis_x",
            root_z="pelvis_z",
            joints=JOINTS,
            # The paper compares its foot angle (ankle + toe joint) with the human ankle.
            angles={"hip": ("hip",), "knee": ("knee",), "ankle": ("ankle", "foot")},
            feet={side: (f"ankle_{side}", f"toe_{side}") for side in SIDES},
            mounts=mounts,
            standing_height=self.standing_height(),
        )

    def standing_pose(self, model: mujoco.MjModel, qpos: np.ndarray, slope: float) -> None:
        """Straight legs with the feet parallel to the slope: an ascending slope dorsiflexes the ankle."""
        for side in SIDES:
            qpos[model.jnt_qposadr[model.joint(f"ankle_{side}").id]] = slope

    def _joint(self, body: mujoco.MjsBody, name: str, kind: str, axis: list[float]) -> None:
        lo, hi = np.deg2rad(self.config.joint_range_deg[kind])
        body.add_joint(
            name=name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=axis,
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            range=[lo, hi],
            solref_limit=list(self.config.limit_solref),
        )

    def _capsule(self, body: mujoco.MjsBody, name: str, a: list[float], b: list[float], rgba: list[float]) -> None:
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            fromto=a + b,
            size=[self.config.radius, 0, 0],
            contype=BODY_CONTYPE,
            conaffinity=BODY_CONAFFINITY,
            rgba=rgba,
            friction=[1.0, 0.005, 0.0001],
        )

    def _leg(self, spec: mujoco.MjSpec, pelvis: mujoco.MjsBody, side: str) -> dict[str, str]:
        femur, tibia, ankle = self._segments(pelvis, side)
        mounts = self._muscle_mounts(femur, tibia, ankle, side)
        for kind in JOINTS:
            mounts[kind] = f"{kind}_{side}"
        return mounts

    def _segments(self, pelvis: mujoco.MjsBody, side: str) -> tuple[mujoco.MjsBody, ...]:
        """Femur, tibia, ankle segment and toe of one leg with their joints and collision capsules."""
        c = self.config
        y = c.hip_width / 2 * (1 if side == "l" else -1)
        color = [0.8, 0.3, 0.3, 1] if side == "r" else [0.3, 0.4, 0.8, 1]
        femur = pelvis.add_body(name=f"femur_{side}", pos=[0, y, 0])
        _inertial(femur, c.femur, [0, 0, -c.femur.length / 2])
        self._joint(femur, f"hip_{side}", "hip", FLEX)
        self._capsule(femur, f"femur_{side}", [0, 0, 0], [0, 0, -c.femur.length], color)

        tibia = femur.add_body(name=f"tibia_{side}", pos=[0, 0, -c.femur.length])
        _inertial(tibia, c.tibia, [0, 0, -c.tibia.length / 2])
        self._joint(tibia, f"knee_{side}", "knee", KNEE_FLEX)
        # Ends above the ankle: with the ankle at either limit the cap stays clear of a ground the foot stands on.
        self._capsule(tibia, f"tibia_{side}", [0, 0, 0], [0, 0, -(c.tibia.length - c.tibia_clearance)], color)

        ankle = tibia.add_body(name=f"ankle_{side}", pos=[0, 0, -c.tibia.length])
        _inertial(ankle, c.ankle, [c.ankle.length / 2, 0, 0])
        self._joint(ankle, f"ankle_{side}", "ankle", FLEX)
        # Ends one radius short of the toe joint, so the ball of the foot is the toe's end sphere alone (two
        # coincident spheres would be two contacts at one point).
        self._capsule(ankle, f"ankle_{side}", [-c.heel, 0, 0], [c.ankle.length - c.radius, 0, 0], color)

        toe = ankle.add_body(name=f"toe_{side}", pos=[c.ankle.length, 0, 0])
        _inertial(toe, c.toe, [c.toe.length / 2, 0, 0])
        self._joint(toe, f"foot_{side}", "foot", FLEX)
        self._capsule(toe, f"toe_{side}", [0, 0, 0], [c.toe.length, 0, 0], color)
        return femur, tibia, ankle

    def _muscle_mounts(
        self, femur: mujoco.MjsBody, tibia: mujoco.MjsBody, ankle: mujoco.MjsBody, side: str
    ) -> dict[str, str]:
        """The VAS and GAS origin, via, side and insertion sites and the knee's wrap cylinder."""
        c = self.config
        sites = {
            # VAS: front of the femur, over the knee, onto the tibia's front (patellar tendon).
            "vas.origin": (femur, [0.045, 0, -0.12]),
            "vas.insertion": (tibia, [0.03, 0, -0.07]),
            # Side site below and in front of the knee axis: it keeps the wire on the front-and-under side of the
            # wrap over the whole flexion range (a site straight in front flips the path at 113 degrees).
            "knee.front": (femur, [0.05, 0, -c.femur.length - 0.05]),
            # GAS: back of the femur, behind the knee, down the shin onto the heel. The heel insertion lies
            # behind the ankle axis for every ankle angle, so the wire needs no ankle wrap.
            "gas.origin": (femur, [-0.045, 0, -0.2]),
            "gas.insertion": (ankle, [-c.heel, 0, 0.0]),
            "knee.back": (femur, [-0.06, 0, -c.femur.length]),
            "gas.via": (tibia, [-0.04, 0, -0.12]),
        }
        mounts = {m: f"{m.replace('.', '_')}_{side}" for m in sites}
        for mount, (body, pos) in sites.items():
            body.add_site(name=mounts[mount], pos=pos, size=[0.006, 0, 0], rgba=[1, 1, 0, 0.6])
        # Wrap cylinder (axis along y) at the knee axis keeps the wires on their side of the knee.
        wraps = {"knee.wrap": (tibia, [0, 0, 0], KNEE_WRAP_RADIUS)}
        for mount, (body, pos, radius) in wraps.items():
            name = f"{mount.replace('.', '_')}_{side}"
            body.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                pos=pos,
                quat=[0.7071068, 0.7071068, 0, 0],
                size=[radius, 0.01, 0],
                contype=0,
                conaffinity=0,
                group=3,
                rgba=[0.9, 0.9, 0.2, 0.3],
            )
            mounts[mount] = name
        return mounts


def make_planar_biped(config: PlanarBipedConfig) -> PlanarBiped:
    """Factory registered under `planar_biped`."""
    return PlanarBiped(config)
