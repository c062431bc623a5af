"""The rigid drop: the body at its standing pose, every joint held rigid, released a few cm above the ground.

"Held rigid" is taken literally: the check builds a second model with one body on the root's x/z slides that
carries every collision geom of the recipe's body where it sits in the standing pose, and the body's whole mass.
Joint springs, actuators and rotor armature then play no part, so what comes back is the ground's own law,
under the recipe's physics options (timestep, integrator, the exact constraint diagonal).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from embody.sim.compose import Composed, scene
from embody.sim.contacts import body_weight, ground_contacts, normal_forces


@dataclass(frozen=True)
class Drop:
    """What a rigid drop did."""

    touchdown_speed: float  # [m/s] downward, at the first contact
    restitution: float  # the largest upward root speed after touchdown over the touchdown speed
    flights: int  # times all ground contact was lost after the first touchdown
    penetration: float  # [m] deepest contact during the drop
    settled_force: float  # [N] the ground's summed normal force at the end
    weight: float  # [N]


def rigid_copy(composed: Composed) -> tuple[mujoco.MjModel, int]:
    """A model of the composed body frozen in its standing pose on the same ground; and its root z's qpos index."""
    model, parts = composed.model, composed.parts
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_kinematics(model, data)
    spec = mujoco.MjSpec()
    scene(spec, model.opt.timestep)
    composed.terrain.build(spec)
    ground = model.geom(composed.terrain.ground).id
    root = model.body(parts.root).id
    body = spec.worldbody.add_body(name="rigid")
    body.explicitinertial = True
    body.mass = float(model.body_subtreemass[root])
    body.inertia = [1.0, 1.0, 1.0]  # the slides never rotate it
    body.ipos = data.subtree_com[root].tolist()
    for axis, name in (([1, 0, 0], "x"), ([0, 0, 1], "z")):
        body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    for g in range(model.ngeom):
        touches = model.geom_contype[g] & model.geom_conaffinity[ground] or (
            model.geom_conaffinity[g] & model.geom_contype[ground]
        )
        if g == ground or not touches or model.geom_bodyid[g] == 0:
            continue
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, data.geom_xmat[g])
        body.add_geom(
            name=model.geom(g).name,
            type=mujoco.mjtGeom(model.geom_type[g]),
            size=model.geom_size[g].tolist(),
            pos=data.geom_xpos[g].tolist(),
            quat=quat.tolist(),
            contype=int(model.geom_contype[g]),
            conaffinity=int(model.geom_conaffinity[g]),
        )
    rigid = spec.compile()
    return rigid, int(rigid.jnt_qposadr[rigid.joint("z").id])


def drop(composed: Composed, height: float = 0.03, settle_s: float = 2.0) -> Drop:
    """Release the rigid body `height` above its standing pose and follow it for `settle_s` seconds."""
    model, z = rigid_copy(composed)
    data = mujoco.MjData(model)
    data.qpos[z] = height
    ground = model.geom(composed.terrain.ground).id
    weight = body_weight(model)
    touchdown, rise, flights, depth, airborne = 0.0, 0.0, 0, 0.0, True
    for _ in range(round(settle_s / model.opt.timestep)):
        vz = float(data.qvel[z])
        mujoco.mj_step(model, data)
        contacts, _ = ground_contacts(data, ground)
        touching = bool(len(contacts)) and bool((data.contact.dist[contacts] < 0).any())
        if touching:
            depth = max(depth, float(-data.contact.dist[contacts].min()))
        if touching and airborne and not touchdown:
            touchdown = -vz
        elif not touching and not airborne and touchdown:
            flights += 1
        if touchdown:
            rise = max(rise, float(data.qvel[z]))
        airborne = not touching
    contacts, _ = ground_contacts(data, ground)
    settled = float(normal_forces(model, data, contacts).sum())
    return Drop(touchdown, rise / touchdown if touchdown else float("nan"), flights, depth, settled, weight)
