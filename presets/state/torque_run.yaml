# The paper's torque model (run) observed through proprioceptive state instead of the camera, with a CPU-sized
# DreamerV2: what a 2-core laptop can train in about an hour (benchmarks/walk_from_state.py). Body, actuators,
# action table and rewards are the paper's preset, unchanged.
extends: ../torque_run.yaml
name: torque_run_state
observation: {type: state}
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 100000
  prefill_episodes: 5
  # 128 replayed steps per env step: 16,000 updates in 100,000 env steps, about 90 minutes per run on one core
  train_ratio: 128
