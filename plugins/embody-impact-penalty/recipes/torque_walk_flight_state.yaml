# Shaping ablation, NOT the paper's result: presets/state/torque_walk.yaml with the paper's reward (r_v + r_h)
# plus flight_penalty, −1 per control step spent with no foot loaded (a step at the target speed earns 1). Every
# gait the paper's reward trains here spends 53–78 % of the time in the air (docs/results/walking.md); a walk
# spends none. This asks whether the body walks when the reward rules out flight.
# Needs: pip install -e plugins/embody-impact-penalty
extends: ../../../presets/state/torque_walk.yaml
name: torque_walk_flight_state
description: ABLATION (shaped reward) — the paper's torque model with a flight penalty, v_d = 1.5 m/s
rewards:
  flight_penalty: {type: flight_penalty, weight: 1.0}
