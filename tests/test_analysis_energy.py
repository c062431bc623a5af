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
    # Measured means 12 and 24 kJ (ratio 0.50), far from the paper's 17.0 and 63.6 (ratio 17.0 / 63.6 = 0.27), so
    # a table that printed the paper's figures in the measured columns would fail.
    passive = [energy.EpisodeEnergy(10.0, 5.0), energy.EpisodeEnergy(14.0, 7.0)]
    torque = [energy.EpisodeEnergy(20.0, 10.0), energy.EpisodeEnergy(28.0, 14.0)]
    rows = [
        energy.energy_row("passive_walk", 1.5, "passive", passive),
        energy.energy_row("torque_walk", 1.5, "torque", torque),
    ]
    assert rows[0].abs_kj == pytest.approx((12.0, np.std([10.0, 14.0], ddof=1)))
    table = energy.energy_table_markdown(rows).splitlines()
    sd = np.std([10.0, 14.0], ddof=1)  # 2.83; the torque runs' is twice it
    assert f"| passive_walk | 1.5 | passive | 2 | 12.0 ± {sd:.1f} | 6.0 ± {sd / 2:.1f} | 17.0 ± 4.7 |" in table
    assert f"| torque_walk | 1.5 | torque | 2 | 24.0 ± {2 * sd:.1f} | 12.0 ± {sd:.1f} | 63.6 ± 20.0 |" in table
    assert "| passive/torque ratio | 1.5 | | | 0.50 | | 0.27 |" in table  # measured 12 / 24, then the paper's
    assert "compared with paper" in table[0]


def test_episode_summary_matches_the_contract_columns():
    from synthetic_runs import gait_episode

    from embody.analysis.summary import episode_summary

    row = episode_summary(gait_episode(0.37, speed=2.0, power=100.0))
    assert list(row) == ["distance", "energy_kj", "positive_work_kj", "return"]
    assert row["distance"] == pytest.approx(2.0 * 499 * 0.05)
    assert row["energy_kj"] == pytest.approx(2 * 100.0 * 25 / 1000)
    assert row["return"] == pytest.approx(0.8 * 500)
