# The ablation presets/ablations/passive_sole_pad.yaml (its body on compliant sole pads) observed through proprioceptive state,
# with the same CPU-sized DreamerV2 and budget as the paper's bodies in presets/state/, so that
# benchmarks/walk_from_state.py compares them on equal terms. Body, actuators, action table and rewards: the ablation's.
extends: ../../ablations/passive_sole_pad.yaml
name: passive_sole_pad_walk_state
observation: {type: state}
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 100000
  prefill_episodes: 5
  # as presets/state/passive_walk.yaml: 16,000 updates in 100,000 env steps
  train_ratio: 128
