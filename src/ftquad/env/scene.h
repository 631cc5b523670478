#pragma once
// The compiled world: the robot (MJCF or URDF) plus the terrain (a plane when every tile is
// flat, otherwise one heightfield), as one read-only mjModel shared by all envs.
#include <mujoco/mujoco.h>

#include <memory>
#include <string>

#include "ftquad/robot/robot.h"
#include "ftquad/terrain/terrain.h"

namespace ftquad {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// The scene file that Scene loads, for a robot saved beside it as robot.xml: the robot, the
// contact and constraint limits, and the terrain geom (a plane when every tile is flat, else a
// heightfield). A heightfield's elevations are not in the file: sample h goes into the model
// after loading as (h - lo) / range.
struct SceneFile {
  std::string xml;
  float lo = 0, range = 1;
};
SceneFile scene_file(const Terrain& terrain);

class Scene {
 public:
  // Throws InputError for a missing or malformed model and for parts the robot config names
  // but the model lacks.
  // nativeccd false: MuJoCo 3+ collides with libccd, as 2.2.2 does (which has nothing else).
  Scene(const RobotSpec& robot, const Terrain& terrain, double physics_dt, bool nativeccd = true);

  const mjModel* model() const { return model_.get(); }
  const RobotIndex& robot() const { return index_; }
  ModelPtr copy_model() const { return ModelPtr(mj_copyModel(nullptr, model_.get())); }

 private:
  ModelPtr model_;
  RobotIndex index_;
};

}  // namespace ftquad
