"""Learner throughput of DreamerV2: seconds and FLOPs per full update, against this machine's matmul rates.

For each size (64×64 grayscale, 24 actions, batch 16 × 50, horizon 15) it prints the median seconds per full
update (world model + actor + critic) after warm-up, the FLOPs of one update (``torch.utils.flop_counter``,
matmuls and convolutions), the achieved FLOP/s, and the fp32 and bf16 matmul FLOP/s measured in the same run.
It also prints the replay buffer's bytes per stored step and the peak RSS of a 100,000-step pixel buffer.

    .venv/bin/python benchmarks/learner_throughput.py --sizes tiny,dmc,paper --precision bf16 --iters 5
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import torch
from tensordict import TensorDict
from torch.utils.flop_counter import FlopCounterMode
from torchrl.data import Composite, OneHot, UnboundedDiscrete

from embody.agents.dreamerv2 import DreamerV2Agent, DreamerV2Config

ACTIONS = 24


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


def make_batch(B: int, T: int) -> TensorDict:
    """A random (B, T) pixel batch in the agent's update layout."""
    g = torch.Generator().manual_seed(0)
    action = torch.nn.functional.one_hot(torch.randint(ACTIONS, (B, T), generator=g), ACTIONS).float()
    is_first = torch.zeros(B, T, 1, dtype=torch.bool)
    is_first[:, 0] = True
    return TensorDict({
        "pixels": torch.randint(0, 256, (B, T, 1, 64, 64), dtype=torch.uint8, generator=g),
        "action": action, "reward": torch.randn(B, T, 1, generator=g), "is_first": is_first,
        "is_terminal": torch.zeros(B, T, 1, dtype=torch.bool),
    }, batch_size=[B, T])  # fmt: skip


def bench_size(size: str, precision: str, iters: int, warmup: int, device: str) -> dict[str, float]:
    """Median seconds per update and FLOPs per update of one size."""
    torch.manual_seed(0)
    cfg = DreamerV2Config(size=size, precision=precision)
    obs = Composite(pixels=UnboundedDiscrete(shape=(1, 64, 64), dtype=torch.uint8))
    agent = DreamerV2Agent(cfg, obs, OneHot(ACTIONS), device)
    batch = make_batch(cfg.batch_size, cfg.batch_length).to(device)
    for _ in range(warmup):
        agent.update(batch)
    times = []
    for _ in range(iters):
        t0 = time.perf_counter()
        agent.update(batch)
        if device == "cuda":
            torch.cuda.synchronize()
        times.append(time.perf_counter() - t0)
    with FlopCounterMode(display=False) as counter:
        agent.update(batch)
    params = sum(p.numel() for m in (agent.world_model, agent.behavior) for p in m.parameters())
    return {"seconds": statistics.median(times), "min": min(times), "flops": counter.get_total_flops(),
            "params": params}  # fmt: skip


BUFFER_PROBE = """
import json, sys, torch
from embody.training.replay import Replay

def rss(field):
    for line in open("/proc/self/status"):
        if line.startswith(field):
            return int(line.split()[1])

steps, ep = int(sys.argv[1]), 500
base = rss("VmRSS:")
r = Replay(steps, "pixels", 24)
frame = torch.randint(0, 256, (ep + 1, 1, 64, 64), dtype=torch.uint8)
first = torch.arange(ep + 1) == 0
while r.count < steps:
    r.add(frame, torch.randint(24, (ep + 1,)), torch.randn(ep + 1), first, torch.zeros(ep + 1, dtype=torch.bool))
r.sample(16)
row = r.buffer.storage[:1]
per = sum(v.element_size() * v[0].numel() for v in row.values(include_nested=True, leaves_only=True))
print(json.dumps({"bytes_per_step": per, "rss_kib": rss("VmRSS:"), "peak_rss_kib": rss("VmHWM:"), "base_rss_kib": base}))
"""


def buffer_probe(steps: int) -> dict[str, float]:
    """Fill a fresh pixel buffer in a subprocess (so its peak RSS is the buffer's own) and report memory."""
    out = subprocess.run([sys.executable, "-c", BUFFER_PROBE, str(steps)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    """Run the measurements and print a table."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="tiny,dmc,paper")
    p.add_argument("--precision", default="bf16", help="comma list of bf16 and/or fp32")
    p.add_argument("--iters", type=int, default=5, help="timed updates per size (median reported)")
    p.add_argument("--warmup", type=int, default=2)
    p.add_argument("--threads", type=int, default=0, help="torch threads (0 = torch's default)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--buffer-steps", type=int, default=100_000, help="0 skips the buffer probe")
    args = p.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, device {args.device}")
    f32, b16 = matmul_flops(torch.float32), matmul_flops(torch.bfloat16)
    print(f"matmul 2048²: fp32 {f32 / 1e9:.0f} GFLOP/s, bf16 {b16 / 1e9:.0f} GFLOP/s")
    print(f"{'size':>6} {'prec':>5} {'params':>8} {'s/update':>9} {'min':>6} {'GFLOP/upd':>10} {'GFLOP/s':>8} "
          f"{'% fp32 mm':>9} {'% bf16 mm':>9}")  # fmt: skip
    for size in args.sizes.split(","):
        for prec in args.precision.split(","):
            r = bench_size(size, prec, args.iters, args.warmup, args.device)
            rate = r["flops"] / r["seconds"]
            print(f"{size:>6} {prec:>5} {r['params'] / 1e6:>7.1f}M {r['seconds']:>9.2f} {r['min']:>6.2f} "
                  f"{r['flops'] / 1e9:>10.1f} {rate / 1e9:>8.1f} {100 * rate / f32:>8.0f}% {100 * rate / b16:>8.0f}%",
                  flush=True)  # fmt: skip
    if args.buffer_steps:
        m = buffer_probe(args.buffer_steps)
        extra = (m["rss_kib"] - m["base_rss_kib"]) / 2**20
        print(f"replay: {m['bytes_per_step']} bytes/step (uint8 1×64×64 frame + action, reward, flags, lap); "
              f"{args.buffer_steps:,}-step buffer peak RSS {m['peak_rss_kib'] / 2**20:.2f} GiB "
              f"(the filled buffer adds {extra:.2f} GiB to the interpreter's RSS); 1,000,000 steps ≈ "
              f"{m['bytes_per_step'] * 1e6 / 2**30:.2f} GiB of storage")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
