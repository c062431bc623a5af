"""Which precision an update runs in: bf16 autocast where the hardware multiplies bf16, float32 elsewhere."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import torch

CPUINFO = Path("/proc/cpuinfo")  # where Linux lists the CPU's flags


def resolve_precision(precision: str, device: torch.device) -> Literal["bf16", "fp32"]:
    """``auto`` → bf16 where the device multiplies bf16 natively (a CUDA card that supports it, or a CPU with
    AMX or AVX512-BF16), else fp32: on an AVX2-only CPU oneDNN's bf16 matmul ran ~600 × slower than fp32."""
    if precision != "auto":
        return "bf16" if precision == "bf16" else "fp32"
    native = torch.cuda.is_bf16_supported() if device.type == "cuda" else cpu_has_native_bf16()
    return "bf16" if native else "fp32"


def cpu_has_native_bf16() -> bool:
    """Whether this CPU multiplies bf16 in hardware (AMX tiles or AVX512-BF16).

    torch answers through private functions; where a torch lacks them, the kernel's CPU flags answer, and
    where neither can, the answer is no (fp32 is never the slow choice)."""
    probes = [getattr(torch.cpu, name, None) for name in ("_is_amx_tile_supported", "_is_avx512_bf16_supported")]
    if all(callable(probe) for probe in probes):
        return any(probe() for probe in probes)
    try:
        flags = set(CPUINFO.read_text().split())
    except OSError:
        return False
    return bool(flags & {"amx_tile", "avx512_bf16"})


def autocast(precision: str, device: torch.device) -> torch.autocast:
    """bf16 autocast on the given device when ``precision == 'bf16'``; a no-op context otherwise."""
    return torch.autocast(device.type, dtype=torch.bfloat16, enabled=precision == "bf16")
