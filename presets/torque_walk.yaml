# The paper's torque model walking at v_d = 1.5 m/s: high-reduction servos (Dynamixel PM54-060, 251:1) on the
# hip, knee and ankle, armature 22.83 kg·m² each. Action levels: Table 4 (4 x 3 x 2 = 24 actions).
#
# Joint damping: the paper adds "high viscosity" without a value; we use 100 N·m·s/rad on every servo joint,
# which gives the 22.83 kg·m² rotor a time constant of 22.83 / 100 = 0.23 s. At 300 the damper alone caps the
# knee's flexion and the ankle at 0.84 rad/s and the learned gait is a one-legged hop; docs/physics.md has the
# measurements and says how this choice moves the energy ratio.
#
# Signs: the servos replace the VAS and GAS muscles, so a positive knee torque extends the knee and a positive
# ankle torque plantarflexes the ankle, as the muscles' pulls do; a positive hip torque flexes the hip.
#
# Ankle and foot springs: the paper removes only the pneumatic muscles and their spring-wires, so this model
# keeps the ankle and foot springs of Table 2. The foot (toe) joint has no servo, and without its spring it
# would flap freely; the ankle spring is negligible beside the servo's inertia and damping.
name: torque_walk
description: Torque model (high-reduction servos at hip, knee, ankle; ankle/foot springs kept), v_d = 1.5 m/s
body:
  type: planar_biped
terrain:
  type: slope
  angle: 0
actuators:
  hip: {type: servo, mount: hip, positive: flexion, armature: 22.83, damping: 100, levels: [753, 502, -502, -753]}
  knee: {type: servo, mount: knee, positive: extension, armature: 22.83, damping: 100, levels: [502, 0, -251]}
  ankle:
    {type: servo, mount: ankle, positive: plantarflexion, armature: 22.83, damping: 100, levels: [251, 0]}
passive:
  ankle_spring: {type: joint_spring, mount: ankle, stiffness: 100, damping: 0.1}
  foot_spring: {type: joint_spring, mount: foot, stiffness: 10, damping: 0.2}
observation:
  type: pixels
  width: 64
  height: 64
  grayscale: true
rewards:
  forward_velocity: {target: 1.5, v0: 0.2, weight: auto}
  pelvis_height: {z0: 0.7, weight: 1.0}
control:
  dt: 0.05
  physics_dt: 0.0005  # 0.5 ms: a toe whipping at 15 m/s meets the ground within 7.5 mm (docs/physics.md)
  episode_steps: 500
agent:
  type: dreamerv2
  size: paper
# Paper scale. The paper does not state its budget; 1,000,000 env steps is 2,000 episodes of 500 steps.
# The README's quick start overrides these on the command line (--size tiny --steps ...).
train:
  steps: 1000000
  prefill_episodes: 40
