# The paper's passive model walking at v_d = 1.5 m/s.
# Pneumatic VAS and GAS muscles with series springs (Table 2), ankle and foot springs, and a back-drivable
# quasi-direct-drive hip (armature 1.22e-2 kg·m²). Action levels: Table 3 (3 x 2 x 4 = 24 actions).
name: passive_walk
description: Passive model (pneumatic muscles with series springs, ankle/foot springs, QDD hip), v_d = 1.5 m/s
body:
  type: planar_biped
terrain:
  type: slope
  angle: 0
actuators:
  vas:
    type: pneumatic_spring
    origin: vas.origin
    route: [knee.wrap@knee.front]
    insertion: vas.insertion
    stiffness: 8000
    damping: 100
    travel: 0.08  # a 400 N pull stretches the 8000 N/m spring 50 mm
    pulls: knee extension
    levels: [400, 0, -400]
  gas:
    type: pneumatic_spring
    origin: gas.origin
    route: [knee.wrap@knee.back, gas.via]
    insertion: gas.insertion
    stiffness: 3000
    damping: 100
    travel: 0.16  # a 400 N pull stretches the 3000 N/m spring 133 mm
    pulls: ankle plantarflexion, knee flexion
    levels: [0, -400]
  hip:
    type: quasi_direct_drive
    mount: hip
    positive: flexion
    armature: 1.22e-2
    levels: [24, 18, -18, -24]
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
