#pragma once
// o_t from one robot's measured state. The env and the deployed controller both build their
// observations with this function, so what a policy sees on a robot is, by construction,
// what it saw in training (without the training noise).
#include <array>

#include "ftquad/common/rng.h"
#include "ftquad/env/env_config.h"

namespace ftquad {

// What a robot measures, in the robot's joint order.
struct MeasuredState {
  const double* q;                // kNumJoints joint angles, rad
  const double* qdot;             // kNumJoints joint velocities, rad/s
  std::array<double, 3> gravity;  // unit gravity direction in the body frame
  const std::array<bool, kNumFeet>& contacts;
  const float* last_action;                  // kNumJoints raw policy outputs of the previous step
  const double* command = nullptr;           // kCommandDim (vx, vy, yaw rate), or none
  const double* angular_velocity = nullptr;  // 3, rad/s, body frame (an IMU's gyroscope)
};

// Writes o_t (kObsDim floats, then the command's kCommandDim where the state has one,
// unscaled and never noised, then the angular velocity where `spec` asks for it: layout in
// env_config.h) to `out`. With `rng` it adds the uniform noise of `spec` (training); without
// it none (deployment).
void build_observation(const ObsSpec& spec, const std::array<double, kNumJoints>& default_pose, const MeasuredState& s,
                       Rng* rng, float* out);

// Unit gravity direction in the body frame from the base orientation quaternion (w, x, y, z,
// body to world), as an IMU reports it.
std::array<double, 3> body_gravity(const double* quat);
// Heading (rad, about world z) of the same quaternion. VecEnv takes it from the rotation
// matrix it already has, which can differ from this in the last bit.
double yaw_of(const double* quat);

}  // namespace ftquad
