"""Limit-cycle stability: return maps with known multipliers, the touchdown section, the cost of transport, and a
real MuJoCo episode through the whole chain."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from presets_sim import simulation
from synthetic_runs import make_run

from embody.analysis.gait import foot_strikes
from embody.analysis.stability import (
    cost_of_transport,
    episode_sections,
    gait_state,
    return_map,
    section_foot,
    touchdown_sections,
)


def test_a_linear_map_gives_its_eigenvalues() -> None:
    """x ↦ A·x + b with A = P·diag(0.5, −0.3, 0.8)·P⁻¹, iterated with small noise from many starting points
    around its fixed point (I − A)⁻¹·b."""
    rng = np.random.default_rng(0)
    p = np.array([[1.0, 0.4, -0.2], [0.3, 1.0, 0.5], [-0.1, 0.6, 1.0]])
    a = p @ np.diag([0.5, -0.3, 0.8]) @ np.linalg.inv(p)
    b = np.array([1.0, -2.0, 0.5])
    fixed = np.linalg.solve(np.eye(3) - a, b)
    runs = []
    for _ in range(20):
        x = [fixed + rng.normal(0.0, 1.0, 3)]
        for _ in range(15):
            x.append(a @ x[-1] + b + rng.normal(0.0, 1e-3, 3))
        runs.append(np.array(x))
    found = return_map(runs, transient=0)
    assert found.dimension == 3 and found.sections == 20 * 16
    assert found.fixed_point == pytest.approx(fixed, abs=0.1)
    for got, want in zip(np.sort(found.multipliers.real), [-0.3, 0.5, 0.8], strict=True):
        assert got == pytest.approx(want, rel=0.05)
    assert np.abs(found.multipliers.imag).max() < 1e-2
    assert found.max_multiplier == pytest.approx(0.8, rel=0.05) and found.stable


def test_an_unstable_map_is_not_stable() -> None:
    """One eigenvalue 1.2: the cycle diverges along it, and the verdict says so."""
    rng = np.random.default_rng(1)
    a = np.diag([1.2, 0.4])
    runs = []
    for _ in range(10):
        x = [rng.normal(0.0, 0.1, 2)]
        for _ in range(8):
            x.append(a @ x[-1] + rng.normal(0.0, 1e-4, 2))
        runs.append(np.array(x))
    found = return_map(runs, transient=0)
    assert found.max_multiplier == pytest.approx(1.2, rel=0.05) and not found.stable


def test_a_low_dimensional_map_inside_many_coordinates_is_fitted_in_its_components() -> None:
    """A 2-D map seen through 20 coordinates, with fewer pairs than coordinates: PCA keeps the 2 that vary."""
    rng = np.random.default_rng(2)
    embed = rng.normal(size=(20, 2))
    a = np.array([[0.6, 0.3], [-0.2, 0.5]])
    y = [np.array([1.0, -1.0])]
    for _ in range(14):
        y.append(a @ y[-1])
    points = np.array(y) @ embed.T + 3.0
    found = return_map([points], transient=0)
    assert found.dimension == 2
    want = np.abs(np.linalg.eigvals(a))
    assert np.abs(found.multipliers) == pytest.approx(want, rel=0.05)


def _forced_oscillator(start: np.ndarray, zeta: float, omega: float, period: float, cycles: int) -> np.ndarray:
    """(x, ẋ) at t = kT of ẍ + 2ζωẋ + ω²x = cos(2πt/T), by RK4 with 400 steps a period."""

    def accel(t: float, s: np.ndarray) -> np.ndarray:
        return np.array([s[1], np.cos(2 * np.pi * t / period) - 2 * zeta * omega * s[1] - omega**2 * s[0]])

    h, s, t, out = period / 400, start.astype(float), 0.0, [start.astype(float)]
    for _ in range(cycles):
        for _ in range(400):
            k1 = accel(t, s)
            k2 = accel(t + h / 2, s + h / 2 * k1)
            k3 = accel(t + h / 2, s + h / 2 * k2)
            k4 = accel(t + h, s + h * k3)
            s, t = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
        out.append(s)
    return np.array(out)


def test_a_forced_damped_oscillator_contracts_by_exp_minus_zeta_omega_t() -> None:
    """Sections once per forcing period T after kicks of different sizes: |multiplier| = exp(−ζωT) (hand value
    0.665 for ζ = 0.05, ω = 2π rad/s, T = 1.3 s), a complex pair since the oscillator rings."""
    zeta, omega, period = 0.05, 2 * np.pi, 1.3
    kicks = [np.array([0.0, v]) for v in (-1.5, -0.5, 0.7, 2.0)] + [np.array([0.3, 0.0])]
    runs = [_forced_oscillator(k, zeta, omega, period, 12) for k in kicks]
    found = return_map(runs, transient=0)
    assert found.dimension == 2
    assert np.abs(found.multipliers) == pytest.approx([np.exp(-zeta * omega * period)] * 2, rel=0.05)
    assert np.abs(found.multipliers.imag).min() > 0.1


def test_too_few_sections_give_no_multipliers() -> None:
    found = return_map([np.arange(12.0).reshape(6, 2)], transient=2)  # 4 sections, 3 pairs
    assert found.sections == 4 and found.dimension == 0 and found.multipliers.size == 0
    assert np.isnan(found.max_multiplier) and not found.stable


def test_the_section_is_interpolated_back_to_touchdown() -> None:
    """Angles 0, 1, 3 rad at steps 0–2 (dt 0.5 s) and a strike at step 2 loaded for 1/4 of it: the foot landed
    3/4 of the way through the step, at angle 1 + 0.75·2 = 2.5 and rate 2 + 0.75·(4 − 2) = 3.5 rad/s."""
    angles = np.array([[0.0], [1.0], [3.0]])
    root = np.array([[0.0, 0.9, 1.0], [0.5, 0.8, 1.2], [1.0, 0.7, 1.4]])
    state = gait_state(angles, root, 0.5)
    assert np.isnan(state[0, 3]) and state[2].tolist() == [0.7, 1.4, 3.0, 4.0]
    point = touchdown_sections(state, np.array([2]), np.array([0.0, 0.0, 0.25]))
    assert point.shape == (1, 4) and point[0].tolist() == pytest.approx([0.725, 1.35, 2.5, 3.5])


def test_cost_of_transport_on_known_numbers() -> None:
    assert cost_of_transport(15_000.0, 40.0, 37.425) == pytest.approx(15_000 / (40 * 9.81 * 37.425))
    assert cost_of_transport(981.0, 10.0, 5.0) == pytest.approx(2.0)
    assert np.isnan(cost_of_transport(100.0, 10.0, 0.0)) and np.isnan(cost_of_transport(100.0, 10.0, -1.0))


def test_an_open_loop_passive_gait_has_finite_multipliers_and_a_sane_fixed_point() -> None:
    """10 s of the passive body alternating a mirrored action pair (0.3 s holds), recorded as an episode."""
    sim = simulation("passive_walk", ["control.reset_noise=0", "control.terminate_on_fall=false"])
    try:
        sim.reset()
        steps = [sim.step((1, 22)[(t // 6) % 2]).diagnostics for t in range(200)]
        n_joints = sim.diagnostic_shapes()["joint_angles"]
    finally:
        sim.close()
    episode = {k: np.stack([s[k] for s in steps]) for k in ("joint_angles", "root", "foot_load")}
    sections = episode_sections(episode, sim.control_dt)
    assert len(sections) == len(foot_strikes(episode["foot_load"][:, section_foot(episode["foot_load"])] > 0)) >= 8
    found = return_map([sections])
    assert 1 <= found.dimension <= found.sections // 2 and np.isfinite(found.multipliers).all()
    height, speed, angles = found.fixed_point[0], found.fixed_point[1], found.fixed_point[2 : 2 + n_joints]
    assert 0.3 < height < 1.2 and 0.0 < speed < 3.0
    assert (np.abs(angles) < np.pi).all()


def test_the_benchmark_prints_each_episode_and_the_pooled_multipliers(tmp_path: Path) -> None:
    """A synthetic run whose eval cycles are perturbed with multiplier 0.5 (see synthetic_runs.gait_episode)."""
    run = make_run(
        tmp_path,
        "torque",
        1.5,
        1,
        period=0.45,
        energy_w=1200.0,
        n_episodes=3,
        media=False,
        one_foot=True,
        stride_decay=0.5,
    )
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "limit_cycle_stability.py"
    out = subprocess.run(
        [sys.executable, str(script), str(run)], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    lines = out.splitlines()
    assert lines[0].endswith("(torque_walk): 2 level-ground eval episodes")
    assert lines[6] == "  sections at the right foot's touchdowns (the foot that strikes more)"  # the synthetic hop's
    assert [line.split()[0] for line in lines[2:5]] == ["ep000", "ep001", "all"]
    _, sections, dim, largest, stable, cot = lines[4].split()
    assert (sections, dim, stable, cot) == ("106", "1", "yes", "4.086")  # 60 kJ / (40 kg · 9.81 · 37.425 m)
    assert float(largest) == pytest.approx(0.5, abs=0.15)
    assert lines[5].startswith("  multipliers (all): +0.")


def test_a_gait_that_hops_on_the_left_foot_is_sectioned_at_its_touchdowns() -> None:
    """The section foot is the one that strikes more: a left-foot hop (the torque model's learned gait) still
    has a return map, and a walk keeps the right foot."""
    steps = np.arange(200)
    hop = np.zeros((200, 2))
    hop[:, 1] = (steps % 10) < 4  # the left foot lands every 10 steps; the right never does
    assert section_foot(hop) == 1
    assert section_foot(np.stack([hop[:, 1], hop[:, 1]], axis=1)) == 0  # a tie: the right
    # pooled episodes share one foot, the one with more strikes in all: 19 left + 0 against 0 + 9 right
    fewer = np.zeros((200, 2))
    fewer[:100, 0] = hop[:100, 1]
    assert section_foot(fewer) == 0 and section_foot(hop, fewer) == 1
    rng = np.random.default_rng(0)
    angles = np.sin(2 * np.pi * steps / 10)[:, None] * np.ones(8) + 0.01 * rng.standard_normal((200, 8))
    root = np.stack([0.05 * steps, 0.8 + 0.01 * rng.standard_normal(200), np.full(200, 1.0)], axis=1)
    episode = {"joint_angles": angles, "root": root, "foot_load": hop}
    assert len(episode_sections(episode, 0.05)) == len(foot_strikes(hop[:, 1] > 0)) == 19
    assert len(episode_sections(episode, 0.05, foot=0)) == 0
