"""The results page's rows: mean ± sd over seeds, walking seeds counted by every bar, the comparison's bars."""

from __future__ import annotations

from embody.analysis.results import (
    BARS,
    SeedRow,
    ablation_conclusion,
    beside_paper,
    comparison_bars,
    model_free_beside,
    seed_table,
)

WALKING = {
    **BARS,
    "return": 300.0,
    "distance_m": 30.0,
    "upright": 1.0,
    "energy_kj": 20.0,
    "positive_work_kj": 10.0,
    "cot": 0.3,
    "strikes_r": 30.0,
    "strikes_l": 30.0,
    "flight": 0.0,
    "grf_median": 1.3,
    "grf_p99": 2.0,
    "multiplier": 0.5,
    "train_min": 90.0,
}


def row(body: str, seed: int, label: str = "walk", **values: float) -> SeedRow:
    return SeedRow(body, seed, {**WALKING, **values}, label)


def test_a_hop_or_a_short_walk_is_not_a_walking_seed() -> None:
    assert row("torque", 0).walks()
    assert not row("torque", 0, label="hop").walks()  # whatever its return
    assert not row("torque", 0, distance_m=9.9).walks()
    assert not row("torque", 0, alternation=0.79).walks()


def test_the_table_has_each_seed_and_the_mean_and_sd() -> None:
    rows = [row("passive", 0, energy_kj=10.0), row("passive", 1, energy_kj=14.0, label="hop")]
    text = seed_table(rows)
    assert "| passive | 0 | walk | 300.0 | 30.0 |" in text and "| passive | 1 | hop |" in text
    assert "| **passive** | mean ± sd of 2 | 1/2 walk or run |" in text and "| 12.00 ± 2.83 |" in text
    one = seed_table([row("torque", 0, label="hop")])
    assert "| **torque** | 1 seed, no sd | 0/1 walk or run | 300.0 | 30.0 |" in one and "±" not in one


def test_the_bars_fail_where_the_paper_s_comparison_would() -> None:
    rows = [row("passive", s, energy_kj=17.0) for s in range(3)] + [row("torque", s, energy_kj=64.0) for s in range(3)]
    bars = comparison_bars(rows)
    assert "passive: 3 of 3 seeds walk or run by every bar (pass" in bars[0]
    assert bars[-1].startswith("- energy ratio passive / torque of the seed means: 0.27") and bars[-1].endswith("pass")
    equal = comparison_bars([row("passive", 0, energy_kj=50.0), row("torque", 0, energy_kj=50.0, label="hop")])
    assert "torque: 0 of 1 seeds walk or run" in equal[1] and "MISS" in equal[1]
    assert equal[-1].startswith("- energy ratio passive / torque of the seed means: 1.00") and "MISS" in equal[-1]
    assert "MISS" in comparison_bars([row("passive", 0, grf_median=3.0)])[1]


def test_the_ablation_conclusion_is_computed_from_the_seed_means_and_names_the_gaits() -> None:
    walk = [row("passive", 0, energy_kj=20.0), row("passive", 1, energy_kj=10.0), row("torque", 0, energy_kj=55.0)]
    grid = [row("servo hip", 0, energy_kj=25.0), row("no springs", 0, energy_kj=45.0, label="hop")]
    text = ablation_conclusion(walk, grid, springs_only="servo hip", backdrivable_only="no springs")
    assert text.count(". ") == 1 and text.endswith(".")  # two sentences
    assert "(servo hip) spends 25.0 kJ" in text and "15.0 kJ (0.30, walk) for the passive model" in text
    # a 40 kJ saving: the springs alone (servo hip, 25 kJ) keep 30 of it (75 %), back-drivability alone 10 (25 %)
    assert "40.0 kJ saving over the torque model, the springs alone keep 75 % (walk) and back-drivability" in text
    assert "alone keeps 25 % (hop), so on these seeds the springs carry more of it" in text
    assert text.endswith("; no springs hopped, which is not a walking figure.")
    waiting = ablation_conclusion(walk, grid[:1], springs_only="servo hip", backdrivable_only="no springs")
    assert waiting == "The grid's conclusion waits for: no springs."


def test_an_ablation_that_did_not_learn_to_move_says_nothing_on_energy() -> None:
    walk = [row("passive", 0, energy_kj=15.0), row("torque", 0, energy_kj=55.0)]
    fell = row("servo hip", 0, energy_kj=3.0, cot=float("nan"), label="fall")  # little energy: it lies down
    ran = row("no springs", 0, energy_kj=10.0, label="run")  # below the passive model: more than all the saving
    text = ablation_conclusion(walk, [fell, ran], springs_only="servo hip", backdrivable_only="no springs")
    assert "(servo hip) spends 3.0 kJ per episode (cost of transport —, fall)" in text
    assert "back-drivability alone keeps 112 % (run), while the springs alone (servo hip: fall) did not" in text
    assert text.endswith("so on these seeds only back-drivability lets the body move at all.")
    table = seed_table([fell])
    assert "nan" not in table and table.count("| — |") == 2  # the seed's cost of transport and its mean
    still = row("no springs", 0, energy_kj=2.0, label="stand")
    text = ablation_conclusion(walk, [fell, still], springs_only="servo hip", backdrivable_only="no springs")
    assert text.endswith(
        "Neither the springs alone (servo hip: fall) nor back-drivability alone (no springs: stand) learned to "
        "move, so the grid says nothing yet on energy."
    )


def test_the_model_free_baseline_is_put_beside_dreamer_per_body() -> None:
    walk = [row("passive", 0, label="run"), row("torque", 0, label="hop", train_min=60.0)]
    ppo = [row("torque", 0, label="fall", train_min=20.0, **{"return": -500.0})]
    lines = model_free_beside(walk, ppo, 100_000, 200_000)
    assert lines == [
        "- torque: DreamerV2 300.0 (hop) in 100,000 env steps and 60 min; PPO -500.0 (fall) in 200,000 env steps "
        "and 20 min."
    ]


def test_a_shaped_recipe_is_put_beside_the_paper_body_it_extends() -> None:
    walk = [row("torque", 0, label="hop", alternation=0.02, grf_median=22.0), row("passive", 0, label="run")]
    shaped = [row("torque, impact penalty", 0, label="walk", alternation=0.9, grf_median=2.1, energy_kj=30.0)]
    lines = beside_paper(walk, shaped, {"torque, impact penalty": "torque"}, "the paper's reward")
    assert lines == [
        "- torque, impact penalty: walk, alternation 0.90, peak vGRF median 2.1 BW, 30.0 kJ; the paper's reward on "
        "the same body: hop, alternation 0.02, peak vGRF median 22.0 BW, 20.0 kJ."
    ]
    assert beside_paper(walk, [], {"torque, impact penalty": "torque"}, "the paper's reward") == []  # none trained
