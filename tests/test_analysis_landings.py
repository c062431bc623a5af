"""The landing analysis on real MuJoCo episodes: the substep replay reproduces the recorded episode exactly, and
over every stride's peak 10 ms window the ground force equals the centre of mass's momentum change plus its
weight, so the figures it prints are MuJoCo's own momentum balance, not a model of it."""

from __future__ import annotations

import numpy as np
import pytest
from presets_sim import simulation, state_recipe

from embody.analysis.landings import landings, main_strikes, replay
from embody.check.open_loop import mirrored_pairs
from embody.errors import RunError

STEPS = 150


def _episode(name: str, seed: int) -> dict[str, np.ndarray]:
    """An episode of a mirrored action pair, each held 0.2 s, from the seeded (noisy) reset."""
    sim = simulation(name, ["control.terminate_on_fall=false"])
    sim.seed(seed)
    sim.reset()
    pair = mirrored_pairs(sim)[len(mirrored_pairs(sim)) // 2]
    hold = max(1, round(0.2 / sim.control_dt))
    actions, root, load = [], [], []
    for t in range(STEPS):
        a = pair[(t // hold) % 2]
        step = sim.step(a)
        actions.append(a)
        root.append(step.diagnostics["root"])
        load.append(step.diagnostics["foot_load"])
    sim.close()
    return {"action": np.array(actions), "root": np.array(root), "foot_load": np.array(load)}


@pytest.mark.parametrize("name", ["passive_walk", "torque_walk"])
def test_every_landing_window_is_the_centre_of_mass_momentum_balance(name: str) -> None:
    ep = _episode(name, seed=3)
    rec = replay(state_recipe(name, ["control.terminate_on_fall=false"]), ep["action"], ep["root"][:, 0], seed=3)
    assert len(rec.grf) == STEPS * rec.per_control
    rows = landings(rec, ep["foot_load"])
    assert rows, "the open-loop pair lands at least twice on one foot"
    for r in rows:
        assert r.window_bw > 1.0
        assert r.momentum_bw == pytest.approx(r.window_bw, rel=0.005, abs=0.01)
        assert r.peak_bw >= r.window_bw
        assert 0 < r.contact_ms <= r.stride_ms and 0 < r.contact_share <= 1
    # Over each stride the ground's impulse is the weight's plus the centre of mass's momentum change.
    starts = main_strikes(ep["foot_load"])[:-1] * rec.per_control
    for r, lo in zip(rows, starts, strict=True):
        n = round(r.stride_ms / 1000 / rec.dt)
        dv = rec.vz[lo + n] - rec.vz[lo]
        assert r.stride_impulse_bw_s == pytest.approx(n * rec.dt + dv / rec.gravity, rel=0.005, abs=1e-3)


def test_a_replay_from_another_reset_or_with_other_actions_is_refused() -> None:
    ep = _episode("passive_walk", seed=3)
    recipe = state_recipe("passive_walk", ["control.terminate_on_fall=false"])
    with pytest.raises(RunError, match="left the recorded pelvis track"):
        replay(recipe, ep["action"], ep["root"][:, 0], seed=4)
    other = ep["action"].copy()
    other[10:] = other[0]
    with pytest.raises(RunError, match="left the recorded pelvis track"):
        replay(recipe, other, ep["root"][:, 0], seed=3)
