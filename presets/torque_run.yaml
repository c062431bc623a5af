# The paper's torque model running at v_d = 2.5 m/s: the walking recipe with a faster target.
extends: torque_walk.yaml
name: torque_run
description: Torque model, v_d = 2.5 m/s
rewards:
  forward_velocity: {target: 2.5}
