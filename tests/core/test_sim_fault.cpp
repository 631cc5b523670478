// Faults inside the simulation end the env's episode, are counted by cause, and never end
// the process (training and evaluation go on).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "ftquad/env/sim_fault.h"
#include "helpers.h"

namespace ftquad {
namespace {

int64_t count(const VecEnv& env, SimFault f) { return env.sim_faults()[static_cast<int>(f)]; }

int64_t total(const VecEnv& env) {
  int64_t n = 0;
  for (const int64_t c : env.sim_faults()) n += c;
  return n;
}

// A box on a plane.
ModelPtr box_model(const test::ScratchDir& dir) {
  const std::string path = dir.write("box.xml",
                                     "<mujoco><worldbody><geom type=\"plane\" size=\"1 1 .1\"/>"
                                     "<body pos=\"0 0 .2\"><freejoint/><geom type=\"box\" size=\".1 .1 .1\"/>"
                                     "</body></worldbody></mujoco>");
  char error[512] = "";
  ModelPtr m(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
  EXPECT_TRUE(m) << error;
  return m;
}

TEST(SimFault, AMujocoErrorIsCaughtAndTheDataWorksAgainAfterAReset) {
  install_mujoco_handlers();
  test::ScratchDir dir;
  ModelPtr tiny = box_model(dir);
  ASSERT_TRUE(tiny);
  // Scratch memory too small for one step: MuJoCo's "Stack overflow" (MuJoCo 3 and 4 size
  // it in bytes, as the arena).
#if mjVERSION_HEADER >= 300
  tiny->narena = 10 * sizeof(mjtNum);
#else
  tiny->nstack = 10;
#endif
  DataPtr d(mj_makeData(tiny.get()));
  ASSERT_TRUE(d);
  EXPECT_FALSE(guarded(mj_step, tiny.get(), d.get()));
  EXPECT_EQ(step_fault(tiny.get(), d.get(), false), SimFault::kMujocoError);

  ModelPtr roomy = box_model(dir);  // the process is still here, and steps on
  DataPtr e(mj_makeData(roomy.get()));
  clear_warnings(e.get());
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(guarded(mj_step, roomy.get(), e.get()));
  EXPECT_EQ(step_fault(roomy.get(), e.get(), true), std::nullopt);
  EXPECT_LT(e->qpos[2], 0.2);  // it fell towards the plane
}

TEST(SimFault, ANaNWrittenIntoTheStateEndsTheEpisodeAndIsCountedAsMujocosReset) {
  VecEnv env(test::spec_with({"randomization.enabled=false"}), 2, 1, 3);
  const float zero[2 * kNumJoints] = {};
  env.step(zero);
  ASSERT_EQ(total(env), 0);
  const_cast<mjData*>(env.data(1))->qpos[env.scene().robot().qpos[3]] = std::numeric_limits<double>::quiet_NaN();
  env.step(zero);
  EXPECT_FALSE(env.done()[0]);
  EXPECT_TRUE(env.done()[1]);
  EXPECT_FALSE(env.timeout()[1]);
  EXPECT_EQ(env.reward()[1], 0.0f);
  EXPECT_EQ(count(env, SimFault::kBadState), 1);
  EXPECT_EQ(total(env), 1);
  for (int k = 0; k < 2 * kObsDim; ++k) EXPECT_TRUE(std::isfinite(env.obs()[k])) << k;
  for (int s = 0; s < 20; ++s) env.step(zero);  // the new episode runs clean
  EXPECT_EQ(total(env), 1);
}

}  // namespace
}  // namespace ftquad
