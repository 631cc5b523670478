// The CLI as users run it: the real binary, its JSON, its exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "helpers.h"

namespace ftquad {
namespace {

using test::CliRun;
using test::ftquad;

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

// With commands on, `info` gives o_t 45 with the command at [42, 3] and in the privileged
// input after the failure flag; a command range with min > max is one message, exit 2.
TEST(Cli, InfoShowsWhereTheCommandSitsAndBadCommandRangesAreExitCode2) {
  const std::string preset = test::source_path("configs/train/failure_jt_cnn_commands.yaml");
  const CliRun r = ftquad("info --json --config " + preset);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["obs_dim"], 45);
  EXPECT_EQ(j["commands"], true);
  EXPECT_EQ(j["obs_layout"]["command"], nlohmann::json({42, 3}));
  EXPECT_EQ(j["privileged_dim"], 166);
  EXPECT_EQ(j["privileged_layout"]["command"], nlohmann::json({163, 3}));
  const auto off = nlohmann::json::parse(ftquad("info --json").output);
  EXPECT_FALSE(off["obs_layout"].contains("command"));
  EXPECT_EQ(off["commands"], false);

  test::ScratchDir dir;
  for (const char* set :
       {"task.commands.vx=[1.0,-0.5]", "task.commands.zero_share=1.5", "task.commands.resample_s=0"}) {
    const CliRun bad =
        ftquad("train --config " + preset + " --set '" + set + "' --run-dir " + (dir.path / "run").string());
    EXPECT_EQ(bad.code, 2) << set << ": " << bad.output;
    EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
    EXPECT_NE(bad.output.find("task.commands."), std::string::npos) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "run")) << set;
  }
}

// The tracking protocol against a controller whose answer is known: a robot holding its
// default pose does not move, so its error in each component is the mean |command| of the
// grid (vx -0.5, 0, 0.5, 1: 0.5; vy -0.3, 0, 0.3: 0.2; yaw rate -1 .. 1 in 5: 0.6). Without
// commands the protocol is refused.
TEST(Cli, TrackingProtocolMeasuresTheErrorAgainstTheCommandGrid) {
  const std::string preset = test::source_path("configs/train/failure_jt_cnn_commands.yaml");
  test::ScratchDir dir;
  const std::string out = (dir.path / "tracking.json").string();
  const CliRun r =
      ftquad("eval --standing --protocol tracking --env base --after 2 --instances 60 --threads 1 --config " + preset +
             " --set randomization.enabled=false --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_json(out);
  EXPECT_EQ(j["protocol"], "tracking");
  EXPECT_EQ(j["grid"].size(), 60u);
  const auto& all = j["terrains"]["all"];
  EXPECT_EQ(all["fell"], 0);
  EXPECT_NEAR(all["before"]["vx_abs_error"].get<double>(), 0.5, 0.05);
  EXPECT_NEAR(all["before"]["vy_abs_error"].get<double>(), 0.2, 0.05);
  EXPECT_NEAR(all["before"]["yaw_rate_abs_error"].get<double>(), 0.6, 0.05);
  EXPECT_TRUE(j["terrains"].contains("flat"));
  EXPECT_EQ(j["per_command"].size(), 60u);
  EXPECT_NE(r.output.find("vx_abs_error_before"), std::string::npos) << "the summary shows the errors: " << r.output;
  const CliRun off =
      ftquad("eval --standing --protocol tracking --env base --instances 2 --out " + (dir.path / "off.json").string());
  EXPECT_EQ(off.code, 2) << off.output;
  EXPECT_NE(off.output.find("task.commands"), std::string::npos) << off.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "off.json"));
}

TEST(Cli, RolloutWritesEveryControlStepAndTheFailures) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "r.json").string();
  const CliRun r =
      ftquad("rollout --seconds 2 --controller sine --lock FR_calf@0.5 --free-swing RL_hip@1:0.0 --out " + out);
  EXPECT_EQ(r.code, 2) << "a tolerance on --free-swing is an error";
  const CliRun ok = ftquad(
      "rollout --seconds 2 --controller sine --set randomization.enabled=false --lock FR_calf@0.5 "
      "--free-swing RL_hip@1 --terrain flat --seed 3 --out " +
      out);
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
  // The default task: PD at 200 Hz under a 50 Hz policy. Speeds are not asserted (timing).
  EXPECT_EQ(j["decimation"].get<int>(), 4);
  EXPECT_EQ(j["envs"].get<int>(), 8);
  EXPECT_EQ(j["threads"].get<int>(), 1);
  EXPECT_TRUE(std::isfinite(j["ratio"].get<double>()) && j["ratio"].get<double>() > 0) << j.dump();
}

TEST(Cli, BenchLearnTimesTheStudentAtAlphaOneBesideATeacherOnTheSameTerrains) {
  const CliRun r =
      ftquad("bench learn --envs 8 --threads 1 --iterations 1 --adaptor tcn --terrain flat,discrete --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["alpha"], 1.0);  // the phase where phi drives the policy
  EXPECT_NE(j["networks"].get<std::string>().find("adaptor=tcn"), std::string::npos);
  EXPECT_EQ(j["terrain"], nlohmann::json({"flat", "discrete"}));
  for (const char* key :
       {"train_fps", "teacher_train_fps", "teacher_update_samples_per_s", "student_teacher_fps_ratio"})
    EXPECT_GT(j[key].get<double>(), 0.0) << key;
  const CliRun bad = ftquad("bench learn --adaptor lstm --json");
  EXPECT_EQ(bad.code, 2) << bad.output;
}

TEST(Cli, BadInputEndsWithExitCode2AndNoOutputFile) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "r.json").string();
  const std::string typo = dir.write("typo.yaml", "env:\n  episode_lenght_s: 3\n");
  const std::string malformed = dir.write("bad.yaml", "env: {unclosed\n");
  const std::string bad_dim = dir.write("dim.yaml", "robot:\n  default_pose: [0, 0, 0]\n");
  const std::string mapping_key = dir.write("key.yaml", "? enabled: true\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--config " + typo, "env.episode_lenght_s"},
      {"--config " + malformed, "malformed YAML"},
      {"--config " + bad_dim, "robot.default_pose"},
      {"--config " + mapping_key, "is a mapping, not a name"},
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

const char* kTinyTrain =
    "train --envs 8 --threads 1 --set ppo.steps_per_env=16 --set train.progress=plain --set train.eval.every=2"
    " --set train.eval.episodes=2 --set train.eval.seconds=1";

TEST(Cli, TrainWritesARunFolderAndEvalReadsItsPolicy) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string();
  const CliRun r = ftquad(std::string(kTinyTrain) + " --frames 384 --run-dir " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* f : {"config.yaml", "metrics.jsonl", "policy.pt"})
    EXPECT_TRUE(std::filesystem::exists(run + "/" + f)) << f;
  bool events = false;
  for (const auto& f : std::filesystem::directory_iterator(run))
    events |= f.path().filename().string().rfind("events.out.tfevents.", 0) == 0;
  EXPECT_TRUE(events);
  const auto metrics = test::json_lines(run + "/metrics.jsonl");
  for (size_t lines = 0; lines < metrics.size(); ++lines) {
    const auto& j = metrics[lines];
    for (const char* key : {"iteration", "frames", "wall_s", "fps", "collect_s", "update_s", "mean_reward",
                            "mean_episode_length", "forward_velocity", "reward_terms", "value_loss", "surrogate_loss",
                            "entropy", "kl", "lr", "alpha", "beta", "adaptation_loss"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["frames"], 128 * (lines + 1));
    EXPECT_EQ(j.contains("check"), lines == 1);  // the check every 2 iterations
  }
  EXPECT_EQ(metrics.size(), 3u);

  const std::string out = (dir.path / "eval.json").string();
  const CliRun e =
      ftquad("eval --checkpoint " + run + "/policy.pt --episodes 4 --seconds 1 --failures on --json " + out);
  ASSERT_EQ(e.code, 0) << e.output;
  const auto j = read_json(out);
  for (const char* key : {"mean_return", "forward_velocity", "survival", "episode_length_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["policy"], "student");
  EXPECT_EQ(j["failures"], true);
  EXPECT_LE(j["episode_length_s"].get<double>(), 1.0 + 1e-9);
}

// [SS] from a teacher: its frames count as phase 1's. A teacher that trained past both
// phases' budget would leave no phase 2: one message naming the key to set, exit 2.
TEST(Cli, AnSsTeacherThatLeavesNoPhase2IsOneMessageNamingTheKey) {
  test::ScratchDir dir;
  const std::string teacher = (dir.path / "teacher").string(), ss = (dir.path / "ss").string();
  const CliRun t = ftquad(std::string(kTinyTrain) + " --frames 384 --set train.method=teacher --run-dir " + teacher);
  ASSERT_EQ(t.code, 0) << t.output;
  const std::string checkpoint = teacher + "/checkpoints/iter_000003.pt";  // 384 frames of 8 envs x 16 steps
  const std::string ss_train = std::string(kTinyTrain) + " --set train.method=ss --set train.ss.teacher=" + checkpoint;
  const CliRun none =
      ftquad(ss_train + " --set train.ss.phase1_frames=128 --set train.ss.phase2_frames=128 --run-dir " + ss);
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("train.ss.phase1_frames"), std::string::npos) << none.output;
  const CliRun phase2 =
      ftquad(ss_train + " --set train.ss.phase1_frames=384 --set train.ss.phase2_frames=256 --run-dir " + ss);
  ASSERT_EQ(phase2.code, 0) << phase2.output;
  const auto metrics = test::json_lines(ss + "/metrics.jsonl");
  ASSERT_FALSE(metrics.empty());
  EXPECT_EQ(metrics.back()["frames"], 384 + 256);
}

TEST(Cli, TrainStopsOnSigintWithACheckpointAndResumes) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string();
  const std::string log = (dir.path / "log").string();
  // SIGINT only once training runs: before the handler is installed a background job ignores it.
  const std::string cmd =
      std::string(FTQUAD_BINARY) + " " + kTinyTrain + " --frames 100000000 --run-dir " + run + " > " + log +
      " 2>&1 & pid=$!; until [ -s " + run +
      "/metrics.jsonl ] || ! kill -0 $pid 2>/dev/null; do sleep 0.2; done; kill -INT $pid; wait $pid";
  const int status = std::system(("bash -c '" + cmd + "'").c_str());
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string checkpoint = run + "/checkpoints";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  const size_t lines = test::json_lines(run + "/metrics.jsonl").size();
  EXPECT_GT(lines, 0u);
  const CliRun r = ftquad("train --run-dir " + run + " --resume --frames " + std::to_string(128 * (lines + 1)));
  EXPECT_EQ(r.code, 0) << r.output;
  const auto resumed = test::json_lines(run + "/metrics.jsonl");
  for (size_t k = 0; k < resumed.size(); ++k) EXPECT_EQ(resumed[k]["iteration"], k + 1);
  EXPECT_EQ(resumed.size(), lines + 1);
}

// --until: a point on the way of the same run, its budget and curricula unchanged, from which
// a resume goes on to the budget (the gap study's series evaluates such points). Up to the
// point it is the unbroken run, number for number; after it the curricula go on from where
// they were (a resume restarts the episodes, so the rest is not the same numbers).
TEST(Cli, TrainUntilStopsOnTheWayOfTheSameRunAndResumesToItsBudget) {
  test::ScratchDir dir;
  const std::string whole = (dir.path / "whole").string(), split = (dir.path / "split").string();
  const std::string train = std::string(kTinyTrain) + " --frames 640";  // 5 iterations of 8 envs x 16 steps
  ASSERT_EQ(ftquad(train + " --run-dir " + whole).code, 0);
  const CliRun first = ftquad(train + " --until 256 --run-dir " + split);
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_NE(first.output.find("at 256 frames (--until 256)"), std::string::npos) << first.output;
  EXPECT_TRUE(std::filesystem::exists(split + "/checkpoints/iter_000002.pt"));
  const auto a = test::json_lines(whole + "/metrics.jsonl"), on_the_way = test::json_lines(split + "/metrics.jsonl");
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(on_the_way.size(), 2u);
  for (size_t k = 0; k < on_the_way.size(); ++k)
    for (const char* key : {"mean_reward", "value_loss", "surrogate_loss", "action_std", "kl", "penalty_weight"})
      EXPECT_EQ(a[k][key], on_the_way[k][key]) << "iteration " << k + 1 << ", " << key;
  const CliRun rest = ftquad("train --run-dir " + split + " --resume");
  ASSERT_EQ(rest.code, 0) << rest.output;
  const auto b = test::json_lines(split + "/metrics.jsonl");
  ASSERT_EQ(b.size(), a.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k]["iteration"], k + 1);
    EXPECT_EQ(a[k]["frames"], b[k]["frames"]) << "iteration " << k + 1;
    EXPECT_EQ(a[k]["penalty_weight"], b[k]["penalty_weight"]) << "iteration " << k + 1;  // the 640 frames' curriculum
  }
}

TEST(Cli, TheShippedPolicyWalks) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "e.json").string();
  const CliRun r = ftquad("eval --checkpoint " + test::source_path("results/failure_jt_cnn/policy.pt") +
                          " --failures off --episodes 8 --seconds 6 --json " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_json(out);
  EXPECT_GT(j["forward_velocity"].get<double>(), 0.4);
  EXPECT_EQ(j["survival"].get<double>(), 1.0);
}

// Standing pays nothing: over 10 s the default pose held by PD earns at most 5 % of what the
// shipped policy earns walking (same reward: the policy's own config).
TEST(Cli, StandingEarnsAtMostFivePercentOfTheShippedPolicysReturn) {
  test::ScratchDir dir;
  const std::string shipped = test::source_path("results/failure_jt_cnn/");
  const std::string stand = (dir.path / "stand.json").string(), walk = (dir.path / "walk.json").string();
  const CliRun r = ftquad("rollout --controller stand --seconds 10 --config " + shipped +
                          "config.yaml --set failure.enabled=false --out " + stand);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_json(stand);
  ASSERT_EQ(j["ended"], "none");
  ASSERT_EQ(j["steps"].size(), 500u);
  double standing = 0;
  for (const auto& step : j["steps"]) {
    standing += step["reward"].get<double>();
    EXPECT_EQ(step["reward_terms"].size(), static_cast<size_t>(kNumRewardTerms));
  }
  const CliRun e =
      ftquad("eval --checkpoint " + shipped + "policy.pt --failures off --episodes 16 --seconds 10 --json " + walk);
  ASSERT_EQ(e.code, 0) << e.output;
  const double walking = read_json(walk)["mean_return"].get<double>();
  EXPECT_GT(walking, 0.0);
  EXPECT_LE(standing, 0.05 * walking) << "standing " << standing << ", walking " << walking;
}

TEST(Cli, LearningBadInputEndsWithExitCode2) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "e.json").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"train --resume --run-dir " + (dir.path / "none").string(), "no checkpoint"},
      {"train --resume", "--run-dir"},
      {"train --envs 0 --run-dir " + (dir.path / "r").string(), "--envs"},
      {"train --frames -5 --run-dir " + (dir.path / "r").string(), "--frames"},
      {"train --set networks.adaptor.kind=lstm --run-dir " + (dir.path / "r").string(), "cnn or tcn"},
      {"train --set train.method=dagger --run-dir " + (dir.path / "r").string(), "train.method"},
      {"train --set train.jt.ramp=linear --run-dir " + (dir.path / "r").string(), "train.jt.ramp"},
      {"train --set train.jt.ramp_end_fraction=0 --run-dir " + (dir.path / "r").string(), "ramp_end_fraction"},
      {"train --set train.penalty_curriculum.initial=0 --run-dir " + (dir.path / "r").string(), "penalty_curriculum"},
      {"train --set train.curriculum.max_init_level=-1 --run-dir " + (dir.path / "r").string(), "max_init_level"},
      {"train --set failure.softlock_probability=2 --run-dir " + (dir.path / "r").string(), "softlock_probability"},
      {"train --set terrain.discrete.min_height=0.3 --run-dir " + (dir.path / "r").string(), "terrain.discrete"},
      {"eval --checkpoint " + (dir.path / "none.pt").string() + " --json " + out, "does not exist"},
      {"eval --checkpoint " + dir.write("bad.pt", "junk") + " --json " + out, "bad.pt"},
      {"eval --checkpoint " + test::source_path("results/failure_jt_cnn/policy.pt") + " --set env.history=30 --json " +
           out,
       "history=30"},
      {"eval --checkpoint " + test::source_path("results/failure_jt_cnn/policy.pt") + " --teacher --json " + out,
       "no teacher"},
  };
  for (const auto& [args, expected] : cases) {
    const CliRun r = ftquad(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(dir.path / "r" / "metrics.jsonl"));
}

TEST(Cli, AProtocolRunTwiceGivesTheSameJson) {
  test::ScratchDir dir;
  const std::string policy = test::source_path("results/failure_jt_cnn/policy.pt");
  const std::string a = (dir.path / "a.json").string(), b = (dir.path / "b.json").string();
  const std::string args =
      "eval --checkpoint " + policy + " --protocol survival --instances 2 --after 1 --stall-window 0.5 --seed 4 --out ";
  ASSERT_EQ(ftquad(args + a).code, 0);
  ASSERT_EQ(ftquad(args + b).code, 0);
  const auto j = read_json(a);
  EXPECT_EQ(j, read_json(b));
  EXPECT_EQ(j["protocol"], "survival");
  EXPECT_EQ(j["terrains"]["all"]["instances"].get<int>(), 6);
  EXPECT_EQ(j["agent"]["trained_env"], "failure");
  EXPECT_EQ(j["stall_window_s"].get<double>(), 0.5);
  EXPECT_EQ(j["terrain_seed"], 1001);  // held out: the presets train on terrain.seed 1
  EXPECT_EQ(j["trained_terrain_seed"], 1);
  EXPECT_EQ(j["stall_speed"].get<double>(), 0.1);
  for (const char* t : {"smooth_slope", "rough_slope", "discrete", "all"})
    for (const char* key : {"walking_avg", "walking_p25", "walking_p50", "distance_after_m", "still_walking_fraction"})
      EXPECT_TRUE(j["terrains"][t][key].is_number()) << t << " " << key;
  const std::string c = (dir.path / "c.json").string();
  ASSERT_EQ(ftquad("eval --checkpoint " + policy +
                   " --protocol survival --instances 2 --after 1 --stall-window 0.5 --seed 5 --out " + c)
                .code,
            0);
  EXPECT_NE(read_json(c)["terrains"], j["terrains"]);  // another seed, other episodes
}

TEST(Cli, EvaluationBadInputEndsWithExitCode2AndNoOutputFile) {
  test::ScratchDir dir;
  const std::string policy = test::source_path("results/failure_jt_cnn/policy.pt");
  const std::string out = (dir.path / "out.json").string(), html = (dir.path / "r.html").string();
  const std::string plain = dir.write("plain.json", R"({"mean_return": 1.0})");
  const std::vector<std::string> bad = {
      "eval --checkpoint " + (dir.path / "missing.pt").string() + " --protocol survival --out " + out,
      "eval --checkpoint " + plain + " --protocol survival --out " + out,
      "eval --checkpoint " + policy + " --protocol sprint --out " + out,
      "eval --checkpoint " + policy + " --protocol survival --terrains moon --out " + out,
      "eval --checkpoint " + policy + " --protocol multi --joints 4 --placement same_leg --out " + out,
      "eval --checkpoint " + policy + " --protocol multi --joints 5 --placement across_legs --out " + out,
      "eval --standing --checkpoint " + policy + " --protocol return --out " + out,  // one or the other
      "eval --standing --out " + out,  // the standing controller runs protocols
      "eval --checkpoint " + policy + " --protocol survival --terrain-seed -3 --out " + out,
      "gait --checkpoint " + policy + " --lock FR_knee@1 --out " + out,
      "report " + plain + " --out " + html,
      "reproduce --scale huge --out " + (dir.path / "rep").string(),
      "reproduce --scale tiny --seeds '' --out " + (dir.path / "rep").string(),
      "reproduce --scale tiny --seeds 1,,2 --out " + (dir.path / "rep").string()};
  for (const auto& args : bad) {
    const CliRun r = ftquad(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_FALSE(r.output.empty()) << args;  // one message saying what is wrong
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
    EXPECT_FALSE(std::filesystem::exists(html)) << args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path / "rep"));
  EXPECT_NE(ftquad("reproduce --scale tiny --seeds '' --out " + (dir.path / "rep").string()).output.find("--seeds"),
            std::string::npos);
}

TEST(Cli, TheStandingControllerRunsAProtocolInTheEnvOfItsConfig) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "standing.json").string();
  const CliRun r = ftquad("eval --standing --config " + test::source_path("configs/train/failure_jt_cnn.yaml") +
                          " --protocol return --env failure --terrains flat --instances 2 --threads 1 --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_json(out);
  EXPECT_EQ(j["label"], "standing");
  EXPECT_EQ(j["agent"]["method"], "standing");
  EXPECT_GT(j["terrains"]["all"]["mean_return"].get<double>(), 0);
}

TEST(Cli, BadStallRulesAreOneMessageNamingTheOption) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "out.json").string();
  const std::string eval =
      "eval --checkpoint " + test::source_path("results/failure_jt_cnn/policy.pt") + " --out " + out;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" --protocol survival --stall-window -1", "--stall-window"},
      {" --protocol survival --stall-window 0", "--stall-window"},
      {" --protocol multi --after 1", "--stall-window"},  // the default 2 s window does not fit S = 1 s
      {" --protocol lock_modes --stall-speed -0.1", "--stall-speed"}};
  for (const auto& [args, expected] : cases) {
    const CliRun r = ftquad(eval + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

// The reading's charts (docs/results/charts) are what `ftquad report --charts` draws from the
// committed result files, byte for byte; without a figure to draw, or with no output named,
// it is one message, exit 2, and no file.
TEST(Cli, ReportChartsFromTheCommittedResultsAreTheCommittedSvgs) {
  test::ScratchDir dir;
  const std::string charts = (dir.path / "charts").string();
  const CliRun r = ftquad("report " + test::source_path("docs/results/rerun/data/results") + " --charts " + charts);
  ASSERT_EQ(r.code, 0) << r.output;
  auto text = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (const char* name : {"table1.svg", "table2_walking.svg", "budget.svg"}) {
    const std::string drawn = text(std::filesystem::path(charts) / name);
    EXPECT_NE(drawn.find("<svg"), std::string::npos) << name;
    EXPECT_EQ(drawn, text(test::source_path("docs/results/charts/") + name))
        << name << " differs: ftquad report docs/results/rerun/data/results --charts docs/results/charts";
  }
  const std::string plain = dir.write("plain.json", R"({"mean_return": 1.0})");
  const std::string empty = (dir.path / "empty").string();
  std::filesystem::create_directory(empty);
  const std::string other = (dir.path / "other").string();
  for (const std::string& args : {"report " + plain + " --charts " + other, "report " + empty + " --charts " + other,
                                  "report " + test::source_path("docs/results/rerun/data/results")}) {
    const CliRun bad = ftquad(args);
    EXPECT_EQ(bad.code, 2) << args << "\n" << bad.output;
    EXPECT_EQ(std::count(bad.output.begin(), bad.output.end(), '\n'), 1) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(other)) << args;
  }
}

}  // namespace
}  // namespace ftquad
