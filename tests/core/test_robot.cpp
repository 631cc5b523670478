#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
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
  const EnvSpec spec =
      test::spec_with({"robot.joints=[FR_hip, FR_thigh, FR_knee, FL_hip, FL_thigh, FL_calf, RR_hip, "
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

namespace ftquad {
namespace {

// An A1-like URDF written from the A1's published figures: primitive shapes, a floating
// joint to the trunk, feet as links of their own (kept by MuJoCo's fusestatic="false").
std::string a1_urdf() {
  std::ostringstream u;
  auto inertial = [&](double mass, const std::string& com, double i) {
    u << "<inertial><origin xyz=\"" << com << "\"/><mass value=\"" << mass << "\"/><inertia ixx=\"" << i << "\" iyy=\""
      << i << "\" izz=\"" << i << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  };
  auto joint = [&](const std::string& name, const std::string& parent, const std::string& xyz, const std::string& axis,
                   double lo, double hi) {
    u << "<joint name=\"" << name << "\" type=\"revolute\"><parent link=\"" << parent << "\"/><child link=\"" << name
      << "\"/><origin xyz=\"" << xyz << "\"/><axis xyz=\"" << axis << "\"/><limit lower=\"" << lo << "\" upper=\"" << hi
      << "\" effort=\"33.5\" velocity=\"21\"/><dynamics damping=\"0.01\"/></joint>";
  };
  u << "<robot name=\"a1_urdf\"><mujoco><compiler fusestatic=\"false\" discardvisual=\"true\"/></mujoco>"
    << "<link name=\"world\"/><joint name=\"floating\" type=\"floating\"><parent link=\"world\"/><child "
       "link=\"trunk\"/></joint>"
    << "<link name=\"trunk\">";
  inertial(4.713, "0 0.0041 -0.0005", 0.03);
  u << "<collision><geometry><box size=\"0.267 0.194 0.114\"/></geometry></collision></link>";
  for (const std::string leg : {"FR", "FL", "RR", "RL"}) {
    const double sx = leg[0] == 'F' ? 1 : -1, sy = leg[1] == 'L' ? 1 : -1;
    joint(leg + "_hip", "trunk", std::to_string(0.183 * sx) + " " + std::to_string(0.047 * sy) + " 0", "1 0 0",
          -0.802851, 0.802851);
    u << "<link name=\"" << leg << "_hip\">";
    inertial(0.696, "0 0 0", 0.0006);
    u << "</link>";
    joint(leg + "_thigh", leg + "_hip", "0 " + std::to_string(0.08505 * sy) + " 0", "0 1 0", -1.0472, 4.18879);
    u << "<link name=\"" << leg << "_thigh\">";
    inertial(1.013, "0 0 -0.027", 0.005);
    u << "<collision><origin xyz=\"0 0 -0.09\"/><geometry><cylinder radius=\"0.015\" "
         "length=\"0.18\"/></geometry></collision></link>";
    joint(leg + "_calf", leg + "_thigh", "0 0 -0.2", "0 1 0", -2.69653, -0.916298);
    u << "<link name=\"" << leg << "_calf\">";
    inertial(0.216, "0 0 -0.13", 0.003);
    u << "<collision><origin xyz=\"0 0 -0.09\"/><geometry><cylinder radius=\"0.01\" "
         "length=\"0.18\"/></geometry></collision></link>"
      << "<joint name=\"" << leg << "_foot_fixed\" type=\"fixed\"><parent link=\"" << leg << "_calf\"/><child link=\""
      << leg << "_foot\"/><origin xyz=\"0 0 -0.2\"/></joint><link name=\"" << leg << "_foot\">";
    inertial(0.01, "0 0 0", 1e-6);
    u << "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link>";
  }
  u << "</robot>";
  return u.str();
}

TEST(Robot, AUrdfQuadrupedPlugsInThroughConfigAlone) {
  test::ScratchDir dir;
  const std::string urdf = dir.write("a1.urdf", a1_urdf());
  VecEnv env(test::spec_with({"robot.model=" + urdf, "robot.feet=[FR_foot, FL_foot, RR_foot, RL_foot]",
                              "randomization.enabled=false"}),
             1, 1, 1);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(env.scene().robot().actuator[j], -1);  // torque via qfrc_applied
  const float stand[kNumJoints] = {};
  for (int s = 0; s < 100; ++s) {
    env.step(stand);
    ASSERT_FALSE(env.done()[0]) << "fell at step " << s;
  }
  EXPECT_GT(env.data(0)->qpos[2], 0.2);
  for (bool c : env.contacts(0)) EXPECT_TRUE(c);
}

// The A1's MJCF with each joint's <motor> replaced by `actuator` (a format string with
// %s for the joint's name).
std::string a1_with_actuators(const std::string& actuator) {
  std::ifstream in(test::source_path("assets/robots/a1/a1.xml"));
  std::string xml(std::istreambuf_iterator<char>(in), {});
  const std::string lo = xml.substr(0, xml.find("<actuator>")), hi = xml.substr(xml.find("</actuator>"));
  std::string acts = "<actuator>";
  for (const char* leg : {"FR", "FL", "RR", "RL"})
    for (const char* part : {"hip", "thigh", "calf"}) {
      const std::string name = std::string(leg) + "_" + part;
      std::string a = actuator;
      for (size_t at; (at = a.find("%s")) != std::string::npos;) a.replace(at, 2, name);
      acts += a;
    }
  return lo + acts + hi;
}

// Joint angles of the robot under the same actions, 50 control steps, in a model file.
std::vector<double> trajectory(const std::string& model, const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all = {"robot.model=" + model, "randomization.enabled=false"};
  all.insert(all.end(), sets.begin(), sets.end());
  VecEnv env(test::spec_with(all), 1, 1, 3);
  std::vector<double> q;
  float action[kNumJoints];
  for (int s = 0; s < 50; ++s) {
    for (int j = 0; j < kNumJoints; ++j) action[j] = static_cast<float>(std::sin(0.3 * s + j));
    env.step(action);
    const auto angles = test::joint_angles(env, 0);
    q.insert(q.end(), angles.begin(), angles.end());
  }
  return q;
}

// Menagerie's Unitree models drive joints with <position> servos (kp 100): ftquad's PD
// torque written into their ctrl would be read as a target angle. Made torque motors at
// load, they move the robot exactly as the A1's own motors do, and zero torque is limp.
TEST(Robot, ServosAndGearedMotorsAreMadeTorqueMotorsThatDriveAsTheA1sOwn) {
  test::ScratchDir dir;
  const std::string servo =
      dir.write("servo.xml", a1_with_actuators("<position name=\"%s\" joint=\"%s\" kp=\"100\" ctrlrange=\"-1 1\"/>"));
  const std::string geared = dir.write(
      "geared.xml", a1_with_actuators("<motor name=\"%s\" joint=\"%s\" gear=\"4\" ctrlrange=\"-8.375 8.375\"/>"));
  const auto own = trajectory(test::source_path("assets/robots/a1/a1.xml"));
  EXPECT_EQ(trajectory(servo), own);
  EXPECT_EQ(trajectory(geared), own);
  // Zero torque commanded (kp = kd = 0): the servo model folds like the A1, not toward 0 rad.
  const auto limp = trajectory(servo, {"robot.kp=0", "robot.kd=0"});
  EXPECT_EQ(limp, trajectory(test::source_path("assets/robots/a1/a1.xml"), {"robot.kp=0", "robot.kd=0"}));
  EXPECT_LT(limp[limp.size() - kNumJoints + 2], -1.6) << "FR_calf folds past its default -1.5 rad, not toward 0";
}

// Menagerie-style feet: unnamed geoms of a `foot` class inside the calf bodies, named in the
// config as BODY/CLASS. They stand and move the robot as the A1's named feet do.
TEST(Robot, FeetGivenAsBodyAndGeomClassNeedNoEditOfTheModel) {
  test::ScratchDir dir;
  std::string xml = a1_with_actuators("<motor name=\"%s\" joint=\"%s\"/>");
  for (const char* leg : {"FR", "FL", "RR", "RL"}) {
    const std::string named = "<geom name=\"" + std::string(leg) + "_foot\" class=\"foot\"/>";
    xml.replace(xml.find(named), named.size(), "<geom class=\"foot\"/>");
  }
  const std::string model = dir.write("unnamed_feet.xml", xml);
  const std::string feet = "robot.feet=[FR_calf/foot, FL_calf/foot, RR_calf/foot, RL_calf/foot]";
  EXPECT_EQ(trajectory(model, {feet}), trajectory(test::source_path("assets/robots/a1/a1.xml")));
  VecEnv env(test::spec_with({"robot.model=" + model, feet, "randomization.enabled=false"}), 1, 1, 1);
  const float stand[kNumJoints] = {};
  for (int s = 0; s < 100; ++s) env.step(stand);
  for (bool c : env.contacts(0)) EXPECT_TRUE(c) << "every foot on the ground";
  for (const auto& [bad, why] :
       {std::pair{"FR_calf/toe", "0 geoms of class 'toe'"}, std::pair{"FR_knee/foot", "no body 'FR_knee'"}}) {
    try {
      VecEnv wrong(test::spec_with({"robot.model=" + model,
                                    std::string("robot.feet=[") + bad + ", FL_calf/foot, RR_calf/foot, RL_calf/foot]"}),
                   1, 1, 1);
      ADD_FAILURE() << bad << " was taken";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
}

// A Menagerie-style A1: position servos, unnamed foot geoms of a foot class, and visual
// meshes that are not on disk (the model copied without its assets/). By config alone it
// moves exactly as the A1 (servos made torque motors, feet found by class, geoms for looks
// skipped); a missing mesh something collides with is an error naming the file.
TEST(Robot, AMenagerieStyleA1PlugsInByConfigAloneAndMovesAsTheA1) {
  test::ScratchDir dir;
  std::string xml = a1_with_actuators("<position name=\"%s\" joint=\"%s\" kp=\"100\" ctrlrange=\"-1 1\"/>");
  for (const char* leg : {"FR", "FL", "RR", "RL"}) {
    const std::string named = "<geom name=\"" + std::string(leg) + "_foot\" class=\"foot\"/>";
    xml.replace(xml.find(named), named.size(), "<geom class=\"foot\"/>");
  }
  auto insert_after = [&xml](const std::string& at, const std::string& text) {
    xml.insert(xml.find(at) + at.size(), text);
  };
  insert_after("<default>",
               "<default class=\"visual\"><geom type=\"mesh\" contype=\"0\" conaffinity=\"0\" group=\"2\"/></default>");
  xml.replace(xml.find("autolimits=\"true\"/>"), 19, "autolimits=\"true\" meshdir=\"assets\"/>");
  xml.insert(xml.find("<worldbody>"),
             "<asset><mesh name=\"trunk\" file=\"trunk.stl\"/><mesh file=\"calf.stl\"/></asset>");
  insert_after("<geom name=\"trunk\" type=\"box\" size=\"0.1335 0.097 0.057\"/>",
               "<geom class=\"visual\" mesh=\"trunk\"/>");
  insert_after("<geom name=\"FR_calf\" class=\"calf\"/>", "<geom class=\"visual\" mesh=\"calf\"/>");
  const std::string model = dir.write("menagerie_style.xml", xml);
  const std::string feet = "robot.feet=[FR_calf/foot, FL_calf/foot, RR_calf/foot, RL_calf/foot]";
  EXPECT_EQ(trajectory(model, {feet}), trajectory(test::source_path("assets/robots/a1/a1.xml")));

  std::string colliding = xml;
  const std::string visual = "<geom class=\"visual\" mesh=\"trunk\"/>";
  colliding.replace(colliding.find(visual), visual.size(), "<geom type=\"mesh\" mesh=\"trunk\"/>");
  try {
    VecEnv env(test::spec_with({"robot.model=" + dir.write("colliding.xml", colliding), feet}), 1, 1, 1);
    ADD_FAILURE() << "a missing collision mesh was skipped";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trunk.stl"), std::string::npos) << e.what();
  }
}

// `robot.torque_limits: model` reads each joint's limit from its actuator: a force range (as
// servos carry), else a torque motor's control range.
TEST(Robot, TorqueLimitsCanComeFromTheModel) {
  const std::string go1 = "configs/train/go1/failure_jt_cnn.yaml";
  EXPECT_EQ(RobotSpec::from_config(test::config_with({"robot.torque_limits=model"}, go1)).torque_limits,
            RobotSpec::from_config(test::config_with({}, go1)).torque_limits)
      << "the Go1's motors' control ranges are its limits";
  test::ScratchDir dir;
  const std::string servo = dir.write(
      "servo.xml", a1_with_actuators("<position name=\"%s\" joint=\"%s\" kp=\"100\" forcerange=\"-33.5 33.5\"/>"));
  EXPECT_EQ(trajectory(servo, {"robot.torque_limits=model"}), trajectory(test::source_path("assets/robots/a1/a1.xml")));
  const std::string bare = dir.write("bare.xml", a1_with_actuators("<position name=\"%s\" joint=\"%s\" kp=\"100\"/>"));
  try {
    RobotSpec::from_config(test::config_with({"robot.model=" + bare, "robot.torque_limits=model"}));
    ADD_FAILURE() << "limits from a model that has none";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FR_hip"), std::string::npos) << e.what();
  }
}

TEST(Robot, AnActuatorWithActivationDynamicsIsRefusedByName) {
  test::ScratchDir dir;
  const std::string model = dir.write(
      "filtered.xml", a1_with_actuators("<general name=\"%s\" joint=\"%s\" dyntype=\"filter\" dynprm=\"0.05\"/>"));
  try {
    VecEnv env(test::spec_with({"robot.model=" + model}), 1, 1, 1);
    ADD_FAILURE() << "a filtered actuator was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("actuator 'FR_hip'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("activation dynamics"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ftquad
