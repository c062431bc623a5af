"""The paper's comparison from the shipped state presets: both walkers, several seeds, gaits labelled.

For each seed, one `embody sweep` of presets/state/passive_walk.yaml and torque_walk.yaml (local executor, one
job per core), then `embody eval` on level ground and the paper's slopes, then `embody analyze` over every run
into docs/results/walking/ (the paper's figures: learning-curve bands, UMAP limit cycles, frame strips, joint
angles against human data, slopes, energy). docs/results/walking.md gets the table: one row per seed, mean ± sd
per body, and the issue's bars. The running presets follow with their own seeds, then the decoupled ablations
(presets/state/ablations/ and the SEA-hip recipe of plugins/embody-sea, which must be installed:
`pip install -e plugins/embody-sea`), compared with the paper's two bodies in two sentences written from the
numbers, then the model-free baseline (presets/baselines/: PPO on both paper bodies, at its own budget,
--ppo-steps) beside DreamerV2 with env steps and wall time, then the labelled shaping ablation: both bodies
with the impact penalty, then the flight penalty, then the support balance, of plugins/embody-impact-penalty
(`pip install -e plugins/embody-impact-penalty`), never the paper's result, beside each body under the paper's
reward, and last both bodies on compliant sole pads (presets/state/ablations/*_sole_pad.yaml). Nothing but
the budget, the seed and the output folder is passed to `embody run`: what trains is what the presets say.

Rerunning the same command resumes: finished runs are skipped, an interrupted one resumes from its checkpoint,
and the page is rewritten after every sweep (a seed's batch of `--jobs` runs), so partial results are there as
soon as a batch finishes.

    python benchmarks/walk_from_state.py [--seeds 0 1 2] [--running-seeds 0 1] [--ablation-seeds 0] [--jobs 2]
        [--ppo-seeds 0] [--shaping-seeds 0] [--sole-seeds 0]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from functools import cache
from pathlib import Path

from embody.analysis.gait import FALL, LABEL_RULE, STAND
from embody.analysis.joint_speeds import joint_speed_table
from embody.analysis.landings import landing_line
from embody.analysis.results import (
    SeedRow,
    ablation_conclusion,
    beside_paper,
    comparison_bars,
    model_free_beside,
    seed_row,
    seed_table,
)
from embody.check.diagnostic_sim import diagnostic_simulation
from embody.check.swing import Swing, hung_swing
from embody.recipe_source import read_raw
from embody.registry import registry
from embody.rundir import RunDir
from embody.sweep.benchmark import (
    EVAL_EPISODES,
    analyze,
    benchmark_env,
    cpu_name,
    evaluate_once,
    evaluated,
    preset_run,
    sweep_command,
)

ROOT = Path(__file__).resolve().parents[1]
WALK_PRESETS = {"passive": "presets/state/passive_walk.yaml", "torque": "presets/state/torque_walk.yaml"}
RUN_PRESETS = {"passive": "presets/state/passive_run.yaml", "torque": "presets/state/torque_run.yaml"}
# Springs against back-drivability: each drops one of the passive model's two properties (or changes the hip's).
# The springs' side is the torque model's hip on the passive body; the servo hip at the passive model's levels
# is capped at 0.24 rad/s by its damping, a frozen hip rather than a non-back-drivable one.
SPRINGS_ONLY, BACKDRIVABLE_ONLY = "springs, torque-model hip", "back-drivable, no springs"
ABLATION_PRESETS = {
    "springs, servo hip at ±24 N·m": "presets/state/ablations/springs_servo_hip.yaml",
    BACKDRIVABLE_ONLY: "presets/state/ablations/backdrivable_no_springs.yaml",
    "no ankle/foot springs": "presets/state/ablations/passive_no_joint_springs.yaml",
    "SEA hip": "plugins/embody-sea/recipes/passive_sea_hip_state.yaml",
    SPRINGS_ONLY: "presets/state/ablations/springs_torque_hip.yaml",
}
PPO_PRESETS = {"passive": "presets/baselines/ppo_passive_walk.yaml", "torque": "presets/baselines/ppo_torque_walk.yaml"}
# Does a penalty on hard landings, on time in the air, or on standing on one foot turn the bound into a walk?
# Shaped rewards: not the paper's result. Each sweep is one term on both bodies.
SHAPING_PRESETS = {
    "passive, impact penalty": "plugins/embody-impact-penalty/recipes/passive_walk_impact_state.yaml",
    "torque, impact penalty": "plugins/embody-impact-penalty/recipes/torque_walk_impact_state.yaml",
    "passive, flight penalty": "plugins/embody-impact-penalty/recipes/passive_walk_flight_state.yaml",
    "torque, flight penalty": "plugins/embody-impact-penalty/recipes/torque_walk_flight_state.yaml",
    "passive, support balance": "plugins/embody-impact-penalty/recipes/passive_walk_balance_state.yaml",
    "torque, support balance": "plugins/embody-impact-penalty/recipes/torque_walk_balance_state.yaml",
}
SHAPED_BODY = {name: name.split(",")[0] for name in SHAPING_PRESETS}
# Does compliance under the foot soften the landings? Both paper bodies on sole pads, the paper's reward.
SOLE_PRESETS = {
    "passive, sole pads": "presets/state/ablations/passive_sole_pad.yaml",
    "torque, sole pads": "presets/state/ablations/torque_sole_pad.yaml",
}
SOLE_BODY = {name: name.split(",")[0] for name in SOLE_PRESETS}
SECTIONS = {
    "walk": WALK_PRESETS,
    "run": RUN_PRESETS,
    "ablation": ABLATION_PRESETS,
    "ppo": PPO_PRESETS,
    "shaping": SHAPING_PRESETS,
    "sole": SOLE_PRESETS,
}
WALL_BAR_MIN = 240  # the walking seeds' sweeps on the 2-core machine
# The paper's energy per 25 s, mean ± sd over its trials: passive, then torque
PAPER_KJ = {"walk": "17.0 ± 4.7 (passive) against 63.6 ± 20.0 kJ", "run": "16.5 ± 2.8 (passive) against 154.9 ± 6.5 kJ"}


def _has_type(name: str) -> bool:
    """Whether an installed plugin (or the core) registers the component type ``name``."""
    return any(c.name == name for c in registry().all())


def _batches(section: str, jobs: int) -> list[dict[str, str]]:
    """A section's recipes in sweeps of `jobs` runs, so a page with the first batch's rows is written while the
    next trains (the ablation grid is four runs, two at a time on this machine)."""
    items = list(SECTIONS[section].items())
    return [dict(items[k : k + jobs]) for k in range(0, len(items), jobs)]


def _command(args: argparse.Namespace, section: str, presets: dict[str, str], seed: int) -> list[str]:
    """One `embody sweep` of a batch of recipes for one seed: the budget, the seed, the jobs and the folder only."""
    steps = args.ppo_steps if section == "ppo" else args.steps
    return sweep_command([Path(p) for p in presets.values()], seed, steps, args.jobs, args.out, args.set)


def _run(args: argparse.Namespace, preset: str, seed: int) -> RunDir:
    return preset_run(args.out, ROOT / preset, seed, args.set)


def _stop(*_: object) -> None:
    """On SIGTERM: pass it to the sweep and its runs (each saves a checkpoint), then exit through `finally`, which
    records the minutes; subprocess.run would otherwise SIGKILL the sweep alone and leave its runs going."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    os.killpg(0, signal.SIGTERM)
    sys.exit(143)


def _walls(out: Path) -> dict[str, float]:
    """Minutes spent on each sweep (section:seed), summed over every invocation: a resumed benchmark's wall time."""
    path = out / "wall_minutes.json"
    return json.loads(path.read_text()) if path.exists() else {}


def _wall_line(walls: dict[str, float], walk_rows: list[SeedRow], seeds: list[int]) -> str:
    """A seed's wall time is its sweeps' minutes here, or its longest run's own training time where that is more:
    a run resumed from a checkpoint trained before this folder's record would otherwise count only its tail."""
    swept = {s: walls.get(f"walk:{s}", 0.0) for s in seeds}
    trained = {s: max((r.values["train_min"] for r in walk_rows if r.seed == s), default=0.0) for s in seeds}
    walking = [max(swept[s], trained[s]) for s in seeds]
    early = [s for s in seeds if trained[s] > swept[s]]
    total = sum(walls.values())
    per_seed = ", ".join(f"seed {s} {m:.0f} min" for s, m in zip(seeds, walking, strict=True))
    done = "" if len(seeds) >= 3 else " so far"
    verdict = "pass" if sum(walking) <= WALL_BAR_MIN else "MISS"
    before = ""
    if early:
        before = f"; seed {', '.join(map(str, early))} by its runs' own training time, begun before this record"
    return (
        f"Benchmark wall time, summed over every invocation: {total:.0f} min in all; the walking seeds "
        f"({per_seed}{before}) {sum(walking):.0f} min{done} (bar {WALL_BAR_MIN // 60} h for 3 seeds: {verdict})."
    )


def _joint_speeds(args: argparse.Namespace, run: RunDir) -> str:
    """The run's joint-speed table, naming the run by its path inside the benchmark's folder."""
    return joint_speed_table(run.path).replace(str(run.path), f"`{run.path.relative_to(args.out)}`")


@cache
def _swing_line(preset: str, sets: tuple[str, ...]) -> str:
    """How long the body's fastest rows take to fold the knee 0.6 rad and unfold it, and to bring the ankle back
    from a 0.1 rad push-off, hung by the pelvis (embody.check.swing): what a swing phase can fit. Once per preset."""
    sim = diagnostic_simulation(ROOT / preset, sets)

    def took(swing: Swing | None) -> str:
        return f"{swing.total_s:.2f} s" if swing and swing.total_s else "more than 2 s"

    knee, ankle = hung_swing(sim, "knee", "flexion", 0.6), hung_swing(sim, "ankle", "plantarflexion", 0.1)
    return (
        "Hung by the pelvis (`benchmarks/diagnostics/swing_time.py`), its fastest action rows fold the knee 0.6 rad "
        f"and unfold it in {took(knee)}, and bring the ankle back from a 0.1 rad push-off in {took(ankle)}."
    )


def _why(args: argparse.Namespace, walk: list[SeedRow]) -> list[str]:
    """For each walking body's first finished seed: its joint speeds against the servos' viscous limits
    (`embody analyze --joint-speeds`), how fast its leg can swing, where its energy went (actuators, joint
    dampers, wire dampers) and what stops it at its landings (`embody analyze --landings`)."""
    lines = []
    for body, preset in WALK_PRESETS.items():
        mine = [r for r in walk if r.body == body]
        if not mine:
            continue
        row, run = mine[0], _run(args, preset, mine[0].seed)
        v = row.values
        lines += [
            f"**{body}, seed {row.seed}** ({row.label}; flight {v['flight']:.2f}, peak vGRF per stride median "
            f"{v['grf_median']:.1f} BW). Per episode the actuators did {v['energy_kj']:.1f} kJ of Σ|F·v|dt; "
            f"the joint dampers (servo viscosity, springs' and cylinders' dampers) dissipated "
            f"{v['damped_joint_kj']:.1f} kJ and the wire dampers {v['damped_wire_kj']:.1f} kJ.",
            "",
            _joint_speeds(args, run),
            "",
            _swing_line(preset, tuple(args.set)),
            "",
            landing_line(run.path, f"Landings (`embody analyze --landings`), {body} seed {row.seed}"),
            "",
        ]
    if lines:
        lines += [
            "A landing's force is the robot's momentum change: over the stride's peak 10 ms window the ground "
            "force equals m·Δv/Δt + m·g of the centre of mass. A force of many body weights there is the whole "
            "fall reversed into the next flight within 10 ms, a bound, not a light foot meeting a stiff ground; a "
            "walk turns its centre of mass over a stance of a few hundred ms.",
            "",
        ]
    return lines or ["No walking seed has finished yet."]


def _shaping_terms() -> str:
    """The reward terms the shaped recipes add to their paper presets, with their settings, read from the recipe
    files (no plugin needed to write the page)."""
    terms: dict[str, str] = {}
    for name, preset in SHAPING_PRESETS.items():
        paper = read_raw(ROOT / WALK_PRESETS[SHAPED_BODY[name]])["rewards"]
        for key, term in read_raw(ROOT / preset)["rewards"].items():
            if key not in paper:
                terms[key] = ", ".join(f"{k} {v}" for k, v in term.items() if k != "type")
    return "; ".join(f"`{key}` ({settings})" for key, settings in terms.items())


def _sole_settings() -> str:
    """The sole pads' settings, read from the first sole recipe (both bodies share them), with their units."""
    passive = read_raw(ROOT / next(iter(SOLE_PRESETS.values())))["passive"].values()
    sole = next(p for p in passive if p["type"] == "sole_pad")
    units = {"stiffness": " N/m", "damping": " N·s/m", "travel": " m", "mass": " kg"}
    said = {k: "/".join(v) if isinstance(v, list) else f"{v}{units.get(k, '')}" for k, v in sole.items()}
    return ", ".join(f"{k} {v}" for k, v in said.items() if k != "type") + " per pad"


def _stalled(args: argparse.Namespace, ablations: list[SeedRow]) -> list[str]:
    """For each ablation seed that did not learn to move (fall or stand): its joint speeds against its servos'
    viscous limits, where a servo's damping may be what holds it."""
    lines = []
    for row in ablations:
        if row.label not in (FALL, STAND):
            continue
        run = _run(args, ABLATION_PRESETS[row.body], row.seed)
        lines += [
            f"**{row.body}, seed {row.seed}** did not learn to move ({row.label}). Its joints against its servos' "
            "viscous limits τ/c:",
            "",
            _joint_speeds(args, run),
            "",
        ]
    return lines


def write_page(
    args: argparse.Namespace, rows: dict[str, list[SeedRow]], walls: dict[str, float], why: list[str]
) -> Path:
    walk, run, ablations, ppo, shaped, soles = (rows[k] for k in ("walk", "run", "ablation", "ppo", "shaping", "sole"))
    page = args.results / "walking.md"
    lines = [
        "# Walking and running from state: the paper's comparison on a 2-core CPU",
        "",
        f"Written by `python benchmarks/walk_from_state.py` ({args.steps:,} env steps per run, the shipped "
        f"presets/state/ with no override, {cpu_name()}, {os.cpu_count()} cores, {args.jobs} runs at once). "
        f"Greedy evaluation on level ground, {EVAL_EPISODES} episodes per seed.",
        "",
        _wall_line(walls, rows["walk"], args.seeds),
        "",
        f"Gait labels ({LABEL_RULE}). A hop or a shuffle is not a walking result, whatever its return.",
        "",
        "## Walking (1.5 m/s)",
        "",
        seed_table(walk) if walk else "No walking seed has finished yet.",
        "",
        *comparison_bars(walk),
        "",
        f"The paper: {PAPER_KJ['walk']} (torque) per 25 s.",
        "",
        "## Running (2.5 m/s)",
        "",
        seed_table(run) if run else "No running seed has finished yet.",
        "",
        f"The paper: {PAPER_KJ['run']} (torque).",
        "",
        "## Why the gaits are what they are: joint speeds and dissipation",
        "",
        *why,
        "",
        "## Springs against back-drivability: the decoupled ablations (1.5 m/s)",
        "",
        seed_table(ablations) if ablations else "No ablation seed has finished yet.",
        "",
        ablation_conclusion(walk, ablations, springs_only=SPRINGS_ONLY, backdrivable_only=BACKDRIVABLE_ONLY),
        "",
        *_stalled(args, ablations),
        "## Compliant soles, beyond the paper: both bodies on sole pads (1.5 m/s)",
        "",
        f"The paper's bodies and reward, each foot segment's contact on a sprung pad (`sole_pad`: {_sole_settings()}"
        "), where the paper's feet are rigid. It asks whether compliance under the foot brings the landings toward "
        "the 2.5 BW bar (docs/physics.md has the pads' articulated drop).",
        "",
        seed_table(soles) if soles else "No sole-pad seed has finished yet.",
        "",
        *beside_paper(walk, soles, SOLE_BODY, "the paper's rigid feet"),
        "",
        f"## Model-free baseline: PPO on the same bodies ({args.ppo_steps:,} env steps per run)",
        "",
        seed_table(ppo) if ppo else "No PPO seed has finished yet.",
        "",
        *model_free_beside(walk, ppo, args.steps, args.ppo_steps),
        "",
        "## Shaping ablations, not the paper's result: both bodies with an extra reward term (1.5 m/s)",
        "",
        "The paper's reward (r_v + r_h) plus one term of plugins/embody-impact-penalty, as the recipes set them: "
        f"{_shaping_terms()}. `impact_penalty` charges each body weight of a step's peak 10 ms vertical ground force "
        "above its threshold; `flight_penalty` charges a step's share of time with no foot loaded; `support_balance` "
        "charges a gait that loads one foot only (1 s moving averages of each foot's loaded share). They ask whether "
        "the hard landings, and the hops, are the reward's doing.",
        "",
        seed_table(shaped) if shaped else "No shaping seed has finished yet.",
        "",
        *beside_paper(walk, shaped, SHAPED_BODY, "the paper's reward"),
        "",
        "## Figures",
        "",
        "`embody analyze` over every finished run: [the report](walking/report.md) — learning curves as mean ± sd "
        "bands (Fig. 3), UMAP limit cycles with their recurrence rate (Fig. 4), frame strips (Figs. 5–6), joint "
        "angles against human data (Fig. 7), positions on the slopes (Fig. 8) and the energy table beside the "
        "paper's.",
        "",
    ]
    page.write_text("\n".join(lines))
    return page


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="walking seeds")
    parser.add_argument("--running-seeds", type=int, nargs="*", default=[0, 1], help="running seeds")
    parser.add_argument("--ablation-seeds", type=int, nargs="*", default=[0], help="seeds of the ablation grid")
    parser.add_argument("--ppo-seeds", type=int, nargs="*", default=[0], help="seeds of the PPO baseline")
    parser.add_argument("--shaping-seeds", type=int, nargs="*", default=[0], help="seeds of the shaping ablation")
    parser.add_argument("--sole-seeds", type=int, nargs="*", default=[0], help="seeds of the sole-pad ablation")
    parser.add_argument(
        "--ppo-steps",
        type=int,
        default=100_000,
        help="env steps per PPO run: DreamerV2's budget, so the two compare per env step (the presets' own: 200,000)",
    )
    parser.add_argument("--steps", type=int, default=100_000, help="env steps per run")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs at once")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "walk_from_state")
    parser.add_argument("--results", type=Path, default=ROOT / "docs" / "results")
    parser.add_argument("--set", action="append", default=[], help="a recipe override for every run (tests only)")
    parser.add_argument("--dry-run", action="store_true", help="print the sweep commands and stop")
    args = parser.parse_args(argv)
    seeds = {
        "walk": args.seeds,
        "run": args.running_seeds,
        "ablation": args.ablation_seeds,
        "ppo": args.ppo_seeds,
        "shaping": args.shaping_seeds,
        "sole": args.sole_seeds,
    }
    plan = [(sec, s, batch) for sec in SECTIONS for s in seeds[sec] for batch in _batches(sec, max(1, args.jobs))]
    if args.dry_run:
        for section, seed, presets in plan:
            print(" ".join(_command(args, section, presets, seed)))
        return 0
    if args.ablation_seeds and not _has_type("series_elastic"):
        parser.error("the ablation grid's SEA-hip recipe needs the plugin: pip install -e plugins/embody-sea")
    if args.shaping_seeds and not _has_type("impact_penalty"):
        parser.error("the shaping ablation needs the plugin: pip install -e plugins/embody-impact-penalty")
    args.out.mkdir(parents=True, exist_ok=True)
    args.results.mkdir(parents=True, exist_ok=True)
    signal.signal(signal.SIGTERM, _stop)
    start = time.perf_counter()
    walls = _walls(args.out)
    rows: dict[str, list[SeedRow]] = {section: [] for section in SECTIONS}
    for n, (section, seed, presets) in enumerate(plan, 1):
        began = time.perf_counter()
        fresh = not all(evaluated(_run(args, p, seed)) for p in presets.values())
        cmd = _command(args, section, presets, seed)
        print("$", " ".join(cmd), flush=True)
        try:
            subprocess.run(cmd, cwd=ROOT, check=True, env=benchmark_env())
            for body, preset in presets.items():
                run = _run(args, preset, seed)
                evaluate_once(run, ROOT)
                rows[section].append(seed_row(run, body, seed))
            rows[section].sort(key=lambda r: (list(SECTIONS[section]).index(r.body), r.seed))
        finally:  # an interrupted sweep's minutes count too: the next invocation resumes it
            walls[f"{section}:{seed}"] = walls.get(f"{section}:{seed}", 0.0) + (time.perf_counter() - began) / 60
            (args.out / "wall_minutes.json").write_text(json.dumps(walls, indent=1))
        if not fresh and n < len(plan):
            continue  # trained and evaluated before: the report and the page wait for the next new result
        runs = [_run(args, v, s) for sec, s, batch in plan for v in batch.values()]
        analyze([r for r in runs if r.done.exists() and r.eval_summary.exists()], args.results / "walking", ROOT)
        why = _why(args, rows["walk"])
        page = write_page(args, rows, walls, why)
        print(page.read_text(), flush=True)
    print(f"benchmark wall time: {(time.perf_counter() - start) / 60:.0f} min this invocation")
    print(_wall_line(walls, rows["walk"], args.seeds))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
