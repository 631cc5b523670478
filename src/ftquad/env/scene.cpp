#include "ftquad/env/scene.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/robot/actuators.h"

namespace fs = std::filesystem;

namespace ftquad {
namespace {

// mj_saveLastXML keeps global state: one loader at a time.
std::mutex& loader_mutex() {
  static std::mutex m;
  return m;
}

void quiet_warning(const char*) {}

constexpr int kMaxConstraintRows = 200;
constexpr int kMaxContacts = 50;
constexpr int kStack = 50000;  // per-env warnings are read from mjData::warning instead

// A scratch folder that removes itself.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ftquad_scene_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw InputError("cannot create a temporary folder for the scene");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

ModelPtr load(const std::string& file, const std::string& what) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(file.c_str(), nullptr, error, sizeof(error));
  if (!m) throw InputError("cannot load " + what + " '" + file + "': " + error);
  return ModelPtr(m);
}

// The terrain geom: a plane for all-flat terrain, else a heightfield placed so that its
// lowest sample sits at the lowest terrain height.
std::string terrain_xml(const Terrain& terrain, float* lo_out, float* range_out) {
  std::ostringstream xml;
  const auto& h = terrain.heights();
  const float lo = *std::min_element(h.begin(), h.end());
  const float range = std::max(*std::max_element(h.begin(), h.end()) - lo, 1e-3f);
  *lo_out = lo;
  *range_out = range;
  const char* geom_common = "contype=\"1\" conaffinity=\"1\" condim=\"3\" rgba=\"0.55 0.6 0.65 1\"";
  if (terrain.is_flat()) {
    xml << "<worldbody><geom name=\"terrain\" type=\"plane\" size=\"0 0 0.05\" " << geom_common << "/></worldbody>";
    return xml.str();
  }
  const double res = terrain.spec().resolution;
  const double half_x = 0.5 * (terrain.nx() - 1) * res, half_y = 0.5 * (terrain.ny() - 1) * res;
  const auto o = terrain.origin();
  xml << "<asset><hfield name=\"terrain\" nrow=\"" << terrain.ny() << "\" ncol=\"" << terrain.nx() << "\" size=\"" << half_x
      << " " << half_y << " " << range << " 1\"/></asset>"
      << "<worldbody><geom name=\"terrain\" type=\"hfield\" hfield=\"terrain\" pos=\"" << o[0] + half_x << " "
      << o[1] + half_y << " " << lo << "\" " << geom_common << "/></worldbody>";
  return xml.str();
}

}  // namespace

Scene::Scene(const RobotSpec& robot, const Terrain& terrain, double physics_dt) {
  if (!fs::exists(robot.model)) throw InputError("robot model '" + robot.model + "' (config key 'robot.model') does not exist");
  mju_user_warning = quiet_warning;
  TempDir dir;
  float lo = 0, range = 1;
  {
    std::lock_guard<std::mutex> lock(loader_mutex());
    // MJCF or URDF in, MJCF out: the scene includes the robot as MuJoCo saved it.
    ModelPtr bare = load(robot.model, "robot model");
    char error[1024] = "";
    const std::string robot_xml = (dir.path / "robot.xml").string();
    if (!mj_saveLastXML(robot_xml.c_str(), bare.get(), error, sizeof(error)))
      throw InputError("cannot convert robot model '" + robot.model + "': " + error);
    const std::string scene_xml = (dir.path / "scene.xml").string();
    // MuJoCo's default sizes (500 constraint rows, 100 contacts) make it reserve a 10 MB
    // stack per mjData that mj_resetData clears on every reset. A quadruped on rough ground
    // was seen using at most 18 contacts and 72 rows; overflowing only drops contacts.
    std::ofstream(scene_xml) << "<mujoco model=\"ftquad_scene\"><include file=\"robot.xml\"/>"
                             << "<size njmax=\"" << kMaxConstraintRows << "\" nconmax=\"" << kMaxContacts << "\" nstack=\"" << kStack << "\"/>"
                             << terrain_xml(terrain, &lo, &range) << "</mujoco>\n";
    model_ = load(scene_xml, "scene for robot model");
    // Said once per process and actuator: every env of a run loads the same model.
    static std::set<std::string> noted;
    for (const JointDrive& d : make_torque_drives(model_.get(), robot))
      if (d.converted && noted.insert(robot.model + "/" + d.actuator).second)
        std::cerr << "ftquad: robot model '" << robot.model << "': actuator '" << d.actuator << "' on joint '" << d.joint
                  << "' is a " << d.found << "; made a torque motor (gain 1, no bias, gear 1), as ftquad's PD writes torques\n";
  }
  model_->opt.timestep = physics_dt;
  if (!terrain.is_flat()) {
    const auto& h = terrain.heights();
    float* data = model_->hfield_data + model_->hfield_adr[0];
    for (size_t i = 0; i < h.size(); ++i) data[i] = (h[i] - lo) / range;
  }
  index_ = RobotIndex::resolve(model_.get(), robot);
}

}  // namespace ftquad
