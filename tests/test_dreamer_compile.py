"""Compiled DreamerV2 steps compute the same function as the eager ones; fused heads equal separate heads."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from dreamer_fixtures import agent, synthetic_replay

from embody.agents.dreamerv2.heads import stacked_mlp
from embody.agents.dreamerv2.networks import mlp


def _losses(pixels: bool, steps: int = 2, **over: object) -> list[dict[str, float]]:
    ag = agent(pixels, seed=0, **over)
    replay = synthetic_replay(pixels, seed=1, slice_len=ag.cfg.batch_length)
    torch.manual_seed(1)
    batches = [replay.sample(4) for _ in range(steps)]  # different rows: obs_norm's statistics move
    out = []
    for batch in batches:
        torch.manual_seed(5)  # the same noise for both variants
        out.append({k: float(v) for k, v in ag.update(batch).items()})
    return out


# mix 1: the actor's gradient backpropagated through the imagined dynamics; obs_norm: compiled code must read
# the running statistics as they are now, not as they were when it was compiled
# graph with the state encoder compiles for ~2 min on a cold cache: slow-marked; the pixel agent's runs in CI
CASES = [
    pytest.param(False, "graph", 0.0, False, marks=pytest.mark.slow),
    (True, "graph", 0.0, False),
    (False, "step", 0.0, False),
    (False, "step", 1.0, False),
    (False, "step", 0.0, True),
]


@pytest.mark.parametrize(("pixels", "scope", "mix", "norm"), CASES)
def test_compiled_and_eager_updates_give_the_same_losses(pixels: bool, scope: str, mix: float, norm: bool) -> None:
    # `graph` unrolls every filtering and imagined step into one graph: short ones keep its compile in CI short
    short = {"batch_length": 6, "horizon": 3} if scope == "graph" else {}
    eager = _losses(pixels, compile=False, actor_grad_mix=mix, obs_norm=norm, **short)
    compiled = _losses(pixels, compile=True, compile_scope=scope, actor_grad_mix=mix, obs_norm=norm, **short)
    for e, c in zip(eager, compiled, strict=True):  # the second update runs on weights the first one changed
        for key in (
            "model_loss",
            "rec_loss",
            "reward_loss",
            "discount_loss",
            "kl",
            "actor_loss",
            "critic_loss",
        ):
            assert c[key] == pytest.approx(e[key], rel=1e-4, abs=1e-6), key
    assert eager[0]["model_loss"] != eager[1]["model_loss"]  # the weights did change between the two


def test_fused_heads_equal_the_heads_one_by_one() -> None:
    torch.manual_seed(0)
    heads = [mlp(10, 1, 8, 3), mlp(10, 1, 8, 3), mlp(10, 5, 8, 3)]
    x = torch.randn(7, 4, 10)
    for got, head in zip(stacked_mlp(x, heads), heads, strict=True):
        torch.testing.assert_close(got, head(x), rtol=1e-5, atol=1e-6)
    loss = sum(o.sum() for o in stacked_mlp(x, heads[:2]))  # the gradient reaches each head's own weights
    loss.backward()
    ref = [p.grad.clone() for p in heads[0].parameters()]
    heads[0].zero_grad()
    heads[0](x).sum().backward()
    for a, b in zip(ref, heads[0].parameters(), strict=True):
        torch.testing.assert_close(a, b.grad, rtol=1e-5, atol=1e-6)


def test_fused_and_unfused_updates_give_the_same_losses() -> None:
    fused, unfused = _losses(False, fused_heads=True), _losses(False, fused_heads=False)
    for f, u in zip(fused, unfused, strict=True):
        for key in ("model_loss", "actor_loss", "critic_loss", "imag_return"):
            assert f[key] == pytest.approx(u[key], rel=1e-4, abs=1e-6), key


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device")
def test_compiled_update_on_cuda_matches_eager() -> None:
    from dreamer_fixtures import config, specs

    from embody.agents.dreamerv2 import DreamerV2Agent

    out = []
    for compile_ in (False, True):
        torch.manual_seed(0)
        obs, act = specs(True)
        ag = DreamerV2Agent(config(compile=compile_), obs, act, "cuda")
        batch = synthetic_replay(True, seed=1).sample(4)
        torch.manual_seed(5)
        out.append([{k: float(v) for k, v in ag.update(batch).items()} for _ in range(3)][-1])
    for key in ("model_loss", "actor_loss", "critic_loss"):
        assert out[1][key] == pytest.approx(out[0][key], rel=1e-3, abs=1e-5), key


@pytest.mark.parametrize("user_dir", [None, "mine"])
def test_inductor_cache_goes_under_home_unless_the_user_set_one(tmp_path, user_dir: str | None) -> None:
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "TORCHINDUCTOR_CACHE_DIR"} | {"HOME": str(tmp_path)}
    if user_dir:
        env["TORCHINDUCTOR_CACHE_DIR"] = str(tmp_path / user_dir)
    # Importing the agent leaves torch's default alone; building a compiled agent moves the cache under HOME.
    code = (
        "import sys; sys.path.insert(0, sys.argv[1])\n"
        "import torchrl, embody.agents.dreamerv2.agent\n"  # torchrl first: it sets torch's /tmp default
        "from torch._inductor.runtime.cache_dir_utils import cache_dir\nprint(cache_dir())\n"
        "from dreamer_fixtures import agent\nagent(False, compile=True)\nprint(cache_dir())"
    )
    tests = str(Path(__file__).parent)
    out = subprocess.run([sys.executable, "-c", code, tests], env=env, capture_output=True, text=True, check=True)
    at_import, compiled = out.stdout.strip().splitlines()[-2:]
    from torch._inductor.runtime.cache_dir_utils import default_cache_dir

    assert at_import == (str(tmp_path / user_dir) if user_dir else default_cache_dir())
    assert compiled == str(tmp_path / (user_dir or ".cache/embody/torchinductor"))
