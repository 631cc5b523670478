#pragma once
// The compiled world: the robot (MJCF or URDF) plus the terrain (a plane when every tile is
// flat, otherwise one heightfield), as one read-only mjModel shared by all envs.
#include <mujoco/mujoco.h>

#include <memory>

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

class Scene {
 public:
  // Throws InputError for a missing or malformed model and for parts the robot config names
  // but the model lacks.
  Scene(const RobotSpec& robot, const Terrain& terrain, double physics_dt);

  const mjModel* model() const { return model_.get(); }
  const RobotIndex& robot() const { return index_; }
  ModelPtr copy_model() const { return ModelPtr(mj_copyModel(nullptr, model_.get())); }

 private:
  ModelPtr model_;
  RobotIndex index_;
};

}  // namespace ftquad
