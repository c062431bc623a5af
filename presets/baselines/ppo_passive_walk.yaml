# The model-free baseline on the paper's passive model (walk), from proprioceptive state: PPO (embody/agents/ppo,
# CleanRL's discrete-action defaults) over the same 24 actions and rewards as presets/state/passive_walk.yaml.
# PPO needs more env steps and cheaper updates than DreamerV2: 200,000 steps here.
extends: ../state/passive_walk.yaml
name: ppo_passive_walk
agent:
  type: ppo
train:
  steps: 200000
