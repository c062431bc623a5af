# Ablation the paper could not run: back-drivable motors without any springs.
# The torque model's three joints driven by quasi-direct-drive motors (armature 1.22e-2 kg·m²) and no ankle
# spring. The torque levels are the torque model's scaled by 24/753, the ratio of the two models' peak hip
# torques, so that the hips match the passive model's. The toe keeps its spring: it has no motor.
extends: ../torque_walk.yaml
name: backdrivable_no_springs_walk
description: Quasi-direct-drive hip, knee and ankle; no ankle spring, v_d = 1.5 m/s
actuators:
  hip: {type: quasi_direct_drive, mount: hip, positive: flexion, armature: 1.22e-2, damping: 0, levels: [24, 16, -16, -24]}
  knee: {type: quasi_direct_drive, mount: knee, positive: extension, armature: 1.22e-2, damping: 0, levels: [16, 0, -8]}
  ankle: {type: quasi_direct_drive, mount: ankle, positive: plantarflexion, armature: 1.22e-2, damping: 0, levels: [8, 0]}
passive:
  ankle_spring: null
