"""Learner throughput of DreamerV2: seconds per update, eager against compiled, with FLOPs and matmul rates.

For each size and precision it times full updates (world model + actor + critic, batch 16 × 50, horizon 15,
24 actions) of up to four variants in turn, alternating them so that a busy machine slows each alike:

* ``unfused``: eager, the heads one after another (``compile: false, fused_heads: false``): the baseline;
* ``eager``: eager with the fused heads;
* ``step``: the shipped default, the per-step functions compiled (``compile: true``, ``compile_scope: step``);
* ``compiled``: each half of the update compiled whole (``compile_scope: graph``).

``--variants`` picks a subset (``unfused`` and ``eager`` always run); the ``speed-up`` is the last one's.

It prints the median seconds per update, the ratio to the baseline, FLOPs per update
(``torch.utils.flop_counter``: matmuls and convolutions), the achieved FLOP/s, and the fp32 and bf16 matmul
rates measured in the same run; then the share of an eager update spent in each part (convolutions, RSSM
steps, heads and losses, optimiser steps), measured by timing each part alone with its backward pass (the
compiled update is two whole graphs, so its parts cannot be timed apart). ``--profile N`` adds the N
operators that take the most time in an unfused update, so the next bottleneck has a name.

By default it times the precision that ``precision: auto`` picks on this machine (bf16 where the CPU or GPU
multiplies bf16 natively, else fp32) and says so when bf16 would be emulated; ``--precision bf16,fp32`` times
both (bf16 rows take hours on a CPU that emulates it).

    python benchmarks/learner_throughput.py --threads 2                       # 64×64 pixels: tiny, dmc, paper
    python benchmarks/learner_throughput.py --obs state --sizes tiny --threads 1  # the state-observation agent
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any

import torch
from tensordict import TensorDict
from torch.utils.flop_counter import FlopCounterMode

from embody.agents.dreamerv2 import DreamerV2Agent
from embody.agents.dreamerv2.precision import resolve_precision
from embody.agents.dreamerv2.synthetic import make_agent, make_batch

VARIANTS = {
    "unfused": {"compile": False, "fused_heads": False},
    "eager": {"compile": False},
    "step": {"compile": True},
    "compiled": {"compile": True, "compile_scope": "graph"},
}


def matmul_flops(dtype: torch.dtype, n: int = 2048, seconds: float = 1.5) -> float:
    """Sustained FLOP/s of an n×n matmul in ``dtype``."""
    a, b = torch.randn(n, n).to(dtype), torch.randn(n, n).to(dtype)
    for _ in range(3):
        a @ b
    reps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        a @ b
        reps += 1
    return 2 * n**3 * reps / (time.perf_counter() - t0)


def _timed(fn: Any, device: str) -> float:
    t0 = time.perf_counter()
    fn()
    if device == "cuda":
        torch.cuda.synchronize()
    return time.perf_counter() - t0


def bench(
    obs: str, size: str, precision: str, iters: int, device: str, variants: list[str], profile: int = 0
) -> dict[str, Any]:
    """Seconds per update of each variant (alternated), FLOPs per update, the eager update's parts, and the
    ``profile`` costliest operators of the unfused update."""
    agents = {name: make_agent(obs, size, precision, device, **VARIANTS[name]) for name in variants}
    batch = make_batch(obs, 16, 50).to(device)
    compile_s = {}  # the first two updates: compiling, and the recompile for the second call's state
    for name, agent in agents.items():
        compile_s[name] = _timed(lambda a=agent: [a.update(batch) for _ in range(2)], device)
    times: dict[str, list[float]] = {name: [] for name in agents}
    for _ in range(iters):
        for name, agent in agents.items():
            times[name].append(_timed(lambda a=agent: a.update(batch), device))
    with FlopCounterMode(display=False) as counter:
        agents["eager"].update(batch)
    ops = top_ops(agents["unfused"], batch, profile) if profile and device == "cpu" else []
    return {
        "times": times,
        "flops": counter.get_total_flops(),
        "compile_s": compile_s,
        "parts": parts(agents["eager"], batch, device),
        "ops": ops,
    }


def top_ops(agent: DreamerV2Agent, batch: TensorDict, n: int) -> list[tuple[str, float, float]]:
    """The ``n`` operators with the most self time in one update, by torch's profiler → (name, seconds, share
    of all operators' self time)."""
    from torch.profiler import ProfilerActivity, profile

    agent.update(batch)  # warm: allocator and oneDNN primitive caches
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        agent.update(batch)
    ops = [e for e in prof.key_averages() if e.key.startswith("aten::")]
    total = sum(e.self_cpu_time_total for e in ops)
    ops.sort(key=lambda e: -e.self_cpu_time_total)
    return [(e.key[6:], e.self_cpu_time_total / 1e6, e.self_cpu_time_total / total) for e in ops[:n]]


def parts(agent: DreamerV2Agent, batch: TensorDict, device: str, reps: int = 3) -> dict[str, float]:
    """Seconds of each part of an update run alone with its backward pass (median of ``reps``)."""
    wm, bh, cfg = agent.world_model, agent.behavior, agent.cfg
    from embody.agents.dreamerv2.precision import autocast

    obs = batch[wm.obs_key]
    dev = torch.device(device)

    def conv() -> None:
        with autocast(cfg.precision, dev):
            embed = wm.encode(obs)
            recon = wm.decoder(torch.randn(obs.shape[0] * obs.shape[1], cfg.feat_size, device=dev))
        (embed.float().mean() + recon.float().mean()).backward()

    with torch.no_grad(), autocast(cfg.precision, dev):
        embed = wm.encode(obs)
    post = None

    def rssm() -> None:
        nonlocal post
        with autocast(cfg.precision, dev):
            post, _, _ = wm.rssm.observe(embed.detach(), batch["action"], batch["is_first"][..., 0])
        post.h.float().mean().backward()
        start = type(post)(
            post.h.detach().reshape(-1, cfg.deter).float(), post.z.detach().reshape(-1, cfg.stoch, cfg.classes).float()
        )
        feats, logp, ent = bh.imagine(wm, start)
        (logp.mean() + ent.mean()).backward()

    def heads() -> None:
        assert post is not None
        feat = post.feat().detach().float()
        B, T = obs.shape[:2]
        logits = torch.zeros(B, T, cfg.stoch, cfg.classes, device=dev)
        total, _ = wm.objective(obs, feat, logits, logits, batch["reward"][..., 0], batch["is_terminal"][..., 0])
        start = type(post)(
            post.h.detach().reshape(-1, cfg.deter).float(), post.z.detach().reshape(-1, cfg.stoch, cfg.classes).float()
        )
        with torch.no_grad():
            feats, logp, ent = bh.imagine(wm, start)
        a, c, _ = bh.objective(feats, logp.requires_grad_(), ent.requires_grad_(), batch["is_terminal"].reshape(-1))
        (total + a + c).backward()

    def optimiser() -> None:
        for opt in (agent.model_opt, agent.actor_opt, agent.critic_opt):
            opt.step()

    out = {}
    for name, fn in (("conv", conv), ("rssm", rssm), ("heads", heads), ("optimiser", optimiser)):
        if name == "conv" and wm.obs_key != "pixels":
            continue
        fn()
        out[name] = statistics.median(_timed(fn, device) for _ in range(reps))
        for m in (wm, bh):
            m.zero_grad(set_to_none=True)
    return out


def main() -> int:
    """Run the measurements and print the tables."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--obs", choices=["pixels", "state"], default="pixels")
    p.add_argument("--sizes", default="tiny,dmc,paper")
    p.add_argument(
        "--precision", default="auto", help="auto (what the agent would pick here), or a comma list of bf16 and/or fp32"
    )
    p.add_argument("--iters", type=int, default=5, help="timed updates per variant (median reported)")
    p.add_argument("--threads", type=int, default=2, help="torch threads (0 = torch's default)")
    p.add_argument("--device", default="cpu")
    p.add_argument(
        "--variants",
        default=",".join(VARIANTS),
        help="comma list; unfused (the baseline) and eager always run. Compiling 'compiled' (graph) takes "
        "minutes per shape on 2 cores, so leave it out for a quick run",
    )
    p.add_argument(
        "--profile",
        type=int,
        default=0,
        metavar="N",
        help="also print the N operators that take the most time in an unfused update (CPU)",
    )
    args = p.parse_args()
    # unfused is the baseline; the FLOPs and the parts are measured on eager
    variants = ["unfused", "eager", *(v for v in args.variants.split(",") if v not in ("unfused", "eager"))]
    if unknown := set(variants) - set(VARIANTS):
        p.error(f"unknown variants {sorted(unknown)}; valid: {', '.join(VARIANTS)}")
    if args.threads:
        torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, device {args.device}, obs {args.obs}")
    auto = resolve_precision("auto", torch.device(args.device))
    native = "bf16 is native here" if auto == "bf16" else "bf16 is emulated here (no native bf16 matmul)"
    print(f"precision auto -> {auto}: {native}")
    precisions = [auto] if args.precision == "auto" else args.precision.split(",")
    if unknown := set(precisions) - {"bf16", "fp32"}:
        p.error(f"unknown precisions {sorted(unknown)}; valid: auto, or bf16 and/or fp32")
    dtypes = {"fp32": torch.float32, "bf16": torch.bfloat16}
    peak = {prec: matmul_flops(dtypes[prec]) for prec in precisions}  # only the precisions timed: emulated is slow
    print("matmul 2048²: " + ", ".join(f"{prec} {rate / 1e9:.0f} GFLOP/s" for prec, rate in peak.items()))
    shown = variants[-1]  # the speed-up column's variant
    print(
        f"{'size':>6} {'prec':>5} "
        + " ".join(f"{v + ' s':>10}" for v in variants)
        + f" {'speed-up':>8} {'GFLOP/upd':>9} {'GFLOP/s':>8} {'% of mm':>9} {'compile s':>9}  parts of an eager update"
    )
    print(f"(speed-up, FLOP/s and compile time are those of '{shown}' against 'unfused'; % of its precision's matmul)")
    best: dict[tuple[str, str], float] = {}
    for size in args.sizes.split(","):
        for prec in precisions:
            r = bench(args.obs, size, prec, args.iters, args.device, variants, args.profile)
            med = {k: statistics.median(v) for k, v in r["times"].items()}
            rate = r["flops"] / med[shown]
            best[size, prec] = min(med.values())
            total = sum(r["parts"].values())
            shares = ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in r["parts"].items())
            print(
                f"{size:>6} {prec:>5} "
                + " ".join(f"{med[v]:>10.3f}" for v in variants)
                + f" {med['unfused'] / med[shown]:>7.2f}× {r['flops'] / 1e9:>9.1f} {rate / 1e9:>8.1f} "
                f"{100 * rate / peak[prec]:>8.0f}% {r['compile_s'][shown]:>9.0f}  {shares}",
                flush=True,
            )
            if r["ops"]:
                print(
                    "    unfused update, costliest operators: "
                    + ", ".join(f"{k} {t * 1e3:.0f} ms ({100 * f:.0f}%)" for k, t, f in r["ops"])
                )
    for size in args.sizes.split(","):
        if (size, "fp32") in best and (size, "bf16") in best:
            print(f"{size}: fp32 / bf16 time of the fastest variant = {best[size, 'fp32'] / best[size, 'bf16']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
