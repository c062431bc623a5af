"""series_elastic: the spring law read back from MuJoCo, step responses from hand arithmetic, and the recipe.

The recipe tests need the package installed (`pip install -e plugins/embody-sea`), so that embody finds it
through its entry point like any third-party plugin.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from embody_sea import SeriesElastic, SeriesElasticConfig

import embody

RECIPE = Path(__file__).resolve().parents[1] / "recipes" / "passive_sea_hip.yaml"
TAU = 18.0  # [N·m] a step of motor torque


def rig(link_inertia: float = 0.05, dt: float = 1e-4, hold: bool = False, **sea: float):
    """Two free links on hinges in zero gravity (one per side), each driven by the SEA; returns model, data, sea.

    The links are turned 90° about z, so the hinge axis (link x) is world y: the rotor must follow that frame.
    With `hold`, a joint equality keeps each output at 0, and MuJoCo's constraint force is what holding it takes.
    """
    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.timestep = dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    mounts = embody.Mounts()
    for side, y in zip(embody.SIDES, (-0.2, 0.2), strict=True):
        link = spec.worldbody.add_body(
            name=f"link_{side}", pos=[0.0, y, 1.0], quat=[math.sqrt(0.5), 0, 0, math.sqrt(0.5)]
        )
        link.explicitinertial = True
        link.mass, link.ipos, link.inertia = 1.0, [0, 0, -0.1], [link_inertia] * 3
        link.add_joint(name=f"j_{side}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[1, 0, 0], pos=[0, 0, 0.05])
        if hold:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=f"j_{side}", data=[0.0] * 12)
        mounts.sides[side] = {"hip": f"j_{side}"}
    config = SeriesElasticConfig(**({"armature": 1e-2, "stiffness": 200.0, "damping": 1.0} | sea))
    actuator = SeriesElastic("sea", config)
    names = actuator.build(embody.BuildContext(spec, mounts))
    model = spec.compile()
    assert names == ["sea_r", "sea_l"]
    return model, mujoco.MjData(model), actuator


def dofs(model: mujoco.MjModel, side: str = "r") -> tuple[int, int]:
    """(spring dof δ, output dof θ_j) of one side."""
    return model.joint(f"sea_spring_{side}").dofadr[0], model.joint(f"j_{side}").dofadr[0]


def test_rotor_sits_on_the_output_axis() -> None:
    model, data, _ = rig()
    mujoco.mj_forward(model, data)
    for side in embody.SIDES:
        spring, output = model.joint(f"sea_spring_{side}").id, model.joint(f"j_{side}").id
        np.testing.assert_allclose(data.xaxis[output], [0, 1, 0], atol=1e-12)  # link x turned 90° about z
        np.testing.assert_allclose(data.xaxis[spring], data.xaxis[output], atol=1e-12)
        np.testing.assert_allclose(data.xanchor[spring], data.xanchor[output], atol=1e-12)
    assert model.tendon_armature[model.tendon("sea_motor_r").id] == pytest.approx(1e-2)
    assert model.dof_armature[model.joint("j_r").dofadr[0]] == 0.0  # the rotor inertia is not on the output


def test_spring_and_damper_torques_in_mujoco_data() -> None:
    """Rotor at θ_m = 0.3, link at θ_j = 0.1: the spring joint reads δ = 0.2 and MuJoCo's spring gives −k·δ − b·δ̇."""
    model, data, _ = rig(stiffness=150.0, damping=2.0)
    d, j = dofs(model)
    data.qpos[model.joint("j_r").qposadr[0]] = 0.10
    data.qpos[model.joint("sea_spring_r").qposadr[0]] = 0.20
    data.qvel[j], data.qvel[d] = -1.0, 3.0  # ω_m = 2
    mujoco.mj_forward(model, data)
    assert data.ten_length[model.tendon("sea_motor_r").id] == pytest.approx(0.30)  # θ_m
    assert data.ten_velocity[model.tendon("sea_motor_r").id] == pytest.approx(2.0)
    assert data.qfrc_spring[d] == pytest.approx(-150.0 * 0.2)
    assert data.qfrc_damper[d] == pytest.approx(-2.0 * 3.0)
    assert data.qfrc_spring[j] == 0.0 and data.qfrc_damper[j] == 0.0
    left = list(dofs(model, "l"))
    assert np.all(data.qfrc_spring[left] == 0) and np.all(data.qfrc_damper[left] == 0)


def test_motor_torque_accelerates_the_rotor_only() -> None:
    """A step of motor torque does not reach the joint at once: at t = 0 only the rotor accelerates, τ/I_m."""
    model, data, _ = rig()
    d, j = dofs(model)
    data.ctrl[0] = TAU
    mujoco.mj_forward(model, data)
    assert data.qfrc_actuator[d] == pytest.approx(TAU) and data.qfrc_actuator[j] == pytest.approx(TAU)
    assert data.qacc[j] == pytest.approx(0.0, abs=1e-9)
    assert data.qacc[j] + data.qacc[d] == pytest.approx(TAU / (1e-2 + 1e-7), rel=1e-6)  # armature + the body's


def test_step_torque_reaches_a_held_output_through_the_spring() -> None:
    """Output held by a joint equality: the spring settles at δ = τ/k, and the hold must resist the full τ."""
    model, data, _ = rig(stiffness=200.0, damping=1.0, dt=1e-3, hold=True)
    d, j = dofs(model)
    data.ctrl[0] = TAU
    for _ in range(1000):  # 1 s; the spring's decay time 2·I_m/b is 20 ms
        mujoco.mj_step(model, data)
    assert data.qpos[model.joint("sea_spring_r").qposadr[0]] == pytest.approx(TAU / 200.0, rel=1e-3)
    assert -data.qfrc_spring[d] == pytest.approx(TAU, rel=1e-3)  # the spring torque on the link, k·δ
    assert data.qfrc_constraint[j] == pytest.approx(-TAU, rel=1e-2)  # what holding the output takes


def test_undamped_step_overshoots_to_twice_the_static_deflection_at_half_a_period() -> None:
    """Rotor on an undamped spring, output held: δ = τ/k·(1 − cos ωt), ω = √(k/I_m): peak 2τ/k at t = π/ω."""
    k, inertia = 200.0, 1e-2
    model, data, _ = rig(stiffness=k, damping=0.0, armature=inertia, dt=1e-5, hold=True)
    data.ctrl[0] = TAU
    omega = math.sqrt(k / (inertia + 1e-7))
    n = int(1.5 * math.pi / omega / 1e-5)
    delta = np.empty(n)
    for i in range(n):
        mujoco.mj_step(model, data)
        delta[i] = data.qpos[model.joint("sea_spring_r").qposadr[0]]
    assert delta.max() == pytest.approx(2 * TAU / k, rel=1e-2)  # the hold is a soft constraint: it gives a little
    assert (delta.argmax() + 1) * 1e-5 == pytest.approx(math.pi / omega, rel=1e-2)


def test_free_output_gains_the_motor_impulse_exactly_under_implicitfast() -> None:
    """No external torque but the motor's: I_m·ω_m + I_L·ω_j = τ·t, to rounding, at the project's 1 ms step."""
    inertia, link = 1e-2, 0.05
    model, data, _ = rig(link_inertia=link, armature=inertia, dt=1e-3)
    d, j = dofs(model)
    link_axis = link + 1.0 * 0.15**2  # com at z = −0.1, anchor at z = +0.05 in the link frame
    data.ctrl[0] = TAU
    for _ in range(200):
        mujoco.mj_step(model, data)
    momentum = (inertia + 1e-7) * (data.qvel[j] + data.qvel[d]) + link_axis * data.qvel[j]
    assert momentum == pytest.approx(TAU * data.time, rel=1e-9)
    assert data.qvel[j] > 0.5 * TAU * data.time / (inertia + link_axis)  # the output really moved


def test_a_slide_mount_is_refused() -> None:
    spec = mujoco.MjSpec()
    mounts = embody.Mounts()
    for side in embody.SIDES:
        body = spec.worldbody.add_body(name=f"b_{side}")
        body.add_joint(name=f"s_{side}", type=mujoco.mjtJoint.mjJNT_SLIDE)
        mounts.sides[side] = {"leg": f"s_{side}"}
    sea = SeriesElastic("sea", SeriesElasticConfig(mount="leg"))
    with pytest.raises(embody.UserError, match="needs a hinge mount; 'leg' is mjJNT_SLIDE"):
        sea.build(embody.BuildContext(spec, mounts))


@pytest.fixture(scope="module")
def sim():
    """The SEA-hip recipe, found through the installed entry point, with state observations."""
    from embody.recipe import load
    from embody.sim.simulation import Simulation

    simulation = Simulation(load(RECIPE, ["observation={type: state}"]))
    yield simulation
    simulation.close()


def test_recipe_extends_the_passive_model_and_moves_the_hip_motor_behind_a_spring(sim) -> None:
    recipe, model = sim.recipe, sim.model
    assert recipe.name == "passive_sea_hip"
    assert {n: a.type for n, a in recipe.actuators.items()} == {
        "vas": "pneumatic_spring",
        "gas": "pneumatic_spring",
        "hip": "series_elastic",
    }
    assert set(recipe.passive) == {"ankle_spring", "foot_spring"}
    for side in embody.SIDES:
        assert model.dof_armature[model.joint(f"hip_{side}").dofadr[0]] == 0.0  # no QDD armature on the hip
        assert model.tendon_armature[model.tendon(f"hip_motor_{side}").id] == pytest.approx(1.22e-2)
        actuator = model.actuator(f"hip_{side}")
        assert actuator.trntype[0] == mujoco.mjtTrn.mjTRN_TENDON
        assert actuator.trnid[0] == model.tendon(f"hip_motor_{side}").id
        assert model.jnt_stiffness[model.joint(f"hip_spring_{side}").id] == pytest.approx(200.0)
    assert len(sim.composed.actions) == 3 * 2 * 4


def test_action_levels_are_motor_torques_in_antiphase(sim) -> None:
    """Each action's hip levels act on the rotor against the pelvis: generalised τ on the hip and on δ alike."""
    model, data = sim.model, mujoco.MjData(sim.model)
    hip = {s: model.joint(f"hip_{s}").dofadr[0] for s in embody.SIDES}
    spring = {s: model.joint(f"hip_spring_{s}").dofadr[0] for s in embody.SIDES}
    seen = set()
    for k, row in enumerate(sim.composed.actions.rows()):
        data.ctrl[:] = sim.composed.actions.control(k)
        mujoco.mj_forward(model, data)
        for side in embody.SIDES:
            level = row[f"hip_{side}"]
            assert data.actuator_force[model.actuator(f"hip_{side}").id] == pytest.approx(level)
            assert data.qfrc_actuator[spring[side]] == pytest.approx(level)
            assert data.qfrc_actuator[hip[side]] == pytest.approx(level)
        seen.add((row["hip_r"], row["hip_l"]))
    assert seen == {(24, -24), (18, -18), (-18, 18), (-24, 24)}


def test_episodes_start_relaxed_and_run_without_nan(sim) -> None:
    model, data = sim.model, sim.data
    sim.seed(3)
    rng = np.random.default_rng(3)
    deflections = []
    for _ in range(2):
        sim.reset()  # reset noise moves the hip, and the rotor with it: the spring starts relaxed
        assert data.qpos[model.joint("hip_r").qposadr[0]] != 0.0
        for side in embody.SIDES:
            assert data.qpos[model.joint(f"hip_spring_{side}").qposadr[0]] == 0.0
        for _ in range(200):
            step = sim.step(int(rng.integers(sim.num_actions)))
            assert np.isfinite(step.observation).all() and np.isfinite(step.reward)
            deflections.append(data.qpos[model.joint("hip_spring_r").qposadr[0]])
    assert step.diagnostics["work_abs"][model.actuator("hip_r").id] > 0
    # 24 N·m on a 200 N·m/rad spring is 0.12 rad statically; the springs really flex, but stay within a few times it.
    assert 0.02 < np.max(np.abs(deflections)) < 0.5
