// The evaluation protocols, gait diagrams, report and reproduction.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/eval/gait.h"
#include "ftquad/eval/protocols.h"
#include "ftquad/eval/report.h"
#include "ftquad/eval/stats.h"
#include "ftquad/rl/episodes.h"
#include "helpers.h"

namespace ftquad {
namespace {

using eval::percentile;

// A freshly built (untrained) policy of the small preset.
rl::LoadedPolicy built_policy(int seed) {
  torch::manual_seed(seed);
  rl::LoadedPolicy p;
  p.config = test::config_with({}, "configs/train/failure_jt_cnn.yaml");
  const EnvSpec spec = EnvSpec::from_config(p.config);
  p.agent = rl::Agent(rl::NetSpec::from_config(p.config, privileged_dim(spec.terrain.num_points())));
  p.agent->eval();
  p.has_teacher = true;
  return p;
}

// A policy whose every action is `action` (pi's weights zero, its last bias `action`).
rl::LoadedPolicy constant_policy(float action) {
  rl::LoadedPolicy p = built_policy(1);
  torch::NoGradGuard no_grad;
  for (auto& t : p.agent->pi->parameters()) t.zero_();
  p.agent->pi->parameters().back().fill_(action);
  return p;
}

EnvSpec flat_spec() { return test::spec_with({}, "configs/env/failure_flat.yaml"); }

rl::EpisodeSetup lock_at(double time, double end) {
  rl::EpisodeSetup s;
  s.failures = {FailureEvent{joint_index(flat_spec().robot, "FR_calf"), FailureKind::kLock, time, 0.0}};
  s.end_time = end;
  return s;
}

TEST(Stats, PercentilesAndMeansOnHandMadeData) {
  const std::vector<double> v = {4, 1, 3, 2};
  EXPECT_DOUBLE_EQ(eval::mean(v), 2.5);
  EXPECT_DOUBLE_EQ(percentile(v, 0), 1);
  EXPECT_DOUBLE_EQ(percentile(v, 25), 1.75);  // numpy.percentile([1, 2, 3, 4], 25)
  EXPECT_DOUBLE_EQ(percentile(v, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile(v, 100), 4);
  EXPECT_DOUBLE_EQ(percentile({0, 0, 0, 100}, 75), 25);
  EXPECT_DOUBLE_EQ(percentile({7}, 25), 7);
  EXPECT_DOUBLE_EQ(eval::mean({}), 0);
  EXPECT_THROW(percentile(v, 101), InputError);
  EXPECT_EQ(eval::trailing_mean({2, 4, 6, 8, 10}, 3), (std::vector<double>{2, 3, 4, 6, 8}));
  EXPECT_EQ(eval::trailing_mean({5, 7}, 1), (std::vector<double>{5, 7}));
  EXPECT_THROW(eval::trailing_mean(v, 0), InputError);
}

TEST(Stats, TheSurvivalClockStartsAtTheFailureAndStopsAtAFallOrTheWindow) {
  EXPECT_DOUBLE_EQ(eval::survival_percent(5, 7, 20), 10);    // fell 2 s after the failure
  EXPECT_DOUBLE_EQ(eval::survival_percent(5, -1, 20), 100);  // never fell
  EXPECT_DOUBLE_EQ(eval::survival_percent(5, 40, 20), 100);  // fell after the window
  EXPECT_DOUBLE_EQ(eval::survival_percent(5, 3, 20), 0);     // fell before the failure
}

TEST(Episodes, ARobotThatStandsIsCountedFromTheFailureToTheEndOfItsWindow) {
  const auto records = rl::run_episodes(constant_policy(0), flat_spec(), {lock_at(1.0, 1.5), lock_at(0.4, 0.6)}, 1, 3);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_DOUBLE_EQ(records[0].failure_time, 1.0);
  EXPECT_LT(records[0].fall_time, 0);
  EXPECT_EQ(records[0].steps_before, 50);  // 1.0 s at 50 Hz
  EXPECT_EQ(records[0].steps_after, 25);   // the window of 0.5 s, then the episode ends
  EXPECT_EQ(records[1].steps_before, 20);
  EXPECT_EQ(records[1].steps_after, 10);
  const auto summary = eval::survival_summary(records, 0.5);
  EXPECT_DOUBLE_EQ(summary["survival_avg"].get<double>(), 100);
  EXPECT_EQ(summary["fell_before_failure"].get<int>(), 0);
}

TEST(Episodes, AFallStopsTheClock) {
  // Every joint driven far from the default pose: the robot collapses within a second.
  const auto records = rl::run_episodes(constant_policy(-6), flat_spec(), {lock_at(0.1, 5.0)}, 1, 3);
  const auto& r = records[0];
  ASSERT_GT(r.fall_time, 0.1);
  ASSERT_LT(r.fall_time, 5.0);
  EXPECT_EQ(r.steps_before + r.steps_after, static_cast<int>(std::lround(r.fall_time / 0.02)));
  EXPECT_NEAR(eval::survival_summary(records, 4.9)["survival_avg"].get<double>(), 100 * (r.fall_time - 0.1) / 4.9, 1e-9);
}

// What each env meets at its first step: spawn tile, failures, randomised dynamics.
std::vector<std::string> first_steps(const rl::LoadedPolicy& policy, const eval::ProtocolOptions& o) {
  std::vector<std::string> seen;
  eval::run_protocol(policy, "", policy.config, o, nullptr, [&](const VecEnv& env, double t) {
    if (t > 0.03) return;
    for (int i = 0; i < env.num_envs(); ++i) {
      std::string s = std::to_string(env.tile(i)[0]) + "," + std::to_string(env.tile(i)[1]);
      const FailureState& f = env.failures(i);
      for (int k = 0; k < f.count; ++k)
        s += "|" + std::to_string(f.events[k].joint) + "@" + std::to_string(f.events[k].time) + ":" +
             std::to_string(f.events[k].tolerance) + "/" + failure_kind_name(f.events[k].kind);
      s += "|m" + std::to_string(env.params(i).payload_mass) + "|f" + std::to_string(env.params(i).friction) + "|s" +
           std::to_string(env.params(i).motor_strength[3]);
      seen.push_back(s);
    }
  });
  return seen;
}

TEST(Protocols, PairedSeedsGiveEveryAgentTheSameEpisodes) {
  eval::ProtocolOptions o;
  o.instances = 5;
  o.after = 0.1;
  o.seed = 11;
  for (const std::string protocol : {"survival", "multi", "lock_modes"}) {
    o.protocol = protocol;
    const auto a = first_steps(constant_policy(0), o), b = first_steps(built_policy(5), o);
    ASSERT_EQ(a.size(), protocol == "lock_modes" ? 30u : 15u) << protocol;
    EXPECT_EQ(a, b) << protocol;
    o.seed = 12;
    EXPECT_NE(a, first_steps(constant_policy(0), o)) << protocol;
    o.seed = 11;
  }
}

TEST(Protocols, ResultsHoldEveryFigureOfTheirTable) {
  const auto policy = constant_policy(0);
  eval::ProtocolOptions o;
  o.instances = 2;
  o.after = 0.2;
  o.protocol = "survival";
  const auto survival = eval::run_protocol(policy, "x.pt", policy.config, o);
  for (const char* t : {"smooth_slope", "rough_slope", "discrete", "all"})
    for (const char* key : {"instances", "velocity_before", "velocity_after", "survival_avg", "survival_p25", "survival_p50"})
      EXPECT_TRUE(survival["terrains"][t].contains(key)) << t << " " << key;
  EXPECT_EQ(survival["terrains"]["all"]["instances"].get<int>(), 6);
  EXPECT_EQ(survival["terrains"]["all"]["survival_quantiles"].size(), 101u);

  o.protocol = "lock_modes";
  const auto locks = eval::run_protocol(policy, "x.pt", policy.config, o);
  for (const char* mode : {"softlock", "hardlock"})
    for (const char* type : {"hip", "thigh", "calf"}) EXPECT_EQ(locks["modes"][mode][type]["instances"].get<int>(), 2);

  o.protocol = "return";
  o.env = "base";
  rl::LoadedPolicy student = policy;
  student.student = true;
  const auto ret = eval::run_protocol(student, "x.pt", policy.config, o);
  const auto& all = ret["terrains"]["all"];
  EXPECT_NEAR(all["normalized_return"].get<double>(), all["mean_return"].get<double>() / all["teacher_return"].get<double>(), 1e-12);

  o.protocol = "multi";
  o.joints = 4;
  o.placement = "same_leg";
  EXPECT_THROW(eval::run_protocol(policy, "x.pt", policy.config, o), InputError);  // a leg has 3 joints
  o.placement = "across_legs";
  EXPECT_EQ(eval::run_protocol(policy, "x.pt", policy.config, o)["joints"].get<int>(), 4);
}

TEST(Failures, ASoftlockClampsTheTargetButLeavesTheJointsRange) {
  FailureState f;
  f.events[0] = FailureEvent{1, FailureKind::kSoftLock, 0.5, -0.05};
  f.count = 1;
  EXPECT_DOUBLE_EQ(f.softlock_target(1, 2.0), 2.0);  // not fired yet
  const double q[kNumJoints] = {0, 0.8};
  f.update(0.5, q);
  EXPECT_DOUBLE_EQ(f.softlock_target(1, 2.0), 0.85);
  EXPECT_DOUBLE_EQ(f.softlock_target(1, -1.0), 0.75);
  EXPECT_DOUBLE_EQ(f.softlock_target(0, 2.0), 2.0);  // other joints untouched

  // In the env: a softlocked thigh under a sine controller stays near its angle at the
  // failure, while its model range stays the joint's own.
  EnvSpec spec = flat_spec();
  const int thigh = joint_index(spec.robot, "FR_thigh");
  spec.failure.schedule = {FailureEvent{thigh, FailureKind::kSoftLock, 0.5, 0.05}};
  // The largest swing of the thigh from its angle at 0.5 s, over the next 1.4 s.
  auto swing = [&](const EnvSpec& s) {
    VecEnv env(s, 1, 1, 2);
    float action[kNumJoints];
    double center = 0, worst = 0;
    for (int k = 1; k <= 100; ++k) {
      for (int j = 0; j < kNumJoints; ++j) action[j] = static_cast<float>(1.5 * std::sin(0.2 * k + j));
      env.step(action);
      if (k == 26) center = test::joint_angles(env, 0)[thigh];
      if (k > 30) worst = std::max(worst, std::abs(test::joint_angles(env, 0)[thigh] - center));
    }
    return worst;
  };
  EnvSpec free = spec;
  free.failure.schedule.clear();
  const double locked = swing(spec), unlocked = swing(free);
  EXPECT_GT(unlocked, 0.3);
  EXPECT_LT(locked, 0.5 * unlocked);  // PD tracking lets it stray a little past the clamp
  VecEnv env(spec, 1, 1, 2);
  ModelPtr m = env.scene().copy_model();
  env.write_model(0, m.get());
  const int jid = env.scene().robot().joint[thigh];
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * jid], env.scene().robot().range_lo[thigh]);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * jid + 1], env.scene().robot().range_hi[thigh]);
}

TEST(Gait, AStandingRobotKeepsEveryFootDown) {
  const auto policy = constant_policy(0);
  const FailureEvent lock = parse_failure_event("--lock", "FR_calf@0.5:0.05", FailureKind::kLock, flat_spec().robot);
  const auto trace = eval::record_gait(policy, policy.config, lock, 2.0, 1, "flat");
  EXPECT_EQ(trace.feet, (std::vector<std::string>{"FL", "FR", "RL", "RR"}));
  ASSERT_EQ(trace.contacts.size(), 100u);
  for (bool c : trace.contacts[0]) EXPECT_FALSE(c);  // spawned above the ground
  for (size_t k = 40; k < trace.contacts.size(); ++k)  // landed and settled
    for (bool c : trace.contacts[k]) EXPECT_TRUE(c) << k;
  const std::string svg = eval::gait_svg(trace, "standing");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("FR_calf lock"), std::string::npos);
  EXPECT_NE(svg.find(">RR<"), std::string::npos);
}

TEST(Report, HoldsEveryTableAndOpensInHeadlessChromium) {
  test::ScratchDir dir;
  const auto policy = constant_policy(0);
  eval::ProtocolOptions o;
  o.instances = 1;
  o.after = 0.2;
  for (const std::string protocol : {"survival", "return", "multi", "lock_modes"}) {
    o.protocol = protocol;
    write_file_atomic((dir.path / (protocol + ".json")).string(), eval::run_protocol(policy, "x.pt", policy.config, o).dump());
  }
  const FailureEvent lock = parse_failure_event("--lock", "FR_calf@0.5", FailureKind::kLock, flat_spec().robot);
  write_file_atomic((dir.path / "gait.svg").string(), eval::gait_svg(eval::record_gait(policy, policy.config, lock, 1, 1, "flat"), "g"));
  const auto in = eval::read_report_inputs({dir.path.string(), test::source_path("results/failure_jt_cnn")});
  EXPECT_EQ(in.results.size(), 4u);
  EXPECT_EQ(in.gaits.size(), 1u);
  EXPECT_EQ(in.runs.size(), 1u);
  const auto report = eval::make_report(in, "test report", "Made by a `test`.");
  for (const char* id : {"table1", "returns", "table2", "multi", "lock_modes", "survival", "curves", "gait"})
    EXPECT_NE(report.html.find("id=\"" + std::string(id) + "\""), std::string::npos) << id;
  for (const char* title : {"## Table I", "## Table II", "## Multiple joints", "## Lock modes"})
    EXPECT_NE(report.markdown.find(title), std::string::npos) << title;
  EXPECT_EQ(report.html.find("<script"), std::string::npos);  // nothing to run, nothing to fetch

  const std::string html = (dir.path / "report.html").string(), dom = (dir.path / "dom.txt").string();
  write_file_atomic(html, report.html);
  const std::string cmd = "chromium --headless --no-sandbox --disable-gpu --enable-logging=stderr --dump-dom file://" +
                          html + " > " + dom + " 2> " + dom + ".err";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "chromium (scripts/setup.sh installs it) could not open the report";
  const std::string page = read_file(dom), log = read_file(dom + ".err");
  EXPECT_NE(page.find("Table II: one joint locked"), std::string::npos);
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
}

TEST(Report, RejectsWhatIsNotAProtocolResult) {
  test::ScratchDir dir;
  const std::string plain = dir.write("eval.json", R"({"mean_return": 1, "survival": 1})");
  const std::string other = dir.write("other.json", R"({"protocol": "speed", "label": "x"})");
  const std::string broken = dir.write("broken.json", "{");
  const std::string partial = dir.write("partial.json", R"({"protocol": "survival", "label": "x", "agent": {}, "terrains": {"all": 3}})");
  const std::string no_modes = dir.write("modes.json", R"({"protocol": "lock_modes", "label": "x", "agent": {}, "modes": {}})");
  for (const auto& path : {plain, other, broken, partial, no_modes, (dir.path / "missing.json").string()})
    EXPECT_THROW(eval::read_report_inputs({path}), InputError) << path;
  EXPECT_THROW(eval::read_report_inputs({}), InputError);
}

}  // namespace
}  // namespace ftquad
