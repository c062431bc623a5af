# Ablation the paper could not run: its springs and pneumatic muscles, with the torque model's hip.
# The passive model with its quasi-direct-drive hip replaced by the torque model's high-reduction servo, levels
# included (armature 22.83 kg·m², damping 100 N·m·s/rad, ±753 and ±502 N·m). The servo's damping caps a joint's
# speed at τ/c: at the passive model's ±24 N·m (springs_servo_hip.yaml) that is 0.24 rad/s and the hip cannot
# swing a leg, so that ablation changes the hip's speed as well as its back-drivability. At the torque model's
# levels the cap is 7.5 rad/s, the torque model's own.
extends: ../passive_walk.yaml
name: springs_torque_hip_walk
description: Passive model with the torque model's non-back-drivable servo hip, levels included, v_d = 1.5 m/s
actuators:
  hip: {type: servo, mount: hip, positive: flexion, armature: 22.83, damping: 100, levels: [753, 502, -502, -753]}
