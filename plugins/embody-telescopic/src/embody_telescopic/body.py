"""A planar biped on telescopic legs: a torso on x/z slides, and per side a hip hinge and a leg slide.

Each leg is a tube (the thigh) hinged at the hip, with a rod (the shank) sliding in it and a ball foot at its end,
the classic spring-loaded inverted pendulum leg when a spring sits on the slide. The joints differ from the
paper's biped in kind and number: `hip` (hinge, flexion +, as in the gait data) and `leg` (slide, [m],
extension +: the leg gets longer). There is no knee, ankle or toe, and no pelvis: the root is the `torso`.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np
from pydantic import Field

import embody

# Geom groups: the body collides with the ground (contype 1), never with itself (contype 2 & conaffinity 1 = 0).
BODY_CONTYPE, BODY_CONAFFINITY = 2, 1
FLEX = [0.0, -1.0, 0.0]  # + turns the foot forward (+x): hip flexion
JOINTS = ("hip", "leg")


class Link(embody.ComponentConfig):
    """One link: length, mass, and pitch inertia about its centre of mass."""

    length: float = Field(gt=0)
    mass: float = Field(gt=0)
    inertia: float = Field(gt=0)


class TelescopicBipedConfig(embody.ComponentConfig):
    """Parameters of `telescopic_biped`: the torso and thigh of the paper's Table 1, a light shank with a ball foot."""

    type: Literal["telescopic_biped"] = "telescopic_biped"
    torso_mass: float = Field(2.77, gt=0)
    thigh: Link = Link(length=0.40, mass=1.4, inertia=1.1e-2)
    shank: Link = Link(length=0.45, mass=0.30, inertia=5.0e-3)
    foot_radius: float = Field(0.03, gt=0, description="ball foot [m]")
    hip_width: float = Field(0.16, gt=0, description="lateral distance between the hips [m]")
    hip_range_deg: tuple[float, float] = (-60.0, 100.0)
    leg_range: tuple[float, float] = Field(
        (-0.15, 0.05), description="leg slide travel [m] about the standing length (− shortens)"
    )
    limit_solref: tuple[float, float] = Field((0.005, 1.0), description="end-stop (time constant, damping ratio)")


def _inertial(body: mujoco.MjsBody, link: Link, com: list[float]) -> None:
    body.explicitinertial = True
    body.mass = link.mass
    body.ipos = com
    body.inertia = [link.inertia, link.inertia, 0.1 * link.inertia]  # planar: only pitch matters


class TelescopicBiped(embody.Body):
    """Builds the torso and both telescopic legs and declares their parts."""

    def __init__(self, config: TelescopicBipedConfig) -> None:
        self.config = config

    def standing_height(self) -> float:
        """Hip height above flat ground with vertical legs at their standing length, before the spring sags."""
        c = self.config
        return c.thigh.length + c.shank.length + c.foot_radius

    def build(self, spec: mujoco.MjSpec) -> embody.BodyParts:
        """Add the torso and legs to `spec.worldbody`; the core sets the torso's height on the terrain."""
        c = self.config
        torso = spec.worldbody.add_body(name="torso", pos=[0, 0, self.standing_height()])
        torso.explicitinertial = True
        torso.mass, torso.inertia, torso.ipos = c.torso_mass, [0.02, 0.02, 0.02], [0, 0, 0]
        for axis, name in (([1, 0, 0], "torso_x"), ([0, 0, 1], "torso_z")):
            torso.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        torso.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[0.05, c.hip_width / 2 + 0.03, 0],
            quat=[0.7071068, 0.7071068, 0, 0],
            pos=[0, 0, 0.02],
            contype=BODY_CONTYPE,
            conaffinity=BODY_CONAFFINITY,
            rgba=[0.35, 0.35, 0.4, 1],
        )
        mounts = embody.Mounts({side: self._leg(torso, side) for side in embody.SIDES})
        return embody.BodyParts(
            root="torso",
            root_x="torso_x",
            root_z="torso_z",
            joints=JOINTS,
            angles={"hip": ("hip",)},  # the only angle a telescopic leg shares with the human gait data
            feet={side: (f"foot_{side}",) for side in embody.SIDES},
            mounts=mounts,
            standing_height=self.standing_height(),
        )

    def standing_pose(self, model: mujoco.MjModel, qpos: np.ndarray, slope: float) -> None:
        """Vertical legs at their standing length on any slope: a ball foot needs no ankle to meet the ground."""
        for side in embody.SIDES:
            for kind in JOINTS:
                qpos[model.jnt_qposadr[model.joint(f"{kind}_{side}").id]] = 0.0

    def _leg(self, torso: mujoco.MjsBody, side: str) -> dict[str, str]:
        c = self.config
        y = c.hip_width / 2 * (1 if side == "l" else -1)
        color = [0.8, 0.3, 0.3, 1] if side == "r" else [0.3, 0.4, 0.8, 1]
        thigh = torso.add_body(name=f"thigh_{side}", pos=[0, y, 0])
        _inertial(thigh, c.thigh, [0, 0, -c.thigh.length / 2])
        lo, hi = np.deg2rad(c.hip_range_deg)
        thigh.add_joint(
            name=f"hip_{side}",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=FLEX,
            range=[lo, hi],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            solref_limit=list(c.limit_solref),
        )
        self._geom(thigh, mujoco.mjtGeom.mjGEOM_CAPSULE, [0.025], color, fromto=[0, 0, 0, 0, 0, -c.thigh.length])

        shank = thigh.add_body(name=f"shank_{side}", pos=[0, 0, -c.thigh.length])
        _inertial(shank, c.shank, [0, 0, -c.shank.length / 2])
        shank.add_joint(
            name=f"leg_{side}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, 0, -1],
            range=list(c.leg_range),
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            solref_limit=list(c.limit_solref),
        )
        # The rod starts inside the tube, so that it still shows at full extension.
        rod = [0, 0, -c.leg_range[1] + 0.1, 0, 0, -c.shank.length]
        self._geom(shank, mujoco.mjtGeom.mjGEOM_CAPSULE, [0.012], [0.6, 0.6, 0.6, 1], fromto=rod)
        self._geom(
            shank,
            mujoco.mjtGeom.mjGEOM_SPHERE,
            [c.foot_radius],
            color,
            name=f"foot_{side}",
            pos=[0, 0, -c.shank.length],
        )
        shank.add_site(name=f"foot_{side}", pos=[0, 0, -c.shank.length], size=[0.006, 0, 0])
        return {"hip": f"hip_{side}", "leg": f"leg_{side}", "foot": f"foot_{side}"}

    @staticmethod
    def _geom(body: mujoco.MjsBody, kind: mujoco.mjtGeom, size: list[float], rgba: list[float], **where) -> None:
        body.add_geom(
            type=kind,
            size=[*size, 0, 0][:3],
            rgba=rgba,
            contype=BODY_CONTYPE,
            conaffinity=BODY_CONAFFINITY,
            friction=[1.0, 0.005, 0.0001],
            **where,
        )
