# Ablation: the torque model on the compliant soles of presets/ablations/passive_sole_pad.yaml (5 kN/m,
# 20 N·s/m, 20 mm of travel per pad); the paper's feet are rigid.
extends: ../torque_walk.yaml
name: torque_sole_pad_walk
description: Torque model on compliant sole pads (5 kN/m, 20 mm), v_d = 1.5 m/s
passive:
  sole: {type: sole_pad, mounts: [ankle, foot], stiffness: 5000, damping: 20, travel: 0.02}
