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


def body_weight(model: mujoco.MjModel) -> float:
    """The whole model's weight [N]."""
    return float(model.body_subtreemass[0]) * -float(model.opt.gravity[2])
