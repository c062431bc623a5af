# Ablation: the passive model on compliant soles. Each foot segment's contact (heel-to-ball and toe) rides on a
# pad of 5 kN/m and 20 N·s/m with 20 mm of travel, like a heel pad or a rubber sole; the paper's feet are rigid.
# On the articulated drop it lowers a 0.44 m/s landing from 5.7 to 3.2 BW (docs/physics.md).
extends: ../passive_walk.yaml
name: passive_sole_pad_walk
description: Passive model on compliant sole pads (5 kN/m, 20 mm), v_d = 1.5 m/s
passive:
  sole: {type: sole_pad, mounts: [ankle, foot], stiffness: 5000, damping: 20, travel: 0.02}
