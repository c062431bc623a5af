# The ablation presets/ablations/springs_torque_hip.yaml (Passive model with the torque model's servo hip, levels included) observed through proprioceptive state,
# with the same CPU-sized DreamerV2 and budget as the paper's bodies in presets/state/, so that
# benchmarks/walk_from_state.py compares them on equal terms. Body, actuators, action table and rewards: the ablation's.
extends: ../../ablations/springs_torque_hip.yaml
name: springs_torque_hip_walk_state
observation: {type: state}
agent:
  type: dreamerv2
  size: tiny
train:
  steps: 100000
  prefill_episodes: 5
  # as presets/state/passive_walk.yaml: 16,000 updates in 100,000 env steps
  train_ratio: 128
