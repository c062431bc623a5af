"""The passive model's spring-wires (VAS, GAS): continuous paths, bounded moment arms, a wire that is slack
transmits nothing, a taut one k·stretch + c·stretch-rate but never a push, and the piston stroke lets every
pull of Table 3 reach the wire.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest
from conftest import composed
from presets_sim import simulation

from embody.actuators.pneumatic_spring import PneumaticSpring
from embody.check.survey import random_substeps

K = {"vas": 8000.0, "gas": 3000.0}  # Table 2 [N/m]
C = 100.0  # Table 2 [N·s/m], both wires
# The joints each wire crosses, and the moment-arm bounds docs/physics.md gives [m]: the VAS wraps the knee's
# 35 mm cylinder; the GAS runs behind the knee (arm growing with flexion) and onto the 30 mm heel.
ARMS = {
    ("vas", "knee"): (0.030, 0.040),
    ("gas", "knee"): (0.035, 0.135),
    ("gas", "ankle"): (0.015, 0.032),
}
STEP = np.deg2rad(1.0)


def _dense_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    jac = np.zeros((m.ntendon, m.nv))
    mujoco.mju_sparse2dense(jac, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
    return jac


def _grid(muscle: str) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Wire length and moment arms over the crossed joints' whole range in 1° steps (others standing)."""
    m = composed("passive_walk").model
    d = mujoco.MjData(m)
    joints = [j for (w, j) in ARMS if w == muscle]
    axes = [np.arange(*m.jnt_range[m.joint(f"{j}_r").id], STEP) for j in joints]
    t = m.tendon(f"{muscle}_wire_r").id
    mujoco.mj_resetDataKeyframe(m, d, 0)
    lengths = np.zeros([len(a) for a in axes])
    arms = np.zeros([*lengths.shape, len(joints)])
    for idx in itertools.product(*(range(len(a)) for a in axes)):
        for j, a, i in zip(joints, axes, idx, strict=True):
            d.qpos[m.jnt_qposadr[m.joint(f"{j}_r").id]] = a[i]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_tendon(m, d)
        lengths[idx] = d.ten_length[t]
        jac = _dense_jacobian(m, d)[t]
        arms[idx] = [abs(jac[m.jnt_dofadr[m.joint(f"{j}_r").id]]) for j in joints]
    return lengths, arms, joints


@pytest.mark.parametrize("muscle", ["vas", "gas"])
def test_wire_length_is_continuous_over_the_joint_range(muscle: str) -> None:
    lengths, arms, joints = _grid(muscle)
    for axis, joint in enumerate(joints):
        lo, hi = ARMS[muscle, joint]
        assert arms[..., axis].min() >= lo and arms[..., axis].max() <= hi, (joint, arms[..., axis].min())
        # No step along any one joint larger than the largest moment arm times the step, plus 1 mm.
        steps = np.abs(np.diff(lengths, axis=axis))
        assert steps.max() <= hi * STEP + 1e-3, f"{muscle} jumps {steps.max() * 1000:.1f} mm along {joint}"


def test_wire_length_is_continuous_in_random_rollouts() -> None:
    c = composed("passive_walk")
    m = c.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    wires = [m.tendon(f"{w}_wire_{s}").id for w in ("vas", "gas") for s in "rl"]
    worst = 0.0
    for _ in range(2):
        mujoco.mj_resetDataKeyframe(m, d, 0)
        mujoco.mj_forward(m, d)
        for _ in range(200):
            d.ctrl[:] = c.actions.control(int(rng.integers(len(c.actions))))
            for _ in range(round(0.05 / m.opt.timestep)):  # one control step
                before, qvel = d.ten_length[wires].copy(), d.qvel.copy()
                c.before_substep(d)
                mujoco.mj_step(m, d)
                # A continuous length changes by at most |dL/dq|·|dq| summed over the dofs, in one substep.
                bound = np.abs(_dense_jacobian(m, d)[wires]) @ np.abs(qvel) * m.opt.timestep
                worst = max(worst, float(np.max(np.abs(d.ten_length[wires] - before) - 2 * bound)))
    assert worst < 1e-3, f"a wire's length jumped {worst * 1000:.1f} mm more than its joints moved it"


def _wire_force(m: mujoco.MjModel, d: mujoco.MjData, muscle: str) -> float:
    """The wire's pull [N] from MuJoCo's passive forces on the piston (whose own velocity is kept at 0)."""
    t, dof = m.tendon(f"{muscle}_wire_r").id, m.jnt_dofadr[m.joint(f"{muscle}_piston_r").id]
    assert d.qvel[dof] == 0.0  # so the cylinder's own damping adds nothing
    tension = (d.qfrc_spring[dof] + d.qfrc_damper[dof]) / _dense_jacobian(m, d)[t, dof]
    return float(-tension)  # MuJoCo's tendon force is negative when it pulls


def _state(name: str, overrides: tuple[str, ...], knee: float, knee_rate: float, piston: float = 0.0):
    c = composed(name, *overrides)
    m = c.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.qpos[m.jnt_qposadr[m.joint("knee_r").id]] = knee
    d.qvel[m.jnt_dofadr[m.joint("knee_r").id]] = knee_rate
    for muscle in ("vas", "gas"):
        d.qpos[m.jnt_qposadr[m.joint(f"{muscle}_piston_r").id]] = piston
    mujoco.mj_forward(m, d)
    c.before_substep(d)  # the model's own damping switch, as every substep runs it
    mujoco.mj_forward(m, d)
    return m, d


@pytest.mark.parametrize(
    "muscle,overrides,knee,rate",
    [
        ("gas", (), 0.4, -2.0),  # knee flexed: the GAS path is ~17 mm short, and lengthening at speed
        ("gas", (), 0.4, 2.0),
        ("vas", ("actuators.vas.slack=0.01",), 0.0, 3.0),  # standing 10 mm short of its rest length
    ],
)
def test_a_slack_wire_transmits_nothing(muscle: str, overrides: tuple[str, ...], knee: float, rate: float) -> None:
    m, d = _state("passive_walk", overrides, knee, rate)
    t = m.tendon(f"{muscle}_wire_r").id
    assert d.ten_length[t] <= m.tendon_lengthspring[t, 1] - 1e-3  # slack by 1 mm or more
    assert abs(d.ten_velocity[t]) > 0.02  # the damper would otherwise pull
    assert _wire_force(m, d, muscle) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize(
    "muscle,knee,rate,piston",
    [
        ("vas", 0.5, 1.0, -0.03),
        ("vas", 0.3, -0.5, -0.03),
        ("gas", 0.0, -0.5, -0.03),
        ("gas", 0.0, -3.0, -0.001),  # 1 mm taut, lengthening: MuJoCo 4.1's cable law would halve the damper
    ],
)
def test_a_taut_wire_is_a_spring_and_damper(muscle: str, knee: float, rate: float, piston: float) -> None:
    m, d = _state("passive_walk", (), knee, rate, piston=piston)
    t = m.tendon(f"{muscle}_wire_r").id
    stretch = d.ten_length[t] - m.tendon_lengthspring[t, 1]
    assert stretch > 0.0005
    expected = K[muscle] * stretch + C * d.ten_velocity[t]
    assert expected > 0
    assert _wire_force(m, d, muscle) == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize("rate", [1.0, -1.0])
def test_a_spring_less_wire_is_a_damper_that_only_pulls(rate: float) -> None:
    m, d = _state("passive_walk", ("actuators.vas.stiffness=0",), 0.5, rate, piston=-0.03)
    speed = d.ten_velocity[m.tendon("vas_wire_r").id]
    assert abs(speed) > 0.02 and (speed > 0) == (rate > 0)  # knee flexion lengthens the VAS
    assert _wire_force(m, d, "vas") == pytest.approx(max(0.0, C * speed), rel=0.01, abs=1e-6)


@pytest.mark.parametrize("muscle,level", [("vas", -400.0), ("gas", -400.0), ("vas", 0.0), ("vas", 400.0)])
def test_each_pull_of_table3_reaches_the_wire_with_the_joints_held(muscle: str, level: float) -> None:
    """From the standing pose, with every body joint held, the piston settles where the wire carries the pull;
    a wire cannot push, so 0 and +400 leave it at its rest length and it carries nothing."""
    c = composed("passive_walk")
    m = c.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    pistons = [m.jnt_qposadr[m.joint(f"{w}_piston_{s}").id] for w in ("vas", "gas") for s in "rl"]
    held = np.setdiff1d(np.arange(m.nq), pistons)  # every dof is a 1-dof joint here, so qpos and qvel align
    pose = d.qpos[held].copy()
    d.ctrl[m.actuator(f"{muscle}_r").id] = level
    for _ in range(round(2.0 / m.opt.timestep)):
        c.before_substep(d)
        mujoco.mj_step(m, d)
        d.qpos[held], d.qvel[held] = pose, 0.0
    mujoco.mj_forward(m, d)
    t = m.tendon(f"{muscle}_wire_r").id
    stretch = max(0.0, d.ten_length[t] - m.tendon_lengthspring[t, 1])
    force = K[muscle] * stretch + (C * d.ten_velocity[t] if stretch > 0 else 0.0)
    assert force == pytest.approx(max(0.0, -level), rel=0.02, abs=1.0)
    piston = m.joint(f"{muscle}_piston_r")
    lo = m.jnt_range[piston.id][0]
    assert d.qpos[m.jnt_qposadr[piston.id]] > lo + 0.005  # held by the wire, not by the end stop


def wire_pulls(name: str, episodes: int, steps: int) -> tuple[float, float]:
    """Over the taut wire-substeps of random-action episodes: the least k·x + c·v with the configured damping c
    (negative: the plain law would push) and the least pull MuJoCo applied with the damping the model set [N]."""
    sim = simulation(name)
    m, d = sim.model, sim.data
    muscles = [c for c in sim.composed.components if isinstance(c, PneumaticSpring)]
    wires = [m.tendon(t).id for muscle in muscles for t in muscle.tendon_names()]
    c = np.array([muscle.config.damping for muscle in muscles for _ in muscle.tendon_names()])
    k, rest = m.tendon_stiffness[wires], m.tendon_lengthspring[wires, 1]
    least_law = least_applied = np.inf
    for _ in random_substeps(sim, episodes, steps):
        stretch, speed = d.ten_length[wires] - rest, d.ten_velocity[wires]  # the substep's own forward pass
        taut = stretch > 0
        if taut.any():
            least_law = min(least_law, float((k * stretch + c * speed)[taut].min()))
            least_applied = min(least_applied, float((k * stretch + m.tendon_damping[wires] * speed)[taut].min()))
    return least_law, least_applied


@pytest.mark.parametrize("name", ["passive_walk", "ablations/passive_no_joint_springs"])
def test_a_wire_never_pushes_in_random_rollouts(name: str) -> None:
    """A taut wire that shortens faster than its spring follows would push with k·x + c·v < 0; the damping
    switch caps the damper so the pull MuJoCo applies stays at or above zero."""
    least_law, least_applied = wire_pulls(name, episodes=2, steps=100)
    assert least_law < -50.0  # the rollouts do reach the case
    # What is left comes from the switch reading the last forward pass's Jacobian: 1 % of Table 3's 400 N pull.
    assert least_applied > -4.0, f"a wire pushed with {-least_applied:.1f} N"
