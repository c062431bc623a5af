# The paper's passive model (pneumatic VAS/GAS with series springs, ankle and foot springs) with a series-elastic
# hip: the same QDD rotor inertia (1.22e-2 kg·m²) and Table 3 torque levels, now behind a 200 N·m/rad spring.
# `extends` is resolved relative to this file, so this recipe runs from any working directory.
extends: ../../../presets/passive_walk.yaml
name: passive_sea_hip
description: Passive model with a series-elastic hip (QDD rotor behind a 200 N·m/rad spring), v_d = 1.5 m/s
actuators:
  hip:
    # Merged into the base's `hip` (mount, armature, levels): every key is restated so that the recipe reads alone.
    type: series_elastic
    mount: hip
    armature: 1.22e-2
    stiffness: 200
    damping: 1.0
    motor_damping: 0.0
    levels: [24, 18, -18, -24]
