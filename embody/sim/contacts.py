"""The ground's contacts in MuJoCo's data: which geoms touch the ground, and how hard it pushes each one."""

from __future__ import annotations

import mujoco
import numpy as np


def ground_contacts(data: mujoco.MjData, ground: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the contacts between the ground geom and another geom, and that other geom of each."""
    n, contact = data.ncon, data.contact  # each `data.contact` builds a new view: take it once
    g1, g2 = contact.geom1[:n], contact.geom2[:n]
    on_ground = np.flatnonzero((g1 == ground) | (g2 == ground))
    return on_ground, np.where(g1[on_ground] == ground, g2[on_ground], g1[on_ground])


def normal_forces(model: mujoco.MjModel, data: mujoco.MjData, contacts: np.ndarray) -> np.ndarray:
    """Normal force of each listed contact, in its contact frame (MuJoCo's own ``mj_contactForce``) [N]."""
    out, wrench, rows = np.zeros(len(contacts)), np.zeros(6), data.contact.efc_address
    for j, i in enumerate(contacts):
        if rows[i] >= 0:  # a contact in its margin gap has no constraint row
            mujoco.mj_contactForce(model, data, int(i), wrench)
            out[j] = wrench[0]
    return out


def vertical_forces(
    model: mujoco.MjModel, data: mujoco.MjData, ground: int, side_of_geom: np.ndarray, sides: int
) -> tuple[np.ndarray, float]:
    """The ground's vertical (world z) push on each side's feet and on the whole body in this state [N].

    `side_of_geom` maps a geom id to its foot's side index, or -1 for a geom that is not a foot. MuJoCo's contact
    normal points from geom1 to geom2, so the ground pushes its partner along +normal when it is geom1."""
    feet, total = np.zeros(sides), 0.0
    n, contact = data.ncon, data.contact
    if n == 0:
        return feet, total
    g1, g2, rows, frames = contact.geom1[:n], contact.geom2[:n], contact.efc_address[:n], contact.frame[:n]
    wrench = np.zeros(6)
    for i in np.flatnonzero(((g1 == ground) | (g2 == ground)) & (rows >= 0)):
        mujoco.mj_contactForce(model, data, int(i), wrench)
        fz = float(wrench[:3] @ frames[i, 2::3]) * (1.0 if g1[i] == ground else -1.0)
        total += fz
        side = side_of_geom[g2[i] if g1[i] == ground else g1[i]]
        if side >= 0:
            feet[side] += fz
    return feet, total


def body_weight(model: mujoco.MjModel) -> float:
    """The whole model's weight [N]."""
    return float(model.body_subtreemass[0]) * -float(model.opt.gravity[2])
