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
