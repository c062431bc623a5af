"""GPU smoke test and paper-scale projection: the device, a paper-size pixel update with and without compilation
and CUDA graphs, a short `embody run` of presets/passive_walk.yaml, env steps per hour and the 4 × 10 sweep's time.

On a CUDA machine (the figures go in docs/gpu.md with the card's name):

    MUJOCO_GL=egl python benchmarks/gpu_smoke.py                  # --device cuda --size paper --steps 3000

The same path on a CPU at tiny size (tests/test_gpu_smoke.py runs it, so it cannot rot; CUDA graphs are skipped
with the reason printed):

    MUJOCO_GL=egl python benchmarks/gpu_smoke.py --device cpu --size tiny --steps 300

It prints, in order: the device (name, memory, compute capability, whether bf16 is native, the precision
``auto`` picks); seconds per update (batch and sizes of the recipe's agent, 64×64 pixels) of three variants:
``eager`` (no compilation), ``compiled`` (the per-step functions compiled, no CUDA graphs) and ``cudagraphs``
(the shipped default on CUDA: compiled and run as CUDA graphs); the seconds of one env step with the policy's act;
then `embody run RECIPE --size S --device D --steps N` into a temporary folder (no prefill, so that every step is
a learning step at the recipe's replay ratio), and the projection: env steps per hour, 1 / (collect + updates per
step × update), and the wall time of presets/sweeps/paper.yaml (4 recipes × 10 seeds at each preset's
``train.steps``), one job per GPU at a time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import torch

from embody.agents.dreamerv2.compile import compile_steps
from embody.agents.dreamerv2.precision import resolve_precision
from embody.agents.dreamerv2.synthetic import make_batch
from embody.envs.torchrl import make_env
from embody.recipe import load
from embody.rundir import RunDir
from embody.sweep.benchmark import benchmark_env, cpu_name, set_flags
from embody.sweep.grid import plan, planned_steps, read_sweep
from embody.training.episode import run_episode
from embody.training.loop import make_agent

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = ("eager", "compiled", "cudagraphs")


def device_lines(device: torch.device) -> list[str]:
    """What the device is, and which precision the agent will pick on it."""
    auto = resolve_precision("auto", device)
    if device.type == "cuda":
        p = torch.cuda.get_device_properties(device)
        bf16 = "native" if torch.cuda.is_bf16_supported() else "not supported"
        head = (
            f"device: {p.name}, {p.total_memory / 2**30:.1f} GiB, compute capability {p.major}.{p.minor}, bf16 {bf16}"
        )
    else:
        head = f"device: {cpu_name()}, CPU, torch threads {torch.get_num_threads()}"
    return [head, f"torch {torch.__version__}; precision auto -> {auto}"]


def variant_agent(recipe: Any, env: Any, device: torch.device, name: str) -> Any:
    """The recipe's agent as one variant: eager, compiled without CUDA graphs, or the shipped compiled default."""
    cfg = recipe.agent.model_copy(update={"compile": name == "cudagraphs"})
    agent = make_agent(cfg, env.observation_spec, env.action_spec, str(device))
    if name == "compiled":
        compile_steps(agent.world_model, agent.behavior, device, cfg.compile_scope, cudagraphs=False)
    return agent


def _seconds(fn: Any, device: torch.device) -> float:
    t0 = time.perf_counter()
    fn()
    if device.type == "cuda":
        torch.cuda.synchronize(device)
    return time.perf_counter() - t0


def time_variant(agent: Any, device: torch.device, iters: int) -> tuple[float, float]:
    """(seconds of the first two updates, compiling included; median seconds of ``iters`` updates after)."""
    batch = make_batch("pixels", *agent.sequence_shape).to(device)
    first = _seconds(lambda: [agent.update(batch) for _ in range(2)], device)
    return first, statistics.median(_seconds(lambda: agent.update(batch), device) for _ in range(iters))


def time_updates(recipe: Any, env: Any, device: torch.device, iters: int) -> dict[str, tuple[float, float]]:
    """``time_variant`` of each variant that runs on ``device``, printed as it ends."""
    out = {}
    for name in VARIANTS:
        if name == "cudagraphs" and device.type != "cuda":
            print(f"{name:>10}: skipped: CUDA graphs need a CUDA device (this run is on {device.type})", flush=True)
            continue
        if device.type == "cuda":
            torch.cuda.reset_peak_memory_stats(device)
        out[name] = first, median = time_variant(variant_agent(recipe, env, device, name), device, iters)
        memory = f", peak {torch.cuda.max_memory_allocated(device) / 2**30:.1f} GiB" if device.type == "cuda" else ""
        print(
            f"{name:>10}: {median:.4f} s per update (first two {first:.1f} s, compiling included{memory})", flush=True
        )
    return out


def collect_seconds(recipe: Any, env: Any, device: torch.device) -> float:
    """Seconds per env step of one episode collected with the policy (its act on the device, physics and render
    on the CPU)."""
    agent = variant_agent(recipe, env, device, "eager")
    t0 = time.perf_counter()
    episode = run_episode(env, agent, "pixels")
    return (time.perf_counter() - t0) / max(1, len(episode.actions))


def smoke_run(args: argparse.Namespace, out: Path) -> dict[str, Any]:
    """`embody run` of the recipe at the size, device and budget given, with no prefill; its DONE summary."""
    flags = {"--size": args.size, "--device": args.device, "--steps": args.steps, "--out": out}
    overrides = ["train.prefill_episodes=0", *args.set]
    cmd = [sys.executable, "-m", "embody", "run", str(args.recipe), *map(str, sum(flags.items(), ())), "--no-progress"]
    cmd += set_flags(*overrides)
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=ROOT, check=True, env=benchmark_env())
    name = load(args.recipe, [*args.set]).name
    return json.loads(RunDir(out / name / "seed0").done.read_text())


def sweep_hours(sweep: Path, collect_s: float, update_s: float) -> tuple[int, float]:
    """(runs, hours one after another) of a sweep file, each run at ``collect_s`` per env step and ``update_s`` per
    update at its own replay ratio and budget (the prefill's updates counted too: a slight overestimate)."""
    file = read_sweep(sweep)
    jobs = plan([Path(r) for r in file.recipes], file.seeds, file.grid, file.set)
    seconds = 0.0
    for job in jobs:
        recipe = load(job.recipe, list(job.overrides))
        per_step = recipe.train.train_ratio / (recipe.agent.batch_size * recipe.agent.batch_length)
        seconds += planned_steps(job) * (collect_s + per_step * update_s)
    return len(jobs), seconds / 3600


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--device", choices=["cuda", "cpu"], default="cuda")
    p.add_argument("--size", choices=["tiny", "dmc", "paper"], default="paper")
    p.add_argument("--steps", type=int, default=3000, help="env steps of the `embody run` smoke run")
    p.add_argument("--iters", type=int, default=10, help="timed updates per variant (median reported)")
    p.add_argument("--recipe", type=Path, default=ROOT / "presets" / "passive_walk.yaml")
    p.add_argument("--sweep", type=Path, default=ROOT / "presets" / "sweeps" / "paper.yaml")
    p.add_argument("--gpus", type=int, default=1, help="GPUs the sweep's projection shares out its runs to")
    p.add_argument("--set", action="append", default=[], help="a recipe override (tests only)")
    args = p.parse_args(argv)
    if args.device == "cuda" and not torch.cuda.is_available():
        p.error("--device cuda: no CUDA device is visible (--device cpu --size tiny runs the same path on a CPU)")
    device = torch.device(args.device)
    print("\n".join(device_lines(device)), flush=True)
    recipe = load(args.recipe, [f"agent.size={args.size}", *args.set])
    env = make_env(recipe, seed=0)
    B, T = recipe.agent.batch_size, recipe.agent.batch_length
    print(f"update: {args.size} DreamerV2, batch {B} × {T}, 64×64 pixels, {args.iters} timed per variant", flush=True)
    updates = time_updates(recipe, env, device, args.iters)
    shipped = "cudagraphs" if device.type == "cuda" else "compiled"  # what `compile: true` runs on this device
    collect = collect_seconds(recipe, env, device)
    print(f"collect: {collect * 1e3:.2f} ms per env step (policy act on {device.type}, physics and render on the CPU)")
    with tempfile.TemporaryDirectory(prefix="gpu_smoke_") as tmp:
        done = smoke_run(args, Path(tmp))
    print(
        f"embody run: {done['env_step']} env steps, {done['updates']} updates, {done['steps_per_second']:.1f} "
        f"steps/s over the whole run (compiling and warm-up included)"
    )
    ratio = recipe.train.train_ratio / (B * T)  # updates per env step
    per_hour = 3600 / (collect + ratio * updates[shipped][1])
    print(
        f"projection ({shipped} update, {args.size} size): {per_hour:,.0f} env steps per hour "
        f"(train_ratio {recipe.train.train_ratio:g}: {ratio:.3f} updates per env step)"
    )
    runs, hours = sweep_hours(args.sweep, collect, updates[shipped][1])
    print(
        f"paper sweep {args.sweep.name}: {runs} runs, {hours:,.2f} device-hours one after another; "
        f"{hours / args.gpus:,.2f} h wall on {args.gpus} GPU(s), one run per GPU at a time"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
