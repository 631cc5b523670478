#include <gtest/gtest.h>

#include "ftquad/common/error.h"
#include "helpers.h"

namespace ftquad {
namespace {

Scene flat_scene(const EnvSpec& spec) { return Scene(spec.robot, Terrain(spec.terrain), spec.task.physics_dt); }

TEST(Robot, A1ModelMatchesTheReferenceFigures) {
  const EnvSpec spec = test::spec_with({});
  const Scene scene = flat_scene(spec);
  const mjModel* m = scene.model();
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 12.453, 1e-3);
  const RobotIndex& r = scene.robot();
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_GE(r.actuator[j], 0) << spec.robot.joints[j];
    EXPECT_NEAR(m->actuator_ctrlrange[2 * r.actuator[j] + 1], 33.5, 1e-9);
  }
  EXPECT_NEAR(r.range_lo[2], -2.69653, 1e-9);  // FR_calf
  EXPECT_NEAR(r.range_hi[1], 4.18879, 1e-9);   // FR_thigh
  EXPECT_NEAR(r.range_hi[3], 0.802851, 1e-9);  // FL_hip
  int feet = 0;
  for (int g = 0; g < m->ngeom; ++g) feet += r.geom_foot[g] >= 0;
  EXPECT_EQ(feet, kNumFeet);
}

TEST(Robot, UnknownPartsAreNamed) {
  const EnvSpec spec = test::spec_with({"robot.joints=[FR_hip, FR_thigh, FR_knee, FL_hip, FL_thigh, FL_calf, RR_hip, "
                                        "RR_thigh, RR_calf, RL_hip, RL_thigh, RL_calf]"});
  try {
    flat_scene(spec);
    FAIL() << "no error for an unknown joint";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FR_knee"), std::string::npos) << e.what();
  }
}

TEST(Robot, BadModelFilesGiveClearErrors) {
  test::ScratchDir dir;
  const std::string broken = dir.write("broken.xml", "<mujoco><worldbody><body></mujoco>");
  const std::string urdf = dir.write("fixed.urdf",
                                     "<robot name=\"r\"><link name=\"trunk\"><inertial><mass value=\"1\"/>"
                                     "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>"
                                     "</inertial></link></robot>");
  for (const auto& [file, expected] : std::vector<std::pair<std::string, std::string>>{
           {broken, "cannot load robot model"}, {urdf, "trunk"}, {dir.path / "none.xml", "does not exist"}}) {
    const EnvSpec spec = test::spec_with({"robot.model=" + file});
    try {
      flat_scene(spec);
      ADD_FAILURE() << "no error for " << file;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ftquad
