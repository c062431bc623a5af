# Shaping ablation, NOT the paper's result: presets/state/passive_walk.yaml with the paper's reward (r_v + r_h)
# plus impact_penalty, −0.1 per body weight of the step's peak 10 ms vertical ground force above 2 BW. The paper's
# reward alone lands at about 12 (passive) and 22 BW (torque; docs/results/walking.md); this asks whether a
# penalty on hard landings turns the bound into a walk. Needs: pip install -e plugins/embody-impact-penalty
extends: ../../../presets/state/passive_walk.yaml
name: passive_walk_impact_state
description: ABLATION (shaped reward) — the paper's passive model with an impact penalty above 2 BW, v_d = 1.5 m/s
rewards:
  impact_penalty: {type: impact_penalty, threshold: 2.0, weight: 0.1}
