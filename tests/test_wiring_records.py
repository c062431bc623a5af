"""Wiring of what a run records: the env's steps → the episode's replay rows, metrics and npz arrays, and the
per-run energies → the energy tables, each against the env's own rollout or hand-written table lines."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from conftest import preset

from embody.analysis import energy
from embody.analysis.summary import episode_summary
from embody.envs.torchrl import make_env
from embody.training.episode import Episode, play, run_episode

STATE = "observation={type: state}"


class Watcher:
    """An agent whose action depends on what it is shown, and that remembers what it was shown."""

    def __init__(self) -> None:
        self.seen: list[tuple[torch.Tensor, bool]] = []
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def act(self, obs: torch.Tensor, explore: bool = True) -> torch.Tensor:
        self.seen.append((obs.clone(), explore))
        return torch.nn.functional.one_hot(torch.tensor(choose(obs)), 24)


def choose(obs: torch.Tensor) -> int:
    """The Watcher's action for an observation."""
    return int(abs(float(obs.sum())) * 1e4) % 24


def _recipe():
    return preset("passive_walk", STATE, "control.episode_steps=9")


def test_an_episode_records_exactly_what_the_env_did() -> None:
    agent = Watcher()
    env = make_env(_recipe(), seed=4)
    ep = Episode()
    rows = list(play(env, agent, "observation", ep, explore=True))
    env.close()
    actions = [choose(o) for o, _ in agent.seen]
    # The same env, seed and actions, through TorchRL's own rollout.
    ref_env = make_env(_recipe(), seed=4)
    it = iter(actions)

    def policy(td):
        td["action"] = torch.nn.functional.one_hot(torch.tensor(next(it)), 24)
        return td

    ref = ref_env.rollout(100, policy=policy)
    ref_env.close()
    T = ref.shape[0]
    assert T == ep.length == 9 and agent.resets == 1
    assert ep.actions == actions and all(e is True for _, e in agent.seen[:T])
    # The agent saw each observation before acting on it: the reset one, then each step's.
    for t in range(T):
        assert torch.equal(agent.seen[t][0], ref["observation"][t])
    # Replay rows: the reset row, then (observation reached, action before it, reward on arrival, flags).
    assert len(rows) == T + 1 and rows[0].is_first and not any(r.is_first for r in rows[1:])
    assert torch.equal(rows[0].obs, ref["observation"][0]) and rows[0].action == 0 and rows[0].reward == 0.0
    for t in range(T):
        row = rows[t + 1]
        assert torch.equal(row.obs, ref["next", "observation"][t])
        assert row.action == actions[t] and row.reward == ref["next", "reward"][t].item()
        assert row.is_terminal == ref["next", "terminated"][t].item() is False
    obs, before = ep.observations()
    assert torch.equal(obs, torch.cat([ref["observation"][:1], ref["next", "observation"]]))
    assert before.tolist() == [0, *actions]
    # Reward terms and diagnostics, step by step, and their sums.
    for name in ("forward_velocity", "pelvis_height"):
        expected = ref["next", "reward_terms", name].flatten().tolist()
        assert ep.terms[name] == pytest.approx(expected)
        assert ep.term_sums()[name] == pytest.approx(sum(expected))
    for key in ("joint_angles", "root", "work_abs", "work_pos", "contacts"):
        np.testing.assert_array_equal(np.stack(ep.diags[key]), ref["next", "diagnostics", key].numpy())
    work_abs = ref["next", "diagnostics", "work_abs"].sum().item()
    work_pos = ref["next", "diagnostics", "work_pos"].sum().item()
    root = ref["next", "diagnostics", "root"][:, 0]
    summary = episode_summary(ep.arrays(0.05))  # the metrics.csv row's columns
    assert summary["return"] == pytest.approx(ep.total_return)
    assert summary["energy_kj"] == pytest.approx(work_abs / 1000)
    assert summary["positive_work_kj"] == pytest.approx(work_pos / 1000)
    assert summary["distance"] == pytest.approx(float(root[-1] - root[0]))  # first to last recorded step
    arrays = ep.arrays(0.05)
    assert arrays["dt"] == 0.05 and arrays["action"].tolist() == actions
    assert arrays["reward"].dtype == arrays["reward_terms/forward_velocity"].dtype == np.float32  # npz layout
    np.testing.assert_array_equal(arrays["reward"], ref["next", "reward"].flatten().numpy())
    np.testing.assert_array_equal(
        arrays["reward_terms/pelvis_height"], ref["next", "reward_terms", "pelvis_height"].flatten().numpy()
    )
    np.testing.assert_array_equal(arrays["work_abs"], ref["next", "diagnostics", "work_abs"].numpy())


def test_run_episode_counts_env_steps_and_passes_explore() -> None:
    agent, calls = Watcher(), []
    env = make_env(_recipe(), seed=0)
    ep = run_episode(env, agent, "observation", explore=False, on_step=lambda: calls.append(1))
    env.close()
    assert len(calls) == ep.length == 9 and all(e is False for _, e in agent.seen)
    assert ep.total_return == pytest.approx(sum(ep.rewards))


def test_play_and_run_episode_explore_by_default() -> None:
    for call in (
        lambda env, a: list(play(env, a, "observation", Episode())),
        lambda env, a: run_episode(env, a, "observation"),
    ):
        agent = Watcher()
        env = make_env(_recipe(), seed=0)
        call(env, agent)
        env.close()
        assert agent.seen and all(e is True for _, e in agent.seen)


def test_a_plain_env_records_no_extras() -> None:
    from torchrl.envs import GymEnv

    class Left:
        def reset(self) -> None:
            pass

        def act(self, obs: torch.Tensor, explore: bool = True) -> torch.Tensor:
            return torch.tensor([1, 0])

    env = GymEnv("CartPole-v1")
    env.set_seed(0)
    ep = run_episode(env, Left(), "observation")
    assert ep.terms == {} and ep.diags == {} and ep.terminated  # pushed left, the pole falls
    assert episode_summary(ep.arrays(0.02)) == {
        "distance": "",
        "energy_kj": "",
        "positive_work_kj": "",
        "return": ep.total_return,
    }


# ---------------------------------------------------------------- energy tables, line by line


def test_mean_sd() -> None:
    assert energy.mean_sd([14.0, 18.0]) == pytest.approx((16.0, math.sqrt(8.0)))  # sample sd: ((2² + 2²)/1)^½
    assert energy.mean_sd([5.0]) == (5.0, 0.0)
    assert all(math.isnan(v) for v in energy.mean_sd([]))


def test_energy_from_power_holds_each_step() -> None:
    result = energy.energy_from_power(np.array([[0.4, -0.6], [1.0, 0.2]]), 0.5)
    assert result.abs_kj == pytest.approx((0.4 + 0.6 + 1.0 + 0.2) * 0.5 / 1000)
    assert result.positive_kj == pytest.approx((0.4 + 1.0 + 0.2) * 0.5 / 1000)


def test_energy_table_lines() -> None:
    E = energy.EpisodeEnergy
    rows = [
        energy.energy_row("torque_walk", 1.5, "torque", [E(58.0, 28.0), E(66.0, 34.0)]),
        energy.energy_row("passive_run", 2.5, "passive", [E(20.0, 10.0)]),
        energy.energy_row("passive_walk", 1.5, "passive", [E(14.0, 7.0), E(18.0, 9.0)]),
        energy.energy_row("custom", 2.5, None, []),
    ]
    assert rows[0].n_runs == 2 and rows[3].n_runs == 0
    assert energy.energy_table_markdown(rows).splitlines() == [
        "| group | v_d (m/s) | model | runs | Σ\\|P\\|dt (kJ) — compared with paper | positive work (kJ) "
        "| paper Σ (kJ) |",
        "|---|---|---|---|---|---|---|",
        "| passive_walk | 1.5 | passive | 2 | 16.0 ± 2.8 | 8.0 ± 1.4 | 17.0 ± 4.7 |",
        "| torque_walk | 1.5 | torque | 2 | 62.0 ± 5.7 | 31.0 ± 4.2 | 63.6 ± 20.0 |",
        "| passive_run | 2.5 | passive | 1 | 20.0 ± 0.0 | 10.0 ± 0.0 | 16.5 ± 2.8 |",
        "| custom | 2.5 | — | 0 | — | — | — |",
        "| passive/torque ratio | 1.5 | | | 0.26 | | 0.27 |",  # 16/62 measured, 17.0/63.6 in the paper
    ]
    no_work = [
        energy.energy_row("p", 2.5, "passive", [E(1.0, 1.0)]),
        energy.energy_row("t", 2.5, "torque", [E(0, 0)]),
    ]
    assert energy.energy_table_markdown(no_work).splitlines()[-1] == "| passive/torque ratio | 2.5 | | | — | | 0.11 |"
    # A speed the paper did not run: no paper values; a ratio over less than 1 kJ of torque-model work still printed.
    other = [
        energy.energy_row("p", 3.0, "passive", [E(0.2, 0.1)]),
        energy.energy_row("t", 3.0, "torque", [E(0.5, 0)]),
    ]
    assert energy.energy_table_markdown(other).splitlines()[2:] == [
        "| p | 3 | passive | 1 | 0.2 ± 0.0 | 0.1 ± 0.0 | — |",
        "| t | 3 | torque | 1 | 0.5 ± 0.0 | 0.0 ± 0.0 | — |",
        "| passive/torque ratio | 3 | | | 0.40 | | — |",
    ]


def test_damping_share_and_table() -> None:
    work = np.array([[600.0, 400.0], [800.0, 200.0]])  # 2 kJ of actuator work
    damped = np.array([[150.0, 60.0], [50.0, 40.0]])  # 0.2 kJ in joint dampers, 0.1 kJ in wires
    share = energy.damping_share(work, damped)
    assert (share.joint_kj, share.wire_kj) == pytest.approx((0.2, 0.1))
    assert (share.joint_share, share.wire_share) == pytest.approx((0.1, 0.05))
    idle = energy.damping_share(np.zeros((2, 2)), damped)
    assert idle.joint_kj == pytest.approx(0.2) and math.isnan(idle.joint_share) and math.isnan(idle.wire_share)
    other = energy.DampingShare(0.4, 0.0, 0.5, 0.0)
    rows = [
        ("a", 2.5, "torque", [other]),
        ("abl", 1.5, None, [other]),  # an ablation: neither paper body
        ("z", 1.5, "torque", [share, other]),
        ("b", 1.5, "passive", []),
    ]
    lines = energy.damping_table_markdown(rows).splitlines()
    assert lines[2:] == [
        "| b | 1.5 | passive | 0 | — | — | nan% |",  # sorted by speed, then body (ablations last), then name
        "| z | 1.5 | torque | 2 | 0.3 ± 0.1 | 0.1 ± 0.1 | 32% |",  # shares 0.15 and 0.5
        "| abl | 1.5 | — | 1 | 0.4 ± 0.0 | 0.0 ± 0.0 | 50% |",
        "| a | 2.5 | torque | 1 | 0.4 ± 0.0 | 0.0 ± 0.0 | 50% |",
    ]
    assert lines[1] == "|---|---|---|---|---|---|---|" and lines[0].startswith("| group | v_d (m/s) | body | runs |")
