#pragma once
// Domain randomisation, drawn per env at each reset, and the per-env model values that go
// with it. All envs share one compiled model; each worker thread owns a copy of it, and
// before stepping an env the worker writes that env's values into its copy (write_env_model).
// The copies cost one mjModel per thread (the heightfield dominates) and the writes a few
// hundred doubles per env per control step; no value can leak from one env to the next
// because every value that any env changes is rewritten for every env.
#include <mujoco/mujoco.h>

#include <array>
#include <utility>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/common/rng.h"
#include "ftquad/env/failure.h"
#include "ftquad/robot/robot.h"

namespace ftquad {

struct RandomizationSpec {
  bool enabled{};
  std::pair<double, double> payload_mass, payload_com, link_mass_scale, motor_strength, friction;
  double nominal_friction{};  // used when randomisation is off

  static RandomizationSpec from_config(const Config& cfg);
};

// The randomised dynamics of one env. The first 16 values are the privileged d:
// payload mass, payload COM (x, y), motor strength (12), friction. link_mass_scale is
// randomised but kept out of d, as an unobserved disturbance.
struct DomainParams {
  static constexpr int kDim = 16;
  double payload_mass = 0;                          // kg added to the trunk
  std::array<double, 2> payload_com{};              // m, shift of the trunk COM in its frame (x, y)
  std::array<double, kNumJoints> motor_strength{};  // multiplies every motor's torque
  double friction = 1;                              // sliding friction of every geom
  double link_mass_scale = 1;                       // scales mass and inertia of every leg link

  static DomainParams nominal(const RandomizationSpec& spec);
  static DomainParams sample(const RandomizationSpec& spec, Rng& rng);
  void write_privileged(float* d) const;  // kDim values
};

// The scene's values before any env changed them, to write per-env values from.
struct ModelBaseline {
  std::vector<double> body_mass, body_inertia, body_ipos, jnt_range, jnt_solref, jnt_solimp;
  int trunk_body = 0;
  std::vector<int> leg_bodies;

  ModelBaseline(const mjModel* m, const RobotIndex& robot);
};

// Writes one env's masses, COM, friction and (for its active locks) joint ranges into m.
void write_env_model(const ModelBaseline& base, const RobotIndex& robot, const FailureSpec& failure_spec,
                     const DomainParams& params, const FailureState& failures, mjModel* m);

}  // namespace ftquad
