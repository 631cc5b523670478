#include "ftquad/robot/actuators.h"

#include <cmath>
#include <sstream>

#include "ftquad/common/error.h"

namespace ftquad {
namespace {

std::string number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Names the actuator's kind as MJCF would write it.
std::string kind_of(const mjModel* m, int a) {
  const mjtNum* gain = m->actuator_gainprm + a * mjNGAIN;
  const mjtNum* bias = m->actuator_biasprm + a * mjNBIAS;
  const bool fixed_gain = m->actuator_gaintype[a] == mjGAIN_FIXED;
  const bool affine = m->actuator_biastype[a] == mjBIAS_AFFINE;
  std::string s;
  if (fixed_gain && m->actuator_biastype[a] == mjBIAS_NONE) s = "motor";
  else if (fixed_gain && affine && bias[0] == 0 && bias[1] == -gain[0] && bias[2] <= 0)
    s = "position servo (kp " + number(gain[0]) + ")";
  else if (fixed_gain && affine && bias[0] == 0 && bias[1] == 0 && bias[2] == -gain[0])
    s = "velocity servo (kv " + number(gain[0]) + ")";
  else s = "general actuator";
  if (s == "motor" && gain[0] != 1) s += " (gain " + number(gain[0]) + ")";
  const double gear = m->actuator_gear[6 * a];
  if (gear != 1) s += (s.back() == ')' ? ", gear " : " (gear ") + number(gear) + (s.back() == ')' ? "" : ")");
  return s;
}

}  // namespace

std::vector<JointDrive> make_torque_drives(mjModel* m, const RobotSpec& spec) {
  std::vector<JointDrive> drives;
  for (const auto& name : spec.joints) {
    JointDrive d{name, "", "none", false};
    const int joint = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    for (int a = 0; a < m->nu; ++a) {
      if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != joint) continue;
      const char* actuator_name = mj_id2name(m, mjOBJ_ACTUATOR, a);
      d.actuator = actuator_name ? actuator_name : "#" + std::to_string(a);
      d.found = kind_of(m, a);
      if (m->actuator_dyntype[a] != mjDYN_NONE)
        throw InputError(
            "actuator '" + d.actuator + "' on joint '" + name + "' (" + d.found +
            ") has activation dynamics, which would filter ftquad's PD torques: give the joint a <motor> instead");
      mjtNum* gain = m->actuator_gainprm + a * mjNGAIN;
      mjtNum* bias = m->actuator_biasprm + a * mjNBIAS;
      mjtNum* gear = m->actuator_gear + 6 * a;
      const double scale = std::abs(gear[0] * gain[0]);  // joint torque per unit of ctrl, before
      d.converted = m->actuator_gaintype[a] != mjGAIN_FIXED || gain[0] != 1 || m->actuator_biastype[a] != mjBIAS_NONE ||
                    gear[0] != 1;
      if (!d.converted) break;
      const bool servo = m->actuator_biastype[a] != mjBIAS_NONE;
      m->actuator_gaintype[a] = mjGAIN_FIXED;
      m->actuator_biastype[a] = mjBIAS_NONE;
      for (int k = 0; k < mjNGAIN; ++k) gain[k] = k == 0 ? 1 : 0;
      for (int k = 0; k < mjNBIAS; ++k) bias[k] = 0;
      m->actuator_forcerange[2 * a] *= std::abs(gear[0]), m->actuator_forcerange[2 * a + 1] *= std::abs(gear[0]);
      if (servo) m->actuator_ctrllimited[a] = 0;
      else m->actuator_ctrlrange[2 * a] *= scale, m->actuator_ctrlrange[2 * a + 1] *= scale;
      gear[0] = 1;
      break;
    }
    drives.push_back(d);
  }
  return drives;
}

}  // namespace ftquad
