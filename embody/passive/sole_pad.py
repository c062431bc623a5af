"""A compliant sole: each foot segment's ground-touching geoms on a sprung slide along the sole's normal.

The paper's feet are rigid links, and a rigid foot stops a landing's momentum within a few milliseconds
(docs/physics.md, the articulated drop). A pad is the heel pad or rubber sole of a real foot: a linear spring
and damper between the segment and its contact surface, which bottoms out after ``travel``. The pad's mass is
taken from the segment it hangs off, so the body's mass stays the body's own.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np
from pydantic import Field

from embody.components import SIDES, BuildContext, Component, ComponentConfig

# The MjsGeom fields a pad's geom copies from the segment's: shape, placement and contact behaviour.
_GEOM_FIELDS = (
    "type",
    "size",
    "pos",
    "quat",
    "fromto",
    "friction",
    "condim",
    "contype",
    "conaffinity",
    "solref",
    "solimp",
    "margin",
    "gap",
    "priority",
    "rgba",
)
# The pad's stop: an impedance near 1 from the first millimetre, so that it is almost rigid.
_STOP_SOLIMP = (0.99, 0.9999, 0.001, 0.5, 2.0)


class SolePadConfig(ComponentConfig):
    """One pad under each collision geom of the segments that the joint mounts move (e.g. ankle, foot)."""

    type: Literal["sole_pad"] = "sole_pad"
    mounts: list[str] = Field(min_length=1, description="joint mounts whose child segments get a pad")
    stiffness: float = Field(gt=0, le=1e7, description="per pad [N/m]")
    damping: float = Field(0.0, ge=0, le=1e4, description="per pad [N·s/m]")
    travel: float = Field(gt=0, le=0.1, description="compression at which the pad bottoms out [m]")
    # A contact's stiffness follows the effective mass it touches, so a lighter pad sinks further into the ground:
    # under random actions (embody check, passive body) 5 g pads sank up to 7.9 mm, 20 g ones 5.8, rigid feet 4.0.
    mass: float = Field(0.02, gt=0, le=1, description="each pad's share of its segment's mass [kg]")


class SolePad(Component):
    """Moves each collision geom of the mounted segments onto a child body on a sprung slide joint."""

    def __init__(self, name: str, config: SolePadConfig) -> None:
        self.name, self.config = name, config

    def build(self, ctx: BuildContext) -> None:
        """Re-hang the geoms; each keeps its name, so the foot's ground sensors read the pad's contacts."""
        for side in SIDES:
            for mount in self.config.mounts:
                joint = ctx.spec.joint(ctx.mounts.get(side, mount))
                if joint is None:
                    raise ValueError(f"mounts: '{mount}' is not a joint mount; a pad goes under a joint's segment")
                touching = [g for g in joint.parent.geoms if g.contype or g.conaffinity]
                if not touching:
                    raise ValueError(f"mounts: segment {joint.parent.name} ('{mount}') has no geom touching the ground")
                for geom in touching:
                    self._pad(ctx.spec, joint.parent, geom)

    def _pad(self, spec: mujoco.MjSpec, segment: mujoco.MjsBody, geom: mujoco.MjsGeom) -> None:
        c = self.config
        if segment.mass <= c.mass:
            raise ValueError(f"mass: {c.mass} kg is not below the mass of segment {segment.name} ({segment.mass} kg)")
        segment.mass = segment.mass - c.mass
        pad = segment.add_body(name=f"{geom.name}_{self.name}")
        pad.explicitinertial = True
        pad.mass = c.mass
        ends = np.asarray(geom.fromto)
        pad.ipos = (ends[:3] + ends[3:]) / 2 if np.isfinite(ends).all() else geom.pos  # at the geom's centre
        pad.inertia = [1e-7, 1e-7, 1e-7]
        # Compression lifts the pad into the segment (+z, the sole's normal); the upper limit is the pad bottoming
        # out. The lower one is never reached: in the air the pad's own weight stretches it by micrometres.
        pad.add_joint(
            name=pad.name,
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, 0, 1],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            range=[-c.travel, c.travel],
            stiffness=[c.stiffness, 0.0, 0.0],
            damping=[c.damping, 0.0, 0.0],
            # A constraint's give follows the effective mass it acts on, the pad's grams here: at MuJoCo's default
            # stop settings random servo torques pushed a pad 45 mm through a 20 mm travel, at these 1 mm.
            solref_limit=[2 * spec.option.timestep, 1.0],  # the stiffest stop MuJoCo integrates stably
            solimp_limit=list(_STOP_SOLIMP),
        )
        # The segment keeps its geom as its look, without collisions; the pad takes over the contact under the
        # geom's name, hidden in group 3 like the other helper geoms. (MjSpec.delete crashes on a spec that
        # holds a texture, MuJoCo 4.2.0, so the geom is not moved.)
        name = geom.name
        geom.name = f"{name}_{self.name}_look"
        copy = pad.add_geom(name=name)
        for field in _GEOM_FIELDS:
            value = getattr(geom, field)  # arrays are views of the segment's geom: copied
            setattr(copy, field, value.copy() if isinstance(value, np.ndarray) else value)
        copy.group = 3
        geom.contype, geom.conaffinity = 0, 0


def make_sole_pad(name: str, config: SolePadConfig) -> SolePad:
    """Factory registered under `sole_pad`."""
    return SolePad(name, config)
