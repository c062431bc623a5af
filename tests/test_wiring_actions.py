"""Wiring: action index → MuJoCo ctrl of each leg's actuator, against the paper's Tables 3 and 4 written out.

The paper: "the actuators of both legs are always set to move in the opposite phase". DESIGN.md's rule: the right
leg takes level i of the table's list and the left leg level n−1−i. The tables below are the paper's, in its
order; every flat action is a choice (i, j, k) of one level per actuator, the last actuator varying fastest.
The expected rows are written out here for both legs, not derived from the code, so a reversed rule (right
n−1−i, left i), a swapped leg or a reordered product fails.
"""

from __future__ import annotations

import pytest
from conftest import composed, preset

from embody.sim.simulation import Simulation

# Table 3 (passive model): f_vas [N], f_gas [N], hip tau [N·m].
TABLE_3 = {"vas": [400, 0, -400], "gas": [0, -400], "hip": [24, 18, -18, -24]}
# Table 4 (torque model): hip, knee, ankle tau [N·m].
TABLE_4 = {"hip": [753, 502, -502, -753], "knee": [502, 0, -251], "ankle": [251, 0]}

# (right, left) for each level index i of each actuator: left = level n-1-i, written out by hand.
PAIRS_3 = {
    "vas": [(400, -400), (0, 0), (-400, 400)],
    "gas": [(0, -400), (-400, 0)],
    "hip": [(24, -24), (18, -18), (-18, 18), (-24, 24)],
}
PAIRS_4 = {
    "hip": [(753, -753), (502, -502), (-502, 502), (-753, 753)],
    "knee": [(502, -251), (0, 0), (-251, 502)],
    "ankle": [(251, 0), (0, 251)],
}


def expected_rows(pairs: dict[str, list[tuple[int, int]]]) -> list[dict[str, int]]:
    """Action k = (i, j, l) in row-major order over the actuators as the table lists them."""
    (a, pa), (b, pb), (c, pc) = pairs.items()
    rows = []
    for i in range(len(pa)):
        for j in range(len(pb)):
            for k in range(len(pc)):
                rows.append(
                    {
                        f"{a}_r": pa[i][0],
                        f"{a}_l": pa[i][1],
                        f"{b}_r": pb[j][0],
                        f"{b}_l": pb[j][1],
                        f"{c}_r": pc[k][0],
                        f"{c}_l": pc[k][1],
                    }
                )
    return rows


def test_presets_carry_the_papers_levels() -> None:
    for name, table in (
        ("passive_walk", TABLE_3),
        ("passive_run", TABLE_3),
        ("torque_walk", TABLE_4),
        ("torque_run", TABLE_4),
    ):
        actuators = preset(name).actuators
        assert {k: list(actuators[k].levels) for k in table} == table, name


def test_written_out_rows_follow_the_rule() -> None:
    # The hand-written pairs are the rule itself: right = levels[i], left = levels[n-1-i].
    for table, pairs in ((TABLE_3, PAIRS_3), (TABLE_4, PAIRS_4)):
        for name, levels in table.items():
            n = len(levels)
            assert pairs[name] == [(levels[i], levels[n - 1 - i]) for i in range(n)]


@pytest.mark.parametrize("name,pairs", [("passive_walk", PAIRS_3), ("torque_walk", PAIRS_4)])
def test_every_action_drives_each_leg_as_the_tables_say(name: str, pairs: dict) -> None:
    c = composed(name)
    m, table = c.model, c.actions
    expected = expected_rows(pairs)
    assert len(table) == len(expected) == 24
    for k, row in enumerate(expected):
        ctrl = table.control(k)
        got = {f"{a}_{s}": ctrl[m.actuator(f"{a}_{s}").id] for a in pairs for s in "rl"}
        assert got == row, f"action {k}"
        printed = {key: v for key, v in table.rows()[k].items() if key != "action"}
        assert printed == row, f"printed row {k}"


@pytest.mark.parametrize("name,pairs", [("passive_walk", PAIRS_3), ("torque_walk", PAIRS_4)])
def test_the_simulation_applies_the_row_to_the_legs(name: str, pairs: dict) -> None:
    sim = Simulation(preset(name, "observation={type: state}", "control.reset_noise=0"))
    m = sim.model
    expected = expected_rows(pairs)
    for k in (0, 7, 13, 23):
        sim.reset()
        sim.step(k)
        for key, value in expected[k].items():
            assert sim.data.ctrl[m.actuator(key).id] == value, (k, key)


def test_an_actuator_without_words_describes_its_levels_as_nothing() -> None:
    # A plugin actuator may give no words; the actions command then prints the bare number.
    from embody.sim.action_table import ActuatorLevels

    assert ActuatorLevels("x", (1.0, -1.0), (0, 1)).describe(-1.0) == ""
    assert ActuatorLevels("x", (1.0, -1.0), (0, 1), ("up", "down")).describe(-1.0) == "down"
