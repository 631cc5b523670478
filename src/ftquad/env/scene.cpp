#include "ftquad/env/scene.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include <tinyxml2.h>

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

// Feet named BODY/CLASS (Menagerie-style models leave their foot geoms unnamed, in a
// `foot` class): the one geom of that class in that body (its own class, else the nearest
// childclass above it, else "main") is the foot. Unnamed, it gets BODY/CLASS as its name in
// the saved model; `feet` gets the name each foot resolves by.
void resolve_class_feet(const std::string& xml_path, std::vector<std::string>& feet) {
  if (std::none_of(feet.begin(), feet.end(), [](const std::string& f) { return f.find('/') != std::string::npos; })) return;
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(xml_path.c_str()) != tinyxml2::XML_SUCCESS) throw InputError("cannot read the robot model back to find its feet");
  std::vector<std::pair<tinyxml2::XMLElement*, std::string>> bodies;  // with the class their geoms default to
  std::function<void(tinyxml2::XMLElement*, const std::string&)> walk = [&](tinyxml2::XMLElement* e, const std::string& cls) {
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      if (tag == "default" || tag == "asset") continue;
      const char* child_class = c->Attribute("childclass");
      if (tag == "body") bodies.emplace_back(c, child_class ? child_class : cls);
      walk(c, child_class ? child_class : cls);
    }
  };
  walk(doc.RootElement(), "main");
  for (auto& foot : feet) {
    const auto at = foot.find('/');
    if (at == std::string::npos) continue;
    const std::string body = foot.substr(0, at), cls = foot.substr(at + 1);
    const auto b = std::find_if(bodies.begin(), bodies.end(),
                                [&](const auto& x) { return x.first->Attribute("name") && body == x.first->Attribute("name"); });
    if (b == bodies.end()) throw InputError("foot '" + foot + "': the robot model has no body '" + body + "'");
    std::vector<tinyxml2::XMLElement*> geoms;
    for (auto* g = b->first->FirstChildElement("geom"); g; g = g->NextSiblingElement("geom"))
      if (cls == (g->Attribute("class") ? g->Attribute("class") : b->second)) geoms.push_back(g);
    if (geoms.size() != 1)
      throw InputError("foot '" + foot + "': body '" + body + "' has " + std::to_string(geoms.size()) + " geoms of class '" + cls +
                       "' (a foot given as BODY/CLASS needs exactly one)");
    if (!geoms[0]->Attribute("name")) geoms[0]->SetAttribute("name", foot.c_str());
    foot = geoms[0]->Attribute("name");
  }
  if (doc.SaveFile(xml_path.c_str()) != tinyxml2::XML_SUCCESS) throw InputError("cannot write the robot model's foot names");
}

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
  RobotSpec resolved = robot;  // feet as the compiled model names them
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
    resolve_class_feet(robot_xml, resolved.feet);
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
  index_ = RobotIndex::resolve(model_.get(), resolved);
}

}  // namespace ftquad
