# The paper's passive model (walk) learning from the paper's camera: 64×64 grayscale pixels, action table and
# rewards unchanged (../passive_walk.yaml), with a DreamerV2 a 2-core CPU can train in about 5 hours
# (benchmarks/walk_from_pixels.py). What differs from the paper-scale preset:
#   agent.size tiny (deter 128, 16×16 categoricals, CNN depth 16) instead of paper (deter 600, 32×32, depth 48);
#   train.steps 200,000 instead of 1,000,000; prefill 5 episodes instead of 40, as presets/state/;
#   train.train_ratio 50 (one 16×50 update every 16 env steps, DreamerV2's Atari train_every) instead of 80.
# Measured on the AMD EPYC of this machine (2 cores, no GPU; process CPU time, 1 torch thread, while a
# benchmark loaded both cores): a tiny pixel update 0.94 s (compile step scope, bf16), a passive env step with
# its 64×64 render 15-21 ms, the policy's act 3.2 ms. 200,000 × (21 + 3.2 + 50/800 × 940) ms = 16,600 s, about
# 4.6 h on one core, plus evaluations and checkpoints; so the torque run fits beside it on the second core.
extends: ../passive_walk.yaml
name: passive_walk_pixels
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 200000
  prefill_episodes: 5
  # 50 replayed steps per env step: 12,500 updates in 200,000 env steps
  train_ratio: 50
