"""The one seam between the eager model and ``torch.compile``: which methods compile, in which scope, and where
Inductor caches them. Nothing else in the agent knows whether it runs compiled."""

from __future__ import annotations

import os
from pathlib import Path

import torch

from embody.agents.dreamerv2.behavior import Behavior
from embody.agents.dreamerv2.world_model import WorldModel


def use_persistent_cache() -> None:
    """Point Inductor's on-disk cache at ~/.cache/embody, so that a second process (or run) with the same shapes
    loads the compiled steps instead of compiling them again, and the cache survives reboots.

    Called only when compiling, so importing embody leaves the environment alone. TORCHINDUCTOR_CACHE_DIR set by
    the user wins; torch writes its /tmp default into the variable once Inductor is imported, so that value
    counts as unset."""
    from torch._inductor.runtime.cache_dir_utils import default_cache_dir

    if os.environ.get("TORCHINDUCTOR_CACHE_DIR", default_cache_dir()) == default_cache_dir():
        os.environ["TORCHINDUCTOR_CACHE_DIR"] = str(Path.home() / ".cache" / "embody" / "torchinductor")


def compile_steps(
    world_model: WorldModel,
    behavior: Behavior,
    device: torch.device,
    scope: str = "step",
    cudagraphs: bool | None = None,
) -> None:
    """Replace parts of an update's forward pass with ``torch.compile``d versions.

    ``scope="graph"``: the two halves whole, the world-model loss (encoder, all T filtering steps, heads) and
    the behaviour loss (all H imagined steps, targets, λ-returns, critic). On a CPU the update is bound by
    per-op dispatch and small elementwise kernels, and one graph fuses them across steps, forward and
    backward; compiling takes minutes (cached on disk). ``scope="step"``: the RSSM observe step, the
    imagination step and the two loss tails, which compile in seconds but fuse less.
    On CUDA they run as CUDA graphs (``mode="reduce-overhead"``) unless ``cudagraphs`` is False (benchmarks time
    both). Each compiled function is set as an instance attribute that shadows its method, so the eager path is
    the same code and the callers do not change."""
    use_persistent_cache()
    graphs = device.type == "cuda" if cudagraphs is None else cudagraphs
    mode = "reduce-overhead" if graphs else None
    if scope == "graph":
        targets = ((world_model, "sequence_loss"), (behavior, "rollout_loss"))
    else:
        targets = (
            (world_model.rssm, "observe_step"),
            (world_model, "objective"),
            (behavior, "imagine_step"),
            (behavior, "objective"),
        )
    for owner, name in targets:
        setattr(owner, name, torch.compile(getattr(owner, name), mode=mode, dynamic=False))
