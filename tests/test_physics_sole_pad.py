"""The sole pad (embody.passive.sole_pad) on the real paper bodies: each foot segment's contact on a sprung slide,
the body's mass unchanged, the feet's ground sensors reading the pads, the standing weight carried by the springs,
and a landing that the pads soften, where the rigid feet stop the whole touchdown within 10 ms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from presets_sim import simulation

from embody.check.articulated_drop import articulated_drops
from embody.check.survey import random_substeps
from embody.errors import RecipeError

SOLE = "passive.sole={type: sole_pad, mounts: [ankle, foot], stiffness: 5000, damping: 20, travel: 0.02}"
PADS = [f"{segment}_{side}_sole" for side in ("r", "l") for segment in ("ankle", "toe")]


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_each_foot_contact_rides_on_a_pad_and_the_mass_is_the_bodys(name: str) -> None:
    rigid, padded = simulation(name), simulation(name, [SOLE])
    m = padded.model
    for pad in PADS:
        joint = m.joint(pad)
        assert joint.type[0] == mujoco.mjtJoint.mjJNT_SLIDE and m.jnt_stiffness[joint.id] == 5000
        geom = m.geom(pad.removesuffix("_sole"))  # the foot geom the gait record reads, now on the pad body
        assert m.body(int(geom.bodyid[0])).name == pad and m.geom_contype[geom.id] > 0
        look = m.geom(f"{pad}_look")  # the segment's own geom stays as its shape, without contacts
        assert m.geom_contype[look.id] == 0 and m.geom_conaffinity[look.id] == 0
    assert m.nq == rigid.model.nq + 4
    assert m.body_mass.sum() == pytest.approx(rigid.model.body_mass.sum(), abs=1e-9)


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_the_pads_springs_carry_the_standing_weight(name: str) -> None:
    sim = simulation(name, [SOLE, "control.reset_noise=0"])
    sim.reset()
    for _ in range(20):  # 1 s with every actuator off: the springs settle under the body
        step = sim.hold(np.zeros(sim.model.nu))
    m, d = sim.model, sim.data
    spring = sum(5000 * d.qpos[m.joint(p).qposadr[0]] for p in PADS)
    weight = m.body_mass.sum() * 9.81
    assert spring == pytest.approx(weight, rel=0.05)  # the pads' compression holds the body up
    assert step.diagnostics["grf"][0] == pytest.approx(1.0, abs=0.05)  # and the feet's sensors read its weight
    assert all(0.0 < d.qpos[m.joint(p).qposadr[0]] < 0.02 for p in PADS)  # compressed, not bottomed out


def test_the_pads_soften_a_landing_that_rigid_feet_stop_within_10_ms() -> None:
    rigid = articulated_drops(simulation("passive_walk", ["control.reset_noise=0"]), [0.01])[0]
    padded = articulated_drops(simulation("passive_walk", [SOLE, "control.reset_noise=0"]), [0.01])[0]
    assert rigid.stopped > 0.95 and padded.stopped < 0.6, (rigid, padded)
    assert padded.peak_bw < 0.7 * rigid.peak_bw


def test_the_stop_holds_under_random_servo_torques() -> None:
    """The servo body's random actions land at hundreds of body weights; the pads bottom out at their travel."""
    sim = simulation("torque_walk", [SOLE])
    adr = [sim.model.joint(p).qposadr[0] for p in PADS]
    deepest = max(float(sim.data.qpos[adr].max()) for _ in random_substeps(sim, 2, 200))
    assert 0.015 < deepest < 0.0215  # the random landings reach the stop, and go at most 1.5 mm past it


@pytest.mark.parametrize(
    ("sets", "message"),
    [
        (["passive.sole.mass=0.1"], r"passive\.sole\.mass: 0\.1 kg is not below the mass of segment ankle_r"),
        (["passive.sole.mounts=[vas.origin]"], r"passive\.sole\.mounts: 'vas\.origin' is not a joint mount"),
        (["passive.sole.mounts=[ankel]"], r"passive\.sole\.mounts\[0\]: .*did you mean 'ankle'"),
    ],
)
def test_a_pad_the_body_cannot_take_is_a_recipe_error(sets: list[str], message: str) -> None:
    with pytest.raises(RecipeError, match=message):
        simulation("passive_walk", [SOLE, *sets])
