# The paper's passive model running at v_d = 2.5 m/s: the walking recipe with a faster target.
extends: passive_walk.yaml
name: passive_run
description: Passive model, v_d = 2.5 m/s
rewards:
  forward_velocity: {target: 2.5}
