# Ablations the paper could not run, at both target speeds, 5 seeds each. The grid renames each run by its
# value, e.g. springs_servo_hip_walk_target2.5.
recipes:
  - ../ablations/springs_servo_hip.yaml
  - ../ablations/springs_torque_hip.yaml
  - ../ablations/backdrivable_no_springs.yaml
  - ../ablations/passive_no_joint_springs.yaml
  - ../ablations/passive_sole_pad.yaml
  - ../ablations/torque_sole_pad.yaml
seeds: [0, 1, 2, 3, 4]
grid:
  rewards.forward_velocity.target: [1.5, 2.5]
