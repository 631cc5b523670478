#include <gtest/gtest.h>

#include "ftquad/common/error.h"
#include "helpers.h"

namespace ftquad {
namespace {

using test::ScratchDir;

// Runs `fn`, expects an InputError, and returns its message.
template <class Fn>
std::string input_error(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

TEST(Config, DefaultsHoldThePapersTiming) {
  const Config cfg;
  EXPECT_DOUBLE_EQ(cfg.num("env.physics_dt"), 0.005);
  EXPECT_EQ(cfg.integer("env.decimation"), 4);
  EXPECT_EQ(cfg.integer("env.history"), 50);
  EXPECT_FALSE(cfg.boolean("failure.enabled"));
}

TEST(Config, IncludesChainAndPathsResolveAgainstTheirFile) {
  const Config cfg = test::config_with({}, "configs/env/failure.yaml");
  EXPECT_TRUE(cfg.boolean("failure.enabled"));                   // failure.yaml
  EXPECT_EQ(cfg.strs("terrain.types").size(), 3u);               // base.yaml, included
  EXPECT_TRUE(std::filesystem::exists(cfg.str("robot.model")));  // relative to robots/a1.yaml
}

TEST(Config, SetOverridesTypedValues) {
  Config cfg;
  cfg.set("env.episode_length_s=7.5");
  cfg.set("terrain.types=[stairs, flat]");
  EXPECT_DOUBLE_EQ(cfg.num("env.episode_length_s"), 7.5);
  EXPECT_EQ(cfg.strs("terrain.types"), (std::vector<std::string>{"stairs", "flat"}));
}

// Config::read fills each field as its type reads: lists, ranges and flags alike, and a
// value of the wrong kind names its full key.
TEST(Config, ReadFillsEachFieldAsItsTypeReads) {
  Config cfg;
  cfg.set("terrain.levels=3");
  cfg.set("terrain.tile_size=6.5");
  cfg.set("terrain.types=[stairs, flat]");
  cfg.set("terrain.height_points.x=[0.1, 0.2]");
  cfg.set("failure.enabled=true");
  cfg.set("failure.time=[1, 4]");
  cfg.set("failure.placement=same_leg");
  int levels = 0;
  double tile_size = 0;
  std::vector<std::string> types;
  std::vector<double> x;
  bool enabled = false;
  std::pair<double, double> time;
  std::string placement;
  cfg.read("terrain", {{"levels", levels}, {"tile_size", tile_size}, {"types", types}, {"height_points.x", x}});
  cfg.read("failure", {{"enabled", enabled}, {"time", time}, {"placement", placement}});
  EXPECT_EQ(levels, 3);
  EXPECT_EQ(tile_size, 6.5);
  EXPECT_EQ(types, (std::vector<std::string>{"stairs", "flat"}));
  EXPECT_EQ(x, (std::vector<double>{0.1, 0.2}));
  EXPECT_TRUE(enabled);
  EXPECT_EQ(time, std::make_pair(1.0, 4.0));
  EXPECT_EQ(placement, "same_leg");
  cfg.set("terrain.levels=1.5");
  EXPECT_NE(input_error([&] { cfg.read("terrain", {{"levels", levels}}); }).find("terrain.levels"), std::string::npos);
  EXPECT_NE(input_error([&] { cfg.read("terrain", {{"level", levels}}); }).find("terrain.level"), std::string::npos);
}

TEST(Config, DumpReloadsToTheSameValues) {
  Config cfg = test::config_with({"env.episode_length_s=3", "terrain.types=[stairs]"}, "configs/env/failure.yaml");
  ScratchDir dir;
  const Config again = Config::load(dir.write("resolved.yaml", cfg.dump()));
  EXPECT_EQ(again.dump(), cfg.dump());
  EXPECT_DOUBLE_EQ(again.num("env.episode_length_s"), 3.0);
  EXPECT_TRUE(again.boolean("failure.enabled"));
}

// A config stored in a checkpoint or run folder names the project's files relative to the
// project, so it works in any checkout; a path outside the project stays as it is.
TEST(Config, StoredConfigsNameProjectFilesRelativeToTheProject) {
  const Config cfg;
  const std::string model = cfg.str("robot.model");
  ASSERT_EQ(model, test::source_path("assets/robots/a1/a1.xml"));
  const std::string text = cfg.dump();
  EXPECT_NE(text.find("${FTQUAD_ROOT}/assets/robots/a1/a1.xml"), std::string::npos);
  EXPECT_EQ(text.find(test::source_path("assets")), std::string::npos) << "no absolute project path is stored";
  EXPECT_EQ(Config::parse(text, "a checkpoint").str("robot.model"), model);
  ScratchDir dir;
  EXPECT_EQ(Config::load(dir.write("config.yaml", text)).str("robot.model"), model);
  const Config outside = test::config_with({"robot.model=/opt/robots/go2.xml"});
  EXPECT_EQ(Config::parse(outside.dump(), "a checkpoint").str("robot.model"), "/opt/robots/go2.xml");
}

TEST(Config, UnknownKeysAreErrorsNamingKeyAndSource) {
  Config cfg;
  EXPECT_NE(input_error([&] { cfg.set("env.episode_lenght_s=3"); }).find("env.episode_lenght_s"), std::string::npos);
  ScratchDir dir;
  const std::string file = dir.write("typo.yaml", "reward:\n  scales:\n    forward_velocty: 2\n");
  const std::string msg = input_error([&] { Config::load(file); });
  EXPECT_NE(msg.find("reward.scales.forward_velocty"), std::string::npos) << msg;
  EXPECT_NE(msg.find("typo.yaml"), std::string::npos) << msg;
}

TEST(Config, BadFilesAndValuesAreErrors) {
  ScratchDir dir;
  EXPECT_NE(input_error([&] { Config::load((dir.path / "missing.yaml").string()); }).find("does not exist"),
            std::string::npos);
  const std::string bad = dir.write("bad.yaml", "env: [unclosed\n");
  EXPECT_NE(input_error([&] { Config::load(bad); }).find("malformed YAML"), std::string::npos);
  Config cfg;
  cfg.set("env.decimation=four");
  EXPECT_NE(input_error([&] { cfg.integer("env.decimation"); }).find("env.decimation"), std::string::npos);
  cfg.set("robot.default_pose=[0, 1]");
  EXPECT_NE(input_error([&] { RobotSpec::from_config(cfg); }).find("expected 12 numbers"), std::string::npos);
  EXPECT_NE(input_error([&] { cfg.set("no_equals_sign"); }).find("key=value"), std::string::npos);
  cfg.set("robot.kp=.nan");
  EXPECT_NE(input_error([&] { cfg.num("robot.kp"); }).find("finite"), std::string::npos);
  cfg.set("randomization.friction=[2, 1]");
  EXPECT_NE(input_error([&] { cfg.range("randomization.friction"); }).find("low end"), std::string::npos);
}

// YAML allows a list or mapping as a key ("? ..."); as a config key it is an InputError
// naming the source, never yaml-cpp's conversion error (found by fuzz_config).
TEST(Config, KeysThatAreNotNamesAreErrors) {
  EXPECT_NE(input_error([&] {
              Config::parse("? enabled: true\n", "the text");
            }).find("a config key in the text is a mapping"),
            std::string::npos);
  EXPECT_NE(input_error([&] { Config::parse("env:\n  ? [a, b]\n  : 1\n", "the text"); }).find("under 'env'"),
            std::string::npos);
  ScratchDir dir;
  const std::string file = dir.write("keys.yaml", "? [a]\n: 1\n");
  EXPECT_NE(input_error([&] { Config::load(file); }).find("keys.yaml"), std::string::npos);
  const std::string includes = dir.write("includes.yaml", "include: [{a: 1}]\n");
  EXPECT_NE(input_error([&] { Config::load(includes); }).find("lists a mapping, not a path"), std::string::npos);
  Config cfg;
  cfg.set("failure.schedule=[{joint: FR_calf, time: 1, [x]: 2}]");
  EXPECT_NE(input_error([&] { EnvSpec::from_config(cfg); }).find("an entry's key must be a name"), std::string::npos);
}

}  // namespace
}  // namespace ftquad
