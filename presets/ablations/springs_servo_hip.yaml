# Ablation the paper could not run: its springs and pneumatic muscles, without back-drivability at the hip.
# The passive model with its quasi-direct-drive hip replaced by the torque model's high-reduction servo
# (armature 22.83 kg·m², damping 100 N·m·s/rad). The hip keeps the passive model's torque levels (±24, ±18 N·m).
# Against the servo's damping those cap the hip at τ/c = 0.24 rad/s, so the hip loses its speed as well as its
# back-drivability: springs_torque_hip.yaml gives it the torque model's levels and its 7.5 rad/s.
extends: ../passive_walk.yaml
name: springs_servo_hip_walk
description: Passive model with a non-back-drivable servo hip, v_d = 1.5 m/s
actuators:
  hip: {type: servo, mount: hip, positive: flexion, armature: 22.83, damping: 100, levels: [24, 18, -18, -24]}
