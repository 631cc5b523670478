#include "ftquad/env/observation.h"

#include <cmath>

#include <mujoco/mujoco.h>

namespace ftquad {

void build_observation(const ObsSpec& spec, const std::array<double, kNumJoints>& default_pose, const MeasuredState& s,
                       Rng* rng, float* out) {
  auto noise = [rng](double half) { return rng && half > 0 ? rng->uniform(-half, half) : 0.0; };
  float* o = out;
  for (int j = 0; j < kNumJoints; ++j)
    *o++ = static_cast<float>(spec.scale_q * (s.q[j] - default_pose[j] + noise(spec.noise_q)));
  for (int j = 0; j < kNumJoints; ++j)
    *o++ = static_cast<float>(spec.scale_qdot * (s.qdot[j] + noise(spec.noise_qdot)));
  for (int k = 0; k < 2; ++k)
    *o++ = static_cast<float>(spec.scale_gravity * (s.gravity[k] + noise(spec.noise_gravity)));
  for (int f = 0; f < kNumFeet; ++f) *o++ = s.contacts[f] ? 1.0f : 0.0f;
  for (int j = 0; j < kNumJoints; ++j) *o++ = static_cast<float>(spec.scale_action * s.last_action[j]);
  if (s.command)
    for (int k = 0; k < kCommandDim; ++k) *o++ = static_cast<float>(s.command[k]);
  if (spec.angular_velocity)
    for (int k = 0; k < 3; ++k)
      *o++ = static_cast<float>(spec.scale_angular_velocity *
                                (s.angular_velocity[k] + noise(spec.noise_angular_velocity)));
}

std::array<double, 3> body_gravity(const double* quat) {
  mjtNum rot[9];
  mju_quat2Mat(rot, quat);
  return {-rot[6], -rot[7], -rot[8]};  // world -z in the body frame: the third row of body-to-world
}

double yaw_of(const double* q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

}  // namespace ftquad
