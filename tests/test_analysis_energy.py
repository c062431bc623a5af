"""Energy over an episode from power and work arrays, and the energy table."""

import numpy as np
import pytest

from embody.analysis import energy


def test_constant_power_over_25_s_gives_25_p():
    dt, p = 0.05, 340.0
    power = np.full(500, p)  # 500 control steps of 50 ms = 25 s
    result = energy.energy_from_power(power, dt)
    assert result.abs_kj * 1000 == pytest.approx(25 * p)
    assert result.positive_kj * 1000 == pytest.approx(25 * p)


def test_negative_power_counts_in_abs_but_not_positive_work():
    power = np.stack([np.full(500, 100.0), np.full(500, -60.0)], axis=1)  # two actuators
    result = energy.energy_from_power(power, 0.05)
    assert result.abs_kj == pytest.approx(25 * 160 / 1000)
    assert result.positive_kj == pytest.approx(25 * 100 / 1000)


def test_energy_from_work_sums_steps_and_actuators():
    work_abs = np.full((500, 3), 2.0)
    result = energy.energy_from_work(work_abs, work_abs / 4)
    assert result.abs_kj == pytest.approx(3.0)
    assert result.positive_kj == pytest.approx(0.75)


def test_table_has_paper_values_and_ratio():
    passive = [energy.EpisodeEnergy(15.0, 8.0), energy.EpisodeEnergy(19.0, 9.0)]
    torque = [energy.EpisodeEnergy(60.0, 30.0), energy.EpisodeEnergy(68.0, 34.0)]
    rows = [energy.energy_row("passive_walk", 1.5, "passive", passive),
            energy.energy_row("torque_walk", 1.5, "torque", torque)]
    assert rows[0].abs_kj == pytest.approx((17.0, np.std([15.0, 19.0], ddof=1)))
    table = energy.energy_table_markdown(rows)
    assert "17.0 ± 4.7" in table and "63.6 ± 20.0" in table
    assert f"| {17.0 / 64.0:.2f} |" in table
    assert "compared with paper" in table


def test_episode_summary_matches_the_contract_columns():
    from synthetic_runs import gait_episode

    from embody.analysis.summary import episode_summary

    row = episode_summary(gait_episode(0.37, speed=2.0, power=100.0))
    assert list(row) == ["distance", "energy_kj", "positive_work_kj", "return"]
    assert row["distance"] == pytest.approx(2.0 * 499 * 0.05)
    assert row["energy_kj"] == pytest.approx(2 * 100.0 * 25 / 1000)
    assert row["return"] == pytest.approx(0.8 * 500)
