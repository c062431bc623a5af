"""One ground for every body: the terrain's absolute contact law, and random-action episodes measured at every
physics substep over all presets (the paper's four and the three ablations), with training's reset noise.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from contact_peaks import BAR, approach_speeds, peaks
from contact_survey import ALL_PRESETS, simulation, state_recipe, survey
from touchdown_energy import effective_mass, touchdowns

from embody.sim.contacts import body_weight, ground_contacts, normal_forces

STIFFNESS = 1e6  # the slope's default ground stiffness [N/m] (docs/physics.md)


def surveyed(*marks: pytest.MarkDecorator) -> list:
    """Every preset, each in its own xdist group (`--dist loadgroup`): `survey` is cached per process, so the
    tests that read one preset's survey run on one worker and pay for it once."""
    return [pytest.param(n, marks=[pytest.mark.xdist_group(f"survey:{n}"), *marks]) for n in ALL_PRESETS]


# Every preset that stands unaided: without its ankle spring the passive model folds at the ankle, and the
# spring-less back-drivable model sinks onto its knees with its free toes still rocking after 3 s.
STANDING = [
    n
    for n in ALL_PRESETS
    if n not in ("ablations/passive_no_joint_springs", "ablations/backdrivable_no_springs")
]


@pytest.mark.parametrize("name", STANDING)
def test_a_static_load_sinks_every_body_by_load_over_stiffness(name: str) -> None:
    """Standing still for 3 s: each foot contact's force over its depth is the terrain's stiffness, whatever
    the body's inertia (MuJoCo's own scale weighs the torque model's ankle 20x heavier than the passive one's).
    At rest the damper carries nothing, so the implicit law's f = k·p + c·ṗ' is k·p."""
    assert state_recipe(name).terrain.stiffness == STIFFNESS
    sim = simulation(name)
    m, d, c = sim.model, sim.data, sim.composed
    mujoco.mj_resetDataKeyframe(m, d, 0)
    for _ in range(round(3.0 / m.opt.timestep)):
        c.before_substep(d)
        mujoco.mj_step(m, d)
    force = np.zeros(6)
    loads, ratios = [], []
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, force)
        loads.append(force[0])
        if -d.contact.dist[i] > 2e-6:  # 2 µm: the stiff ground sinks ~10 µm under a foot
            ratios.append(force[0] / -d.contact.dist[i])
    weight = float(m.body_subtreemass[0]) * -m.opt.gravity[2]
    assert sum(loads) == pytest.approx(weight, rel=0.02)  # nearly at rest, on its feet
    assert len(ratios) >= 4
    assert np.allclose(ratios, STIFFNESS, rtol=0.05), np.round(ratios)


@pytest.mark.parametrize("name", surveyed())
def test_random_episodes_stay_finite_and_stable(name: str) -> None:
    s = survey(name)
    assert s.finite and s.warnings == 0


@pytest.mark.parametrize("name", surveyed())
def test_only_the_feet_touch_the_ground_while_upright(name: str) -> None:
    """While the pelvis is above 0.5 m, every ground contact is a foot geom (ankle segment, heel, toe)."""
    s = survey(name)
    assert len(s.foot_penetration) > 1000  # the feet did touch, many times
    assert s.upright_non_foot == []


# Measured on the committed contact law (1e6 N/m, 800 N·s/m, implicit, 0.5 ms substeps), 10 seeds x 500 random
# actions; see docs/physics.md. The peaks are impacts and presses in one substep: knees landing on both caps at
# once, a foot's ankle capsule and toe striking together, free toes whipping at 7-11 m/s, servos pressing a toe.
FORCE_MISS = "leg impacts and servo presses: summed ground force 90-159 x body weight in one substep, see docs"


@pytest.mark.parametrize("name", surveyed())
def test_feet_sink_at_most_10_mm(name: str) -> None:
    pen = np.asarray(survey(name).foot_penetration)
    assert pen.max() <= 0.010, f"max {pen.max() * 1000:.1f} mm"
    assert np.percentile(pen, 99) <= 0.003, f"p99 {np.percentile(pen, 99) * 1000:.2f} mm"


@pytest.mark.parametrize("name", surveyed(pytest.mark.xfail(strict=True, reason=FORCE_MISS)))
def test_peak_ground_force_is_at_most_20_body_weights(name: str) -> None:
    """The ground's whole push on the body in one substep: every ground contact's normal force, summed."""
    s = survey(name)
    assert s.peak_force <= 20 * s.weight, f"{s.peak_force / s.weight:.1f} x body weight"


def test_the_peak_split_reads_the_solver_s_own_contacts() -> None:
    """``benchmarks/contact_peaks.py``: every substep it reports is over the bar, carried by real contacts, with a
    spring part k·p of the depths the solver used; at rest (the standing pose) the split is the whole force."""
    rows = peaks("torque_walk", seeds=1, steps=150)
    sim = simulation("torque_walk")
    weight = body_weight(sim.model)
    assert len(rows) > 0 and (rows[:, 0] > BAR * weight).all()
    assert (rows[:, 1] > 0).all() and (rows[:, 2] >= 1).all() and np.isfinite(rows[:, 3]).all()
    sim.reset()
    d = sim.data
    d.ctrl[:] = 0
    for _ in range(6000):  # 3 s at rest: the damper carries nothing, so the force is k·p and nothing approaches
        mujoco.mj_step(sim.model, d)
    contacts, _ = ground_contacts(d, sim.model.geom("ground").id)
    contacts = contacts[d.contact.efc_address[contacts] >= 0]
    spring = STIFFNESS * np.maximum(0.0, -d.contact.dist[contacts])
    assert spring.sum() == pytest.approx(normal_forces(sim.model, d, contacts).sum(), rel=0.05)
    assert np.abs(approach_speeds(d, contacts)).max() < 1e-3


def test_the_touchdown_bound_reads_mujoco_s_inertia() -> None:
    """A free 2 kg ball weighs 2 kg along the ground's normal, and a 1 kg ball on a vertical slide with 0.5 kg of
    armature weighs 1.5 kg (the reflected inertia counts); every robot touchdown weighs more than nothing and at
    most the whole body, which floats."""
    xml = """<mujoco><worldbody><geom name="ground" type="plane" size="5 5 0.1"/>
      <body pos="0 0 0.1"><freejoint/><geom type="sphere" size="0.1" mass="2"/></body>
      <body pos="1 0 0.1"><joint type="slide" axis="0 0 1" armature="0.5"/>
        <geom type="sphere" size="0.1" mass="1"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    contacts, geoms = ground_contacts(d, m.geom("ground").id)
    masses = sorted(effective_mass(m, d, int(i), int(g)) for i, g in zip(contacts, geoms, strict=True))
    assert masses == pytest.approx([1.5, 2.0], rel=1e-9)
    rows = touchdowns("torque_walk", seeds=1, steps=100)
    body = simulation("torque_walk").model.body_subtreemass[0]
    assert len(rows) > 10 and (rows[:, 1] > 0).all()
    assert rows[:, 0].min() > 0 and rows[:, 0].max() <= body * 1.001


def test_the_capped_ground_screening_holds_below_its_preload_and_yields_above() -> None:
    """benchmarks/capped_ground.py's plate: a push under the preload leaves it at its stop, one over it sinks it;
    outside the block the recipe builds the fixed ground again."""
    from capped_ground import STANDING_WEIGHT, plate_ground

    with plate_ground(cap=18.0, mass=0.05, damping=20.0):
        sim = simulation("torque_walk")
    m, d = sim.model, sim.data
    plate, sink = m.body("ground_plate").id, m.jnt_qposadr[m.joint("ground_sink").id]
    normal = np.array([0.0, 0.0, 1.0])
    for share, sinks in ((0.9, False), (1.1, True)):
        mujoco.mj_resetData(m, d)
        d.qpos[:] = 0.0  # only the plate's state matters; the robot is lifted clear
        d.qpos[m.jnt_qposadr[m.joint(sim.composed.parts.root_z).id]] = 5.0
        m.opt.gravity[:] = 0.0
        d.xfrc_applied[plate, :3] = -share * 18.0 * STANDING_WEIGHT * normal
        for _ in range(200):
            mujoco.mj_step(m, d)
        depth = -float(d.qpos[sink])
        assert (depth > 5e-3) if sinks else (depth < 1e-4), f"{share} x preload: sink {depth * 1000:.3f} mm"
    fixed = simulation("torque_walk").model
    assert "ground_plate" not in [fixed.body(i).name for i in range(fixed.nbody)]
