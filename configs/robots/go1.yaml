# Unitree Go1. Model: assets/robots/go1/go1.xml, from Unitree's published Go1 description
# (go1_description in unitree_ros: link offsets, masses, inertias, joint ranges; motor
# limits 23.7 N m for hip and thigh, 35.55 N m for the calf). Gains, action scale and
# default pose as the Go1 configs of legged_gym-based work (walk-these-ways: Kp 20, Kd 0.5,
# scale 0.25); the trunk stands about 0.3 m high in that pose.
robot:
  model: ../../assets/robots/go1/go1.xml   # relative to this file
  joints: [FR_hip, FR_thigh, FR_calf, FL_hip, FL_thigh, FL_calf,
           RR_hip, RR_thigh, RR_calf, RL_hip, RL_thigh, RL_calf]
  feet: [FR_foot, FL_foot, RR_foot, RL_foot]   # geoms
  trunk: trunk
  termination_bodies: [trunk, FR_hip, FL_hip, RR_hip, RL_hip, FR_thigh, FL_thigh, RR_thigh, RL_thigh]
  collision_bodies: [FR_thigh, FL_thigh, RR_thigh, RL_thigh, FR_calf, FL_calf, RR_calf, RL_calf]
  default_pose: [-0.1, 0.8, -1.5, 0.1, 0.8, -1.5, -0.1, 1.0, -1.5, 0.1, 1.0, -1.5]
  torque_limits: [23.7, 23.7, 35.55, 23.7, 23.7, 35.55, 23.7, 23.7, 35.55, 23.7, 23.7, 35.55]
  kp: 20.0
  kd: 0.5
  action_scale: 0.25
  spawn_height: 0.36
