# Unitree A1 (figures from Unitree's published A1 description; gains and pose as legged_gym's A1).
robot:
  model: ../../assets/robots/a1/a1.xml   # MJCF or URDF; relative to this file
  joints: [FR_hip, FR_thigh, FR_calf, FL_hip, FL_thigh, FL_calf,
           RR_hip, RR_thigh, RR_calf, RL_hip, RL_thigh, RL_calf]
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]   # geoms
  trunk: trunk                                  # body with the free joint
  termination_bodies: [trunk, FR_hip, FL_hip, RR_hip, RL_hip, FR_thigh, FL_thigh, RR_thigh, RL_thigh]
  collision_bodies: [FR_thigh, FL_thigh, RR_thigh, RL_thigh, FR_calf, FL_calf, RR_calf, RL_calf]
  default_pose: [-0.1, 0.8, -1.5, 0.1, 0.8, -1.5, -0.1, 1.0, -1.5, 0.1, 1.0, -1.5]
  torque_limits: [33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5, 33.5]
  kp: 20.0           # N m / rad
  kd: 0.5            # N m s / rad
  action_scale: 0.25 # q_target = q_default + action_scale * action
  spawn_height: 0.42 # m above the terrain
