"""`embody analyze --world-model`: the discount head and the predictions scored on a replay."""

from __future__ import annotations

import torch
from dreamer_fixtures import agent, synthetic_replay

from embody.analysis.world_model_fit import AHEAD, auc, fit_table, world_model_fit


def test_auc_by_hand() -> None:
    label = torch.tensor([True, True, False, False])
    assert auc(torch.tensor([4.0, 3.0, 2.0, 1.0]), label) == 1.0  # every positive above every negative
    assert auc(torch.tensor([1.0, 2.0, 3.0, 4.0]), label) == 0.0
    assert auc(torch.tensor([2.0, 2.0, 2.0, 2.0]), label) == 0.5  # all ties count half
    assert auc(torch.tensor([4.0, 1.0, 2.0, 0.0]), label) == 0.75  # 3 of the 4 pairs ordered


def test_fit_of_a_replay_of_eight_episodes() -> None:
    ag = agent(False, seed=0)
    replay = synthetic_replay(False, episodes=8, length=30)  # each episode ends terminally on its 30th row
    rows = replay.buffer.storage[: len(replay)]
    fit = world_model_fit(ag.world_model, rows, ag.num_actions, length=30)
    assert (fit.rows, fit.terminal) == (240, 8)
    assert 0 < fit.continuation_terminal < 1 and 0 < fit.continuation_other < 1
    assert 0 <= fit.terminal_auc <= 1
    assert len(fit.relative_rmse) == 1 + len(AHEAD) and all(e.shape == (5,) for e in fit.relative_rmse)
    table = fit_table("run", fit).splitlines()
    assert table[0] == "run: 240 replay rows, 8 terminal"
    assert table[2].startswith("ĉ on terminal rows: mean ") and "ROC AUC 0." in table[2]
    assert len([line for line in table if line.startswith("| ") and line[2].isdigit()]) == 5  # a row per dimension
    assert "| mean of 5 |" in fit_table("run", fit, max_dims=4)  # images: the mean over their pixels


def test_predictions_need_a_slice_without_a_reset() -> None:
    ag = agent(False, seed=0)
    rows = synthetic_replay(False, episodes=4, length=20).buffer.storage[:80]
    fit = world_model_fit(ag.world_model, rows, ag.num_actions, length=40)  # every slice spans two episodes
    assert fit.relative_rmse == [] and "no prediction scored" in fit_table("run", fit)
    assert fit.terminal == 4
