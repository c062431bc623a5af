# Ablation: the passive model without its ankle and foot springs (the muscles' series springs stay).
extends: ../passive_walk.yaml
name: passive_no_joint_springs_walk
description: Passive model without ankle and foot springs, v_d = 1.5 m/s
passive: null
