# passive_sea_hip.yaml (the passive model with a series-elastic hip) observed through proprioceptive state, with
# the same CPU-sized DreamerV2 and budget as the paper's bodies in presets/state/, so that
# benchmarks/walk_from_state.py compares it with them on equal terms.
extends: passive_sea_hip.yaml
name: passive_sea_hip_state
observation: {type: state}
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 100000
  prefill_episodes: 5
  # as presets/state/passive_walk.yaml: 16,000 updates in 100,000 env steps
  train_ratio: 128
