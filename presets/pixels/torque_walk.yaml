# The paper's torque model (walk) learning from the paper's camera: 64×64 grayscale pixels, action table and
# rewards unchanged (../torque_walk.yaml), with a DreamerV2 a 2-core CPU can train in about 5 hours
# (benchmarks/walk_from_pixels.py --torque). What differs from the paper-scale preset:
#   agent.size tiny (deter 128, 16×16 categoricals, CNN depth 16) instead of paper (deter 600, 32×32, depth 48);
#   train.steps 200,000 instead of 1,000,000; prefill 5 episodes instead of 40, as presets/state/;
#   train.train_ratio 50 (one 16×50 update every 16 env steps, DreamerV2's Atari train_every) instead of 80.
# Measured on the AMD EPYC of this machine (2 cores, no GPU; process CPU time, 1 torch thread, while a
# benchmark loaded both cores): a tiny pixel update 0.94 s (compile step scope, bf16), a torque env step with
# its 64×64 render 8.4 ms, the policy's act 3.2 ms. 200,000 × (8.4 + 3.2 + 50/800 × 940) ms = 14,100 s, about
# 3.9 h on one core, plus evaluations and checkpoints; the same ratio as the passive preset, so the two compare.
extends: ../torque_walk.yaml
name: torque_walk_pixels
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 200000
  prefill_episodes: 5
  # 50 replayed steps per env step: 12,500 updates in 200,000 env steps
  train_ratio: 50
