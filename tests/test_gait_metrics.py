"""Gait metrics and labels: hand-built ground records whose answers are known, and real MuJoCo episodes."""

from __future__ import annotations

import numpy as np
import pytest
from presets_sim import simulation

from embody.analysis.gait import FALL, HOP, RUN, SHUFFLE, STAND, WALK, alternation, gait_metrics
from embody.check.open_loop import mirrored_pairs, run_gait

DT, T, PERIOD = 0.05, 200, 16  # 10 s of 50 ms steps, a 0.8 s stride


def record(right: range, left: range | None, speed: float = 1.2, height: float = 0.8):
    """foot_load, flight, grf, root of a periodic gait: each foot loaded in the given steps of every stride."""
    load = np.zeros((T, 2))
    for foot, steps in enumerate([right, left]):
        if steps is not None:
            for t in range(T):
                load[t, foot] = float(t % PERIOD in steps)
    flight = (load.sum(1) == 0).astype(float)[:, None]
    grf = np.column_stack([load.sum(1), 1.5 * load.sum(1), 1.2 * (load.sum(1) > 0)])
    x = speed * DT * np.arange(T)
    root = np.column_stack([x, np.full(T, height), np.full(T, speed)])
    return load, flight, grf, root


def test_a_walk_alternates_with_double_support_and_no_flight() -> None:
    m = gait_metrics(*record(range(0, 10), range(8, 18)), DT)
    assert m.label == WALK
    assert (m.strikes_r, m.strikes_l) == (12, 12)  # 12.5 strides in 10 s; a foot down at step 0 is no strike
    assert m.alternation == 1.0 and m.flight == 0.0 and m.strike_share == 0.5
    assert m.duty_r == pytest.approx(10 / 16) and m.stride_m == pytest.approx(1.2 * 0.8)
    assert m.peak_grf_median == pytest.approx(1.2) and m.cadence == pytest.approx(24 / 10 * 60)


def test_a_run_has_flight_and_a_duty_factor_under_half() -> None:
    m = gait_metrics(*record(range(0, 5), range(8, 13), speed=2.5), DT)
    assert m.label == RUN
    assert m.flight == pytest.approx(6 / 16, abs=0.02) and m.duty_l == pytest.approx(5 / 16)


def test_a_one_legged_hop_and_a_two_footed_bound_are_hops() -> None:
    one = gait_metrics(*record(range(0, 5), None), DT)
    assert one.label == HOP and one.strikes_l == 0 and one.strike_share == 0.0
    both = gait_metrics(*record(range(0, 5), range(0, 5)), DT)
    assert both.label == HOP and both.alternation == 0.0  # both feet land in the same step, every stride


def test_tiny_alternating_steps_are_a_shuffle_and_a_low_pelvis_a_fall() -> None:
    assert gait_metrics(*record(range(0, 10), range(8, 18), speed=0.1), DT).label == SHUFFLE
    assert gait_metrics(*record(range(0, 10), range(8, 18), height=0.3), DT).label == FALL
    load, flight, grf, root = record(range(0, 16), range(0, 16), speed=0.0)  # both feet down throughout
    assert gait_metrics(load, flight, grf, root, DT).label == STAND


def test_alternation_counts_foot_switches_between_steps() -> None:
    assert alternation(np.array([0, 10, 20]), np.array([5, 15])) == 1.0
    assert alternation(np.array([0, 10]), np.array([0, 10])) == 0.0  # both feet at once: a bound
    assert alternation(np.array([0, 10, 20]), np.array([5, 10])) == pytest.approx(1 / 3)  # r l (rl) r
    assert np.isnan(alternation(np.array([3]), np.array([])))


def test_a_standing_robot_carries_its_weight_on_both_feet() -> None:
    """MuJoCo's own contact forces: with the servos idle the vertical ground force is one body weight."""
    sim = simulation("torque_walk", ["control.reset_noise=0"])
    sim.reset()
    sim.composed.actions.control = lambda action: np.zeros(sim.model.nu)  # no torque at all
    last = [sim.step(0).diagnostics for _ in range(20)][-1]
    assert last["flight"][0] == 0.0 and (last["foot_load"] == 1.0).all()
    assert last["grf"] == pytest.approx([1.0, 1.0, 1.0], abs=0.02)


def test_a_drop_records_flight_then_the_body_weight() -> None:
    sim = simulation("passive_walk", ["control.reset_noise=0"])
    sim.reset()
    z = sim.model.jnt_qposadr[sim.model.joint(sim.composed.parts.root_z).id]
    sim.data.qpos[z] += 0.05  # 5 cm up: about 100 ms of fall
    first = sim.step(4).diagnostics
    assert first["flight"][0] > 0.9 and first["foot_load"].max() < 0.1 and first["grf"][1] < 0.05
    later = [sim.step(4).diagnostics for _ in range(20)]
    assert max(d["grf"][1] for d in later) > 1.0  # the landing


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_a_real_open_loop_episode_gets_consistent_metrics(name: str) -> None:
    sim = simulation(name)
    gait = run_gait(sim, mirrored_pairs(sim)[0], 0.3, duration=3.0)
    assert gait.label in {WALK, RUN, HOP, SHUFFLE, STAND, FALL}
    assert np.isfinite([gait.distance, gait.upright, gait.energy_kj]).all()
