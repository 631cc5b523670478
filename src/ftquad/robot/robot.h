#pragma once
// Robot description: what a quadruped config names (model file, joint order, feet, bodies,
// gains) and where those parts sit in a compiled MuJoCo model. Another MJCF or URDF plugs
// in through configs/robots/<name>.yaml alone.
#include <mujoco/mujoco.h>

#include <array>
#include <string>
#include <vector>

#include "ftquad/common/config.h"

namespace ftquad {

constexpr int kNumJoints = 12;  // FR, FL, RR, RL x (hip, thigh, calf)
constexpr int kNumFeet = 4;     // FR, FL, RR, RL

// The MuJoCo this build steps ("4.1.0", "2.2.2"), recorded in every run folder, checkpoint,
// exported policy and result: on terrain the versions step the same model differently
// (docs/performance.md), so no ratio may mix them.
inline std::string mujoco_version() { return mj_versionString(); }
// What a file written before the version was recorded came from: Debian's 2.2.2.
constexpr const char* kMujocoUnrecorded = "2.2.2";

struct RobotSpec {
  std::string model;                            // robot.model: MJCF or URDF path
  std::vector<std::string> joints;              // kNumJoints hinge joints, in the order above
  std::vector<std::string> feet;                // kNumFeet foot geoms (or bodies)
  std::string trunk;                            // body carrying the free joint
  std::vector<std::string> termination_bodies;  // their ground contact ends an episode
  std::vector<std::string> collision_bodies;    // their ground contact is penalised
  std::array<double, kNumJoints> default_pose{};
  std::array<double, kNumJoints> torque_limits{};
  double kp = 0, kd = 0, action_scale = 0;
  double spawn_height = 0;  // trunk height above the terrain at reset

  static RobotSpec from_config(const Config& cfg);
};

// Bit flags of a geom's role, for reading contacts in one pass.
enum GeomRole : uint8_t {
  kRoleTerminate = 1,
  kRoleCollision = 2,
  kRoleGround = 4,  // belongs to the world body: terrain
};

// Where the robot's parts are in a compiled model.
struct RobotIndex {
  int trunk_body = -1;
  int root_qpos = -1, root_dof = -1;  // free joint addresses
  std::array<int, kNumJoints> joint{}, qpos{}, dof{};
  std::array<int, kNumJoints> actuator{};  // motor driving the joint, -1: torque via qfrc_applied
  std::array<double, kNumJoints> range_lo{}, range_hi{};
  std::vector<uint8_t> geom_role;  // GeomRole bits per geom
  std::vector<int8_t> geom_foot;   // foot index per geom, -1 for the rest

  // Throws InputError naming the missing or wrong part.
  static RobotIndex resolve(const mjModel* m, const RobotSpec& spec);

  // Applies a joint torque through its motor, or directly where the joint has none.
  void set_torque(mjData* d, int j, double tau) const {
    if (actuator[j] >= 0) d->ctrl[actuator[j]] = tau;
    else d->qfrc_applied[dof[j]] = tau;
  }
  // The joint angles and velocities, in the spec's joint order.
  void joint_positions(const mjData* d, double* q) const {
    for (int j = 0; j < kNumJoints; ++j) q[j] = d->qpos[qpos[j]];
  }
  void joint_velocities(const mjData* d, double* qdot) const {
    for (int j = 0; j < kNumJoints; ++j) qdot[j] = d->qvel[dof[j]];
  }
};

// The robot's contacts with the ground (world-body geoms) in one pass over d->contact.
struct GroundContacts {
  std::array<bool, kNumFeet> feet{};  // foot touches the ground
  int collisions = 0;                 // contacts of collision-body geoms
  bool terminate = false;             // a termination body touches the ground
};
GroundContacts ground_contacts(const mjData* d, const RobotIndex& r);

// Index of a joint name in spec.joints; throws InputError listing the valid names.
int joint_index(const RobotSpec& spec, const std::string& name);

}  // namespace ftquad
