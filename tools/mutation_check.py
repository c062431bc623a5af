"""Put each of issue 14's six hand-made bugs into a copy of the tree and check that the test suite catches it.

    python tools/mutation_check.py            # the relevant tests for each bug (about 1–2 min per bug on 2 cores)
    python tools/mutation_check.py --full     # the whole default suite against every bug (slow: ~6 × the suite)
    python tools/mutation_check.py --bug kl_balance_at_call_site

For each bug the script copies the working tree (tracked and untracked, not ignored, files) to a temporary
directory, replaces one exact piece of source text (the replacement must match exactly once, or the bug is
reported as "patch does not apply": the code moved and this script needs updating), and runs pytest there with
``PYTHONPATH`` pointing at the copy. A bug is *caught* when pytest fails. The unpatched copy is run first with
the same tests: they must pass, or nothing can be concluded.

The default runs, for each bug, the test files that exercise the patched module (the wiring tests plus that
module's own unit tests) rather than the whole suite. The reason is time: the default suite takes several
minutes on the shared 2-core machine, six times over; ``-x`` stops at the first failure either way, and
``--full`` runs the whole default suite to show that the subset is not hiding anything.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from worktree import copy_worktree

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Bug:
    """One hand-made bug: in ``path``, ``old`` (exactly once) becomes ``new``."""

    name: str
    what: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


BUGS = [
    Bug(
        "kl_balance_at_call_site",
        "WorldModel.loss passes 1 − kl_balance (0.2 instead of 0.8) to the balanced KL",
        "embody/agents/dreamerv2/world_model.py",
        "kl_balance_loss(post_logits, prior_logits, cfg.kl_balance, cfg.kl_free)",
        "kl_balance_loss(post_logits, prior_logits, 1 - cfg.kl_balance, cfg.kl_free)",
        ("tests/test_wiring_learner.py", "tests/test_dreamer_model.py"),
    ),
    Bug(
        "slow_targets_misaligned",
        "Behavior.loss builds its λ-return targets from slow[:-1] instead of slow[1:]",
        "embody/agents/dreamerv2/behavior.py",
        "lambda_return(reward, slow[1:], disc, cfg.discount_lambda)",
        "lambda_return(reward, slow[:-1], disc, cfg.discount_lambda)",
        ("tests/test_wiring_learner.py", "tests/test_dreamer_model.py"),
    ),
    Bug(
        "truncation_is_terminal",
        "an episode that ends by the time limit is recorded as terminal (is_terminal on truncation)",
        "embody/training/episode.py",
        'ep.terminated = bool(nxt.get("terminated", nxt["done"]).any())',
        'ep.terminated = bool(nxt["done"].any())',
        ("tests/test_wiring_learner.py", "tests/test_train_replay.py"),
    ),
    Bug(
        "resume_skips_agent",
        "a resume restores the replay, counters and RNG but not the agent's weights and optimisers",
        "embody/training/checkpoint.py",
        '            agent.load_state_dict(state["agent"])\n            try:',
        "            try:",
        ("tests/test_wiring_learner.py", "tests/test_dreamer_model.py"),
    ),
    Bug(
        "antiphase_reversed",
        "the antiphase rule reversed: right leg level n−1−i, left leg level i",
        "embody/sim/action_table.py",
        "return levels[i], levels[len(levels) - 1 - i]",
        "return levels[len(levels) - 1 - i], levels[i]",
        ("tests/test_wiring_actions.py", "tests/test_actions.py"),
    ),
    Bug(
        "reward_wrong_time_step",
        "the simulation's ẋ for the reward divides by the physics step instead of the 50 ms control step",
        "embody/sim/simulation.py",
        "xdot=(x - x0) / self.control_dt",
        "xdot=(x - x0) / dt",
        ("tests/test_wiring_reward.py", "tests/test_rewards.py"),
    ),
]


def apply(tree: Path, bug: Bug) -> str | None:
    """Apply ``bug`` in ``tree``; an error message if its text is not found exactly once."""
    file = tree / bug.path
    text = file.read_text()
    n = text.count(bug.old)
    if n != 1:
        return f"patch does not apply: {bug.old!r} occurs {n} times in {bug.path}"
    file.write_text(text.replace(bug.old, bug.new))
    return None


def run_tests(tree: Path, tests: list[str], workers: int) -> tuple[int, float, str]:
    """pytest in ``tree`` on ``tests`` → (exit code, seconds, last lines of output)."""
    env = {
        **os.environ,
        "PYTHONPATH": str(tree),
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        "OMP_NUM_THREADS": "1",
    }
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests]
    if workers > 1:
        cmd += ["-n", str(workers)]
    t0 = time.time()
    out = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    tail = "\n".join((out.stdout + out.stderr).strip().splitlines()[-6:])
    return out.returncode, time.time() - t0, tail


def check_imports_from(tree: Path) -> None:
    """The copy's tests must import the copy's embody, not an installed one."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    where = subprocess.run(
        [sys.executable, "-c", "import embody; print(embody.__file__)"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    if not Path(where).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"the copy imports embody from {where}, not from {tree}: fix PYTHONPATH")


def main() -> int:
    """Run every (or one) bug; exit 1 if any is not caught or does not apply."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--full", action="store_true", help="run the whole default suite for every bug")
    parser.add_argument("--bug", action="append", choices=[b.name for b in BUGS], help="only these bugs")
    parser.add_argument("-n", "--workers", type=int, default=1, help="pytest-xdist workers (default 1)")
    args = parser.parse_args()
    bugs = [b for b in BUGS if not args.bug or b.name in args.bug]
    results = []
    with tempfile.TemporaryDirectory(prefix="embody-mutation-") as tmp:
        clean = Path(tmp) / "clean"
        copy_worktree(clean)
        check_imports_from(clean)
        tests = sorted({t for b in bugs for t in b.tests}) if not args.full else []
        code, secs, tail = run_tests(clean, tests, args.workers)
        print(f"baseline (no bug): {'pass' if code == 0 else 'FAIL'} in {secs:.0f} s", flush=True)
        if code != 0:
            print(tail)
            return 2
        for bug in bugs:
            tree = Path(tmp) / bug.name
            shutil.copytree(clean, tree)
            error = apply(tree, bug)
            if error:
                results.append((bug, "does not apply", 0.0))
                print(f"{bug.name}: {error}", flush=True)
                continue
            code, secs, tail = run_tests(tree, [] if args.full else list(bug.tests), args.workers)
            verdict = "caught" if code == 1 else "not caught" if code == 0 else f"error (pytest exit {code})"
            results.append((bug, verdict, secs))
            first_failure = next((ln for ln in tail.splitlines() if ln.startswith("FAILED")), "")
            print(f"{bug.name}: {verdict} in {secs:.0f} s  {first_failure}", flush=True)
            shutil.rmtree(tree, ignore_errors=True)
    print("\n| bug | what | result |\n|---|---|---|")
    for bug, verdict, _ in results:
        print(f"| {bug.name} | {bug.what} | {verdict} |")
    return 0 if all(v == "caught" for _, v, _ in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
