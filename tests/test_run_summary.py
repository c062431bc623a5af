"""What `embody run` prints and draws when it ends: the random policy's return against the last greedy one's,
and the learning curve."""

from __future__ import annotations

from pathlib import Path

from embody.commands.run import learning_summary, write_learning_curve
from embody.rundir import RunDir


def _run(tmp_path: Path, evals: bool) -> RunDir:
    run = RunDir(tmp_path)
    rows = [(500 * (k + 1), k, ret) for k, ret in enumerate([-600.0, -700.0, -300.0, -100.0])]
    run.metrics.write_text("env_step,episode,return\n" + "".join(f"{s},{e},{r}\n" for s, e, r in rows))
    if evals:
        run.eval_log.write_text("env_step,episode,return,length\n1500,3,-250.0,500\n2000,4,-80.5,500\n")
    return run


def test_the_summary_compares_the_prefill_with_the_last_evaluation(tmp_path: Path) -> None:
    line = learning_summary(_run(tmp_path, evals=True), prefill_episodes=2)
    assert line is not None
    assert "random policy -650.0 (mean of the 2 prefill episodes)" in line  # (−600 − 700) / 2
    assert "greedy policy -80.5 (evaluation at env step 2000)" in line


def test_without_an_evaluation_there_is_no_summary_but_a_curve(tmp_path: Path) -> None:
    run = _run(tmp_path, evals=False)
    assert learning_summary(run, prefill_episodes=2) is None
    assert write_learning_curve(run) == run.learning_curve and run.learning_curve.stat().st_size > 1000
    assert write_learning_curve(RunDir(tmp_path / "empty")) is None  # nothing played yet: no curve
