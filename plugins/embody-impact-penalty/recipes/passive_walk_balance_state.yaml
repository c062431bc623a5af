# Shaping ablation, NOT the paper's result: presets/state/passive_walk.yaml with the paper's reward (r_v + r_h)
# plus support_balance, up to −0.5 per control step for a gait that loads one foot only (1 s moving averages of
# each foot's loaded share). Under the paper's reward the torque model hops on one foot in every seed (436 per
# episode, 0.87 a step; docs/results/walking.md); here that hop would earn about 0.37 a step, below an alternating
# run's 0.7. This asks whether the body takes to both feet when a one-footed gait pays for it.
# Needs: pip install -e plugins/embody-impact-penalty
extends: ../../../presets/state/passive_walk.yaml
name: passive_walk_balance_state
description: ABLATION (shaped reward) — the paper's passive model with a support-balance penalty, v_d = 1.5 m/s
rewards:
  support_balance: {type: support_balance, window_steps: 20, weight: 0.5}
