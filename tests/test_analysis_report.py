"""End to end: fabricated passive and torque runs through `embody analyze`, checking every figure and table."""

import numpy as np
import pytest
from matplotlib.image import imread
from synthetic_runs import make_run

from embody.cli import main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TABLE_HEADERS = [
    "| group | model | v_d (m/s) | runs |",
    "| group | model | runs | recurrence, first episodes | recurrence, final episodes |",
    "| group | model | v_d (m/s) | runs | period (s) | cycles | distance (m) | paper (s) |",
    "| group | gait | joint | source |",
    "compared with paper",
    "| group | model | slope (deg) | trials | distance (m) |",
]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    passive = make_run(root, "passive", 1.5, seed=0, period=0.37, energy_w=300.0)
    torque = make_run(
        root,
        "torque",
        1.5,
        seed=1,
        period=0.45,
        energy_w=1200.0,
        loss_tags=("loss/reconstruction", "loss/reward", "train/actor_loss"),
        slope_speed={-5: 0.4, -3: 0.9, 0: 1.5, 3: 1.1},
        one_foot=True,
        stride_decay=0.5,
    )
    out = root / "report"
    assert main(["analyze", str(passive), str(torque), "-o", str(out)]) == 0
    return out


def _section(markdown: str, title: str) -> list[str]:
    """The lines of one `## title` section of the report."""
    return markdown.split(f"## {title}\n")[1].split("\n## ")[0].splitlines()


def _assert_valid_png(path):
    assert path.read_bytes()[:8] == PNG_SIGNATURE, path.name
    pixels = imread(path)
    assert pixels.ndim == 3 and min(pixels.shape[:2]) > 100, path.name
    assert pixels[..., :3].std() > 0.02, f"{path.name} is blank"


def test_every_figure_is_a_valid_non_blank_png(report):
    expected = [
        "learning_curves",
        "world_model_losses",
        "limit_cycles",
        "gait_passive_walk",
        "gait_torque_walk",
        "slopes_1.5",
        "snapshots_passive_walk",
        "snapshots_torque_walk",
        "openloop_passive_walk",
        "openloop_torque_walk",
    ]
    for name in expected:
        _assert_valid_png(report / f"{name}.png")
    assert (report / "openloop_passive_walk.mp4").stat().st_size > 1000
    markdown = (report / "report.md").read_text()
    for png in report.glob("*.png"):
        assert f"]({png.name})" in markdown, f"{png.name} not linked"


def test_report_holds_every_table_and_the_numbers(report):
    markdown = (report / "report.md").read_text()
    for header in TABLE_HEADERS:
        assert header in markdown
    # 2 actuators × 300 W × 25 s = 15.0 kJ and 2 × 1200 W × 25 s = 60.0 kJ, beside the paper's 17.0 and 63.6
    # (chosen unlike the paper's, so a column that printed the paper's numbers could not pass for measured).
    assert "| passive_walk | 1.5 | passive | 1 | 15.0 ± 0.0 | 7.5 ± 0.0 | 17.0 ± 4.7 |" in markdown
    assert "| torque_walk | 1.5 | torque | 1 | 60.0 ± 0.0 | 30.0 ± 0.0 | 63.6 ± 20.0 |" in markdown
    assert "| passive/torque ratio | 1.5 | | | 0.25 | | 0.27 |" in markdown  # 15/60 measured, 17.0/63.6 paper
    # 500 steps × 50 ms / 0.37 s: 67 strikes, 66 cycles; 1.5 m/s × 24.95 s = 37.4 m.
    assert "| passive_walk | passive | 1.5 | 1 | 0.370 ± 0.000 | 66.0 ± 0.0 | 37.4 ± 0.0 | 0.37 |" in markdown
    assert "| torque_walk | torque | -5 | 1 | 9.98 ± 0.00 |" in markdown  # 0.4 m/s × 24.95 s
    assert "| passive_walk | walking | hip | **none: not compared**" in markdown
    assert "torque_walk: no TensorBoard scalar for the kl loss" in markdown
    assert "passive_walk: no TensorBoard scalar" not in markdown
    assert "PeerJ 2017;5:e3298" in markdown and "PeerJ 2018;6:e4640" in markdown
    assert "<table" in (report / "report.html").read_text()


def test_the_gait_labels_name_the_walk_and_the_hop(report):
    """Each run's level-ground eval episodes labelled from their gait record, with the rule written out."""
    markdown = (report / "report.md").read_text()
    assert "## Gait labels" in markdown and "hop: one foot makes under 30 % of the strikes" in markdown
    rows = {
        line.split("|")[1].strip(): line.split("|")[3].strip()
        for line in _section(markdown, "Gait labels")
        if line.startswith(("| passive_walk | seed0 |", "| torque_walk | seed1 |"))
    }
    assert rows == {"passive_walk": "walk", "torque_walk": "hop"}


def test_the_stability_table_finds_the_perturbed_cycle_and_the_cost_of_transport(report):
    """The torque run's eval angles are offset by δ_k = 0.5·δ_{k−1} + noise each 0.45 s cycle (9 control steps, so
    the section's phase never drifts): one varying direction, multiplier 0.5. Sections: 55 right-foot strikes in
    25 s less the 2 of the transient, in 2 episodes. CoT = 2 × 1200 W × 25 s / (40 kg × 9.81 × 37.425 m) = 4.09
    (passive, 300 W: 1.02)."""
    markdown = (report / "report.md").read_text()
    lines = _section(markdown, "Limit-cycle stability")
    assert "| group | run | sections | dimension | max \\|multiplier\\| | stable | cost of transport |" in lines
    rows = {
        line.split("|")[1].strip(): [c.strip() for c in line.split("|")[3:-1]]
        for line in lines
        if line.startswith(("| passive_walk | seed0 |", "| torque_walk | seed1 |"))
    }
    sections, dimension, largest, stable, cot = rows["torque_walk"]
    assert (sections, dimension, stable, cot) == ("106", "1", "yes", "4.09 ± 0.00")
    assert float(largest) == pytest.approx(0.5, abs=0.15)
    assert rows["passive_walk"][0] == "130" and rows["passive_walk"][-1] == "1.02 ± 0.00"
    assert "<td>max &#124;multiplier&#124;</td><td>stable</td>" in (report / "report.html").read_text()


def test_final_episodes_recur_more_than_the_first(report):
    markdown = (report / "report.md").read_text()
    row = next(line for line in markdown.splitlines() if line.startswith("| passive_walk | passive | 1 |"))
    first, final = (float(cell.split("±")[0]) for cell in row.strip("|").split("|")[3:5])
    assert final > 3 * first


def test_run_without_eval_and_with_user_reference(tmp_path):
    run = make_run(tmp_path, "passive", 1.5, seed=0, period=0.37, energy_w=340.0, n_episodes=4, media=False)
    for folder in (run / "eval").iterdir():
        if folder.is_dir():
            for f in folder.iterdir():
                f.unlink()
            folder.rmdir()
    ref = tmp_path / "walking_hip.csv"
    rows = "\n".join(f"{p},{20 * np.cos(np.pi * p / 50):.3f},4.0" for p in range(101))
    ref.write_text("# lab data\ncycle_pct,hip_mean,hip_std\n" + rows + "\n")
    out = tmp_path / "report"
    assert main(["analyze", str(tmp_path / "passive_walk"), "-o", str(out), "--human-reference", f"walking={ref}"]) == 0
    markdown = (out / "report.md").read_text()
    assert f"| passive_walk | walking | hip | {ref} |" in markdown
    assert "| passive_walk | walking | knee | **none: not compared**" in markdown
    assert "passive_walk: no eval/slope*/ episodes, no slope analysis" in markdown
    assert "mean of its last 3 training episodes in metrics.csv" in markdown
    _assert_valid_png(out / "gait_passive_walk.png")


def test_a_directory_that_is_not_a_run_is_a_user_error(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert main(["analyze", str(tmp_path / "empty"), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "not a run directory" in err and "\n" not in err
