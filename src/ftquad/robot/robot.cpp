#include "ftquad/robot/robot.h"

#include <algorithm>

#include "ftquad/common/error.h"

namespace ftquad {
namespace {

template <size_t N>
std::array<double, N> fixed(const Config& cfg, const std::string& key) {
  const auto v = cfg.nums(key, N);
  std::array<double, N> out{};
  std::copy(v.begin(), v.end(), out.begin());
  return out;
}

int require_id(const mjModel* m, int type, const std::string& name, const std::string& what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw InputError(what + " '" + name + "' not found in the robot model");
  return id;
}

// `robot.torque_limits: model`: each joint's limit from its actuator in the model file, its
// force range (times the gear), else a torque motor's control range (times gear and gain).
std::array<double, kNumJoints> model_torque_limits(const RobotSpec& s) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(s.model.c_str(), nullptr, error, sizeof error);
  if (!m) throw InputError("'robot.torque_limits: model' cannot load robot model '" + s.model + "': " + error);
  std::array<double, kNumJoints> limits{};
  std::string missing;
  for (int j = 0; j < kNumJoints; ++j) {
    const int joint = mj_name2id(m, mjOBJ_JOINT, s.joints[j].c_str());
    for (int a = 0; a < m->nu && joint >= 0; ++a) {
      if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != joint) continue;
      const double gear = std::abs(m->actuator_gear[6 * a]);
      auto largest = [](const mjtNum* range) { return std::max(std::abs(range[0]), std::abs(range[1])); };
      if (m->actuator_forcelimited[a]) limits[j] = largest(m->actuator_forcerange + 2 * a) * gear;
      else if (m->actuator_ctrllimited[a] && m->actuator_biastype[a] == mjBIAS_NONE)
        limits[j] = largest(m->actuator_ctrlrange + 2 * a) * gear * std::abs(m->actuator_gainprm[a * mjNGAIN]);
    }
    if (!(limits[j] > 0)) missing += (missing.empty() ? "" : ", ") + s.joints[j];
  }
  mj_deleteModel(m);
  if (!missing.empty())
    throw InputError(
        "'robot.torque_limits: model': no force range (nor a torque motor's control range) in the model for " +
        missing + "; give robot.torque_limits as 12 numbers");
  return limits;
}

}  // namespace

RobotSpec RobotSpec::from_config(const Config& cfg) {
  RobotSpec s;
  s.joints = cfg.strs("robot.joints", kNumJoints);
  s.feet = cfg.strs("robot.feet", kNumFeet);
  cfg.read("robot", {{"model", s.model},
                     {"trunk", s.trunk},
                     {"termination_bodies", s.termination_bodies},
                     {"collision_bodies", s.collision_bodies},
                     {"kp", s.kp},
                     {"kd", s.kd},
                     {"action_scale", s.action_scale},
                     {"spawn_height", s.spawn_height}});
  s.default_pose = fixed<kNumJoints>(cfg, "robot.default_pose");
  const YAML::Node limits = cfg.node("robot.torque_limits");
  s.torque_limits = limits.IsScalar() && limits.Scalar() == "model" ? model_torque_limits(s)
                                                                    : fixed<kNumJoints>(cfg, "robot.torque_limits");
  for (double t : s.torque_limits)
    if (!(t > 0)) throw InputError("config key 'robot.torque_limits': every limit must be positive");
  if (s.kp < 0 || s.kd < 0) throw InputError("config keys 'robot.kp' and 'robot.kd' must not be negative");
  return s;
}

int joint_index(const RobotSpec& spec, const std::string& name) {
  const auto it = std::find(spec.joints.begin(), spec.joints.end(), name);
  if (it != spec.joints.end()) return static_cast<int>(it - spec.joints.begin());
  std::string names;
  for (const auto& j : spec.joints) names += (names.empty() ? "" : ", ") + j;
  throw InputError("unknown joint '" + name + "' (joints: " + names + ")");
}

RobotIndex RobotIndex::resolve(const mjModel* m, const RobotSpec& spec) {
  RobotIndex r;
  r.trunk_body = require_id(m, mjOBJ_BODY, spec.trunk, "trunk body");
  const int root_joint = m->body_jntadr[r.trunk_body];
  if (root_joint < 0 || m->jnt_type[root_joint] != mjJNT_FREE)
    throw InputError("trunk body '" + spec.trunk + "' has no free joint (a URDF needs a floating joint to its base)");
  r.root_qpos = m->jnt_qposadr[root_joint];
  r.root_dof = m->jnt_dofadr[root_joint];

  for (int j = 0; j < kNumJoints; ++j) {
    const int id = require_id(m, mjOBJ_JOINT, spec.joints[j], "joint");
    if (m->jnt_type[id] != mjJNT_HINGE) throw InputError("joint '" + spec.joints[j] + "' is not a hinge joint");
    if (!m->jnt_limited[id]) throw InputError("joint '" + spec.joints[j] + "' has no range (limited hinge needed)");
    r.joint[j] = id;
    r.qpos[j] = m->jnt_qposadr[id];
    r.dof[j] = m->jnt_dofadr[id];
    r.range_lo[j] = m->jnt_range[2 * id];
    r.range_hi[j] = m->jnt_range[2 * id + 1];
    r.actuator[j] = -1;
    for (int a = 0; a < m->nu; ++a)
      if (m->actuator_trntype[a] == mjTRN_JOINT && m->actuator_trnid[2 * a] == id) r.actuator[j] = a;
  }

  r.geom_role.assign(m->ngeom, 0);
  r.geom_foot.assign(m->ngeom, -1);
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == 0) r.geom_role[g] |= kRoleGround;
  auto mark_bodies = [&](const std::vector<std::string>& bodies, uint8_t role) {
    for (const auto& name : bodies) {
      const int body = require_id(m, mjOBJ_BODY, name, "body");
      for (int g = 0; g < m->ngeom; ++g)
        if (m->geom_bodyid[g] == body) r.geom_role[g] |= role;
    }
  };
  mark_bodies(spec.termination_bodies, kRoleTerminate);
  mark_bodies(spec.collision_bodies, kRoleCollision);
  // A foot is a geom, or a body whose geoms all count (URDF imports drop geom names).
  for (int f = 0; f < kNumFeet; ++f) {
    const std::string& name = spec.feet[f];
    const int geom = mj_name2id(m, mjOBJ_GEOM, name.c_str());
    const int body = geom < 0 ? mj_name2id(m, mjOBJ_BODY, name.c_str()) : -1;
    if (geom < 0 && body < 0) throw InputError("foot '" + name + "' is neither a geom nor a body of the robot model");
    for (int g = 0; g < m->ngeom; ++g) {
      if (g != geom && m->geom_bodyid[g] != body) continue;
      r.geom_foot[g] = static_cast<int8_t>(f);
      r.geom_role[g] &= ~(kRoleTerminate | kRoleCollision);  // a foot touching ground is walking
    }
  }
  return r;
}

GroundContacts ground_contacts(const mjData* d, const RobotIndex& r) {
  GroundContacts s;
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    const bool ground1 = r.geom_role[g1] & kRoleGround, ground2 = r.geom_role[g2] & kRoleGround;
    if (ground1 == ground2) continue;  // robot-robot or ground-ground
    const int g = ground1 ? g2 : g1;
    if (r.geom_foot[g] >= 0) s.feet[r.geom_foot[g]] = true;
    if (r.geom_role[g] & kRoleTerminate) s.terminate = true;
    if (r.geom_role[g] & kRoleCollision) ++s.collisions;
  }
  return s;
}

}  // namespace ftquad
