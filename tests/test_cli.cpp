// The CLI as users run it: the real binary, its JSON, its exit codes.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "helpers.h"

namespace ftquad {
namespace {

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

CliRun ftquad(const std::string& args) {
  test::ScratchDir dir;
  const std::string log = (dir.path / "log").string();
  const int status = std::system((std::string(FTQUAD_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

TEST(Cli, InfoPrintsTheDimensions) {
  const CliRun r = ftquad("info --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["obs_dim"], 42);
  EXPECT_EQ(j["history"], 50);
  EXPECT_EQ(j["privileged_dim"], 163);
  EXPECT_EQ(j["action_dim"], 12);
  EXPECT_EQ(j["joints"][2], "FR_calf");
  EXPECT_EQ(j["feet"].size(), 4u);
  EXPECT_EQ(j["terrain_types"], nlohmann::json({"flat", "smooth_slope", "rough_slope", "discrete", "stairs"}));
}

TEST(Cli, RolloutWritesEveryControlStepAndTheFailures) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "r.json").string();
  const CliRun r = ftquad("rollout --seconds 2 --controller sine --lock FR_calf@0.5 --free-swing RL_hip@1:0.0 --out " + out);
  EXPECT_EQ(r.code, 2) << "a tolerance on --free-swing is an error";
  const CliRun ok = ftquad("rollout --seconds 2 --controller sine --set randomization.enabled=false --lock FR_calf@0.5 "
                        "--free-swing RL_hip@1 --terrain flat --seed 3 --out " + out);
  ASSERT_EQ(ok.code, 0) << ok.output;
  const auto j = read_json(out);
  ASSERT_EQ(j["steps"].size(), 100u);
  const auto& last = j["steps"].back();
  EXPECT_NEAR(last["t"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(last["q"].size(), 12u);
  EXPECT_EQ(last["tau"].size(), 12u);
  EXPECT_EQ(last["contacts"].size(), 4u);
  EXPECT_EQ(last["flag"], 3);
  EXPECT_EQ(last["tau"][9], 0.0);  // RL_hip swings free
  EXPECT_GT(last["base_height"].get<double>(), 0.15);
  ASSERT_EQ(j["failures"].size(), 2u);
  EXPECT_EQ(j["failures"][0]["joint"], "FR_calf");
  EXPECT_EQ(j["failures"][0]["index"], 3);
  EXPECT_EQ(j["failures"][0]["kind"], "lock");
  EXPECT_EQ(j["failures"][0]["tolerance"], 0.0);
  EXPECT_TRUE(j["failures"][0]["center"].is_number());
  EXPECT_EQ(j["failures"][1]["kind"], "free_swing");
  EXPECT_EQ(j["steps"][10]["flag"], 0);
}

TEST(Cli, BenchEnvReportsTheRatio) {
  const CliRun r = ftquad("bench env --envs 8 --threads 1 --seconds 0.4 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* key : {"env_steps_per_s", "raw_physics_steps_per_s", "decimation", "ratio", "threads", "envs"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["ratio"].get<double>(), 0.0);
  EXPECT_NEAR(j["ratio"].get<double>(),
              j["env_steps_per_s"].get<double>() * 4 / j["raw_physics_steps_per_s"].get<double>(), 1e-9);
}

TEST(Cli, BadInputEndsWithExitCode2AndNoOutputFile) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "r.json").string();
  const std::string typo = dir.write("typo.yaml", "env:\n  episode_lenght_s: 3\n");
  const std::string malformed = dir.write("bad.yaml", "env: {unclosed\n");
  const std::string bad_dim = dir.write("dim.yaml", "robot:\n  default_pose: [0, 0, 0]\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--config " + typo, "env.episode_lenght_s"},
      {"--config " + malformed, "malformed YAML"},
      {"--config " + bad_dim, "robot.default_pose"},
      {"--config " + (dir.path / "none.yaml").string(), "does not exist"},
      {"--set env.decimation=two", "env.decimation"},
      {"--lock FR_knee@1", "FR_knee"},
      {"--lock FR_calf@soon", "FR_calf@soon"},
      {"--set robot.model=/nonexistent.xml", "/nonexistent.xml"},
      {"--terrain lava", "lava"},
  };
  for (const auto& [args, expected] : cases) {
    const CliRun r = ftquad("rollout --seconds 1 --out " + out + " " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  EXPECT_EQ(ftquad("rollout --seconds 1 --out /nonexistent_dir/r.json").code, 2);
  EXPECT_EQ(ftquad("frobnicate").code, 2);
}

}  // namespace
}  // namespace ftquad
