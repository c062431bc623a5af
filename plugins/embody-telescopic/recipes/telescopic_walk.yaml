# A second body type on the paper's task: a torso on two telescopic spring legs (the spring-loaded inverted
# pendulum), walking at v_d = 1.0 m/s. Built-in components only, on this body's own mounts:
# - hip: the paper's quasi-direct-drive hip motor (armature 1.22e-2 kg·m², Table 3 torque levels);
# - thrust: a quasi_direct_drive on the `leg` slide, so its armature is a reflected mass [kg] and its levels
#   are forces [N] (a back-drivable linear drive, e.g. a QDD on a ball screw); antiphase: one leg pushes at a time;
# - leg_spring: a joint_spring on the `leg` slide [N/m, N·s/m] (the pendulum's spring).
# 4 x 2 = 8 actions.
name: telescopic_walk
description: Telescopic spring legs (hip QDD, leg thrust, leg spring), v_d = 1.0 m/s
body:
  type: telescopic_biped
terrain:
  type: slope
  angle: 0
actuators:
  hip:
    type: quasi_direct_drive
    mount: hip
    armature: 1.22e-2
    levels: [24, 18, -18, -24]
  thrust:
    type: quasi_direct_drive
    mount: leg
    armature: 0.1
    levels: [120, 0]
passive:
  leg_spring: {type: joint_spring, mount: leg, stiffness: 3000, damping: 30}
observation:
  type: pixels
  width: 64
  height: 64
  grayscale: true
rewards:
  forward_velocity: {target: 1.0, v0: 0.2, weight: auto}
  pelvis_height: {z0: 0.7, weight: 1.0}
control:
  dt: 0.05
  physics_dt: 0.0005  # 0.5 ms: a toe whipping at 15 m/s meets the ground within 7.5 mm (docs/physics.md)
  episode_steps: 500
agent:
  type: dreamerv2
  size: paper
train:
  steps: 1000000
  prefill_episodes: 40
