// Data-parallel training over c10d's Gloo process group on 127.0.0.1: the collectives in
// one process (a thread per rank, each with its own process group), and `ftquad train`
// with several ranks as processes (--nproc, torchrun, hand-set variables), their faults included.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "ftquad/common/error.h"
#include "ftquad/common/local_port.h"
#include "ftquad/rl/algorithm/ppo.h"
#include "ftquad/rl/parallel/data_parallel.h"
#include "ftquad/rl/runner/trainer.h"
#include "helpers.h"

namespace ftquad {
namespace {

using test::CliRun;
using test::ftquad;
using test::ftquad_command;
using Agent = rl::Agent;

// Runs fn on `world` ranks, a thread each; rethrows the first rank's failure.
void on_ranks(int world, const std::function<void(const rl::DataParallel&)>& fn) {
  rl::WorldSpec w;
  w.world_size = world;
  w.master_port = free_local_port();
  w.timeout = std::chrono::seconds(60);
  std::vector<std::exception_ptr> errors(world);
  std::vector<std::thread> threads;
  for (int r = 0; r < world; ++r)
    threads.emplace_back([&, r] {
      try {
        rl::WorldSpec mine = w;
        mine.rank = r;
        const rl::DataParallel dp(mine);
        fn(dp);
      } catch (...) {
        errors[r] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

const rl::NetSpec& net() {
  static const rl::NetSpec spec = rl::NetSpec::from_config(Config(), EnvSpec::from_config(Config()));
  return spec;
}

// `count` agents with the same initial parameters.
std::vector<Agent> equal_agents(int count) {
  std::vector<Agent> out;
  for (int k = 0; k < count; ++k) {
    torch::manual_seed(11);
    out.emplace_back(net());
  }
  return out;
}

// A loss through mu, phi, pi, the critic and log_std, as a mean over the samples.
torch::Tensor loss_of(Agent& agent, const torch::Tensor& obs, const torch::Tensor& priv, const torch::Tensor& history) {
  const auto z = agent->z(priv), z_hat = agent->z_hat(history);
  return agent->action_mean(obs, z).square().mean() + agent->value(obs, priv).square().mean() +
         (z - z_hat).square().mean() + agent->log_std.square().sum();
}

TEST(DataParallel, GradientsOfTwoRanksOnHalvesEqualOneRankOnTheWhole) {
  torch::manual_seed(5);
  const int64_t B = 64;
  const auto obs = torch::randn({B, net().obs_dim}), priv = torch::randn({B, net().privileged_dim});
  const auto history = torch::randn({B, net().history, net().obs_dim});
  auto agents = equal_agents(3);
  loss_of(agents[0], obs, priv, history).backward();
  std::vector<double> scalars_of_rank[2];
  on_ranks(2, [&](const rl::DataParallel& dp) {
    const int r = dp.rank();
    Agent& a = agents[1 + r];
    loss_of(a, obs.narrow(0, r * B / 2, B / 2), priv.narrow(0, r * B / 2, B / 2), history.narrow(0, r * B / 2, B / 2))
        .backward();
    scalars_of_rank[r] = {1.0 + r, 10.0 * r};
    dp.average_gradients(a->parameters(), scalars_of_rank[r]);
  });
  const auto whole = agents[0]->parameters();
  int compared = 0;
  for (int r = 0; r < 2; ++r) {
    const auto part = agents[1 + r]->parameters();
    for (size_t k = 0; k < whole.size(); ++k) {
      if (!whole[k].grad().defined()) continue;
      ++compared;
      EXPECT_TRUE(torch::allclose(part[k].grad(), whole[k].grad(), 1e-4, 1e-6))
          << "parameter " << k << " of rank " << r;
    }
    EXPECT_DOUBLE_EQ(scalars_of_rank[r][0], 1.5);
    EXPECT_DOUBLE_EQ(scalars_of_rank[r][1], 5.0);
  }
  EXPECT_EQ(compared, 2 * static_cast<int>(whole.size()));  // mu, phi, pi, critic and log_std all have gradients
}

TEST(DataParallel, NormaliserStatisticsMergeExactlyOverRanks) {
  torch::manual_seed(6);
  const auto x = torch::randn({120, 5}) * 3 + 7, adv = torch::randn({90}) * 2 - 1;
  rl::Normalizer whole(5, true);
  for (int k = 0; k < 2; ++k) {  // two rollouts
    const auto m = rl::single_process().moments(x.narrow(0, 60 * k, 60));
    whole->update(m.mean, m.var, m.count);
  }
  rl::Normalizer of_rank[2] = {rl::Normalizer(5, true), rl::Normalizer(5, true)};
  torch::Tensor adv_mean[2], adv_std[2];
  on_ranks(2, [&](const rl::DataParallel& dp) {
    const int r = dp.rank();
    for (int k = 0; k < 2; ++k) {  // each rank holds 30 of the rollout's 60 rows
      const auto m = dp.moments(x.narrow(0, 60 * k + 30 * r, 30));
      EXPECT_EQ(m.count, 60);
      of_rank[r]->update(m.mean, m.var, m.count);
    }
    std::tie(adv_mean[r], adv_std[r]) = dp.mean_and_std(adv.narrow(0, 45 * r, 45));
  });
  for (int r = 0; r < 2; ++r) {
    EXPECT_TRUE(torch::allclose(of_rank[r]->mean, whole->mean, 1e-5, 1e-6)) << r;
    EXPECT_TRUE(torch::allclose(of_rank[r]->var, whole->var, 1e-5, 1e-6)) << r;
    EXPECT_EQ(of_rank[r]->count.item<double>(), whole->count.item<double>());
    EXPECT_NEAR(adv_mean[r].item<double>(), adv.mean().item<double>(), 1e-5);
    EXPECT_NEAR(adv_std[r].item<double>(), adv.std().item<double>(), 1e-5);
  }
}

// A rollout of random samples, different for each seed.
rl::Rollout random_rollout(uint64_t seed) {
  torch::manual_seed(seed);
  rl::Rollout r(4, 8, net(), true);
  for (auto* t : {&r.obs, &r.priv, &r.actions, &r.mean, &r.rewards, &r.values}) t->normal_();
  const uint8_t restarted[8] = {0, 1, 0, 0, 0, 0, 1, 0};
  for (int t = 0; t < 4; ++t) r.history->record(t, torch::randn({8, net().history, net().obs_dim}), restarted);
  r.log_prob = -torch::rand({4, 8}) * 10;
  r.std = torch::ones({net().action_dim});
  rl::compute_gae(r.rewards, r.values, r.dones, torch::zeros({8}), 0.99, 0.95, r.advantages, r.returns);
  return r;
}

TEST(DataParallel, PpoUpdatesOnDifferentSamplesKeepEveryRanksParametersBitIdentical) {
  auto agents = equal_agents(2);
  const auto before = agents[0]->parameters()[0].clone();
  std::vector<rl::Rollout> rollouts;
  for (uint64_t r = 0; r < 2; ++r) rollouts.push_back(random_rollout(100 + r));
  double lr[2];
  on_ranks(2, [&](const rl::DataParallel& dp) {
    rl::PpoSpec spec = rl::PpoSpec::from_config(Config());
    spec.epochs = 2;
    spec.minibatches = 2;
    rl::Ppo ppo(agents[dp.rank()], spec, dp);
    for (int k = 0; k < 3; ++k) ppo.update(rollouts[dp.rank()], {0.5, 1.0, false});  // [JT]: pi on a blend, phi trains
    lr[dp.rank()] = ppo.learning_rate();
  });
  const auto p0 = agents[0]->parameters(), p1 = agents[1]->parameters();
  for (size_t k = 0; k < p0.size(); ++k) EXPECT_TRUE(torch::equal(p0[k], p1[k])) << "parameter " << k;
  EXPECT_FALSE(torch::equal(p0[0], before));  // they learned
  EXPECT_EQ(lr[0], lr[1]);                    // the adaptive learning rate followed the mean KL on both
}

TEST(DataParallel, DivergedCopiesAreCaughtNamingTheRank) {
  std::string caught[2];
  on_ranks(2, [&](const rl::DataParallel& dp) {
    const auto same = torch::ones({3, 4});
    dp.require_identical({same}, "parameters");  // equal on both: no error
    const auto diverged = torch::ones({3, 4}) + (dp.rank() == 1 ? 1e-7 : 0.0);
    try {
      dp.require_identical({diverged}, "parameters");
    } catch (const std::logic_error& e) {
      caught[dp.rank()] = e.what();
    }
  });
  for (const auto& message : caught)
    EXPECT_NE(message.find("rank 1's parameters differ from rank 0's"), std::string::npos) << message;
}

// --- `ftquad train` with several ranks as processes ---

const char* kTinyRanks =
    "train --envs 4 --threads 1 --set ppo.steps_per_env=8 --set ppo.minibatches=2 --set train.progress=off"
    " --set train.eval.every=0 --set train.checkpoint_every=1";

std::vector<nlohmann::json> metrics(const std::string& run) { return test::json_lines(run + "/metrics.jsonl"); }

TEST(DataParallel, TrainWithTwoRanksCountsBothAndResumesTheirCounters) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string();
  const CliRun r = ftquad(std::string(kTinyRanks) + " --nproc 2 --frames 192 --run-dir " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 ranks"), std::string::npos) << r.output;
  auto lines = metrics(run);
  ASSERT_EQ(lines.size(), 3u);  // 2 ranks x 4 envs x 8 steps = 64 frames an iteration
  for (size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k]["world_size"], 2);
    EXPECT_EQ(lines[k]["frames"], 64 * static_cast<int>(k + 1));
  }
  EXPECT_TRUE(std::filesystem::exists(run + "/policy.pt"));

  const CliRun resumed = ftquad("train --nproc 2 --run-dir " + run + " --resume --frames 320");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  lines = metrics(run);
  ASSERT_EQ(lines.size(), 5u);
  for (size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k]["iteration"], static_cast<int>(k + 1));
    EXPECT_EQ(lines[k]["frames"], 64 * static_cast<int>(k + 1));
  }
}

// Starts a `--nproc 2` run in the background; returns the launcher's pid once the ranks have
// trained and checkpointed an iteration.
pid_t start_job(const std::string& run, const std::string& log, const std::string& extra) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd = std::string(FTQUAD_BINARY) + " " + kTinyRanks + " --nproc 2 --frames 100000000 --run-dir " +
                            run + " " + extra + " > " + log + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), nullptr);
    ::_exit(127);
  }
  // The first iteration's line (every rank has joined) and its checkpoint (written after
  // the line: a kill in between would leave nothing to resume).
  while (metrics(run).empty() || rl::newest_checkpoint(run).empty()) {
    int status;
    if (::waitpid(pid, &status, WNOHANG) == pid) ADD_FAILURE() << "the job ended before training";
    ::usleep(100000);
  }
  return pid;
}

// The launcher's child that runs `rank`.
pid_t rank_pid(pid_t launcher, int rank) {
  std::ifstream children("/proc/" + std::to_string(launcher) + "/task/" + std::to_string(launcher) + "/children");
  for (pid_t child; children >> child;) {
    std::ifstream env("/proc/" + std::to_string(child) + "/environ");
    const std::string vars = '\0' + std::string(std::istreambuf_iterator<char>(env), {});
    if (vars.find(std::string("\0RANK=", 6) + std::to_string(rank) + '\0') != std::string::npos) return child;
  }
  return -1;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(DataParallel, AKilledRankEndsTheJobWithItsNameAndLeavesNoProcess) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string(), log = (dir.path / "log").string();
  const pid_t job = start_job(run, log, "");
  const pid_t victim = rank_pid(job, 1), other = rank_pid(job, 0);
  ASSERT_GT(victim, 0);
  ASSERT_GT(other, 0);
  ::kill(victim, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(job, &status, 0), job);
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGKILL);
  const std::string out = read_all(log);
  EXPECT_NE(out.find("rank 1 of 2 was killed by signal 9"), std::string::npos) << out;
  EXPECT_NE(out.find("rank 0: the "), std::string::npos) << out;
  EXPECT_NE(out.find("failed, another rank died"), std::string::npos) << out;
  EXPECT_NE(::kill(other, 0), 0);  // rank 0 is gone too
  // The last checkpoint still loads: the run resumes (on one rank).
  const CliRun resumed = ftquad("train --run-dir " + run + " --resume --frames 0");
  EXPECT_EQ(resumed.code, 0) << resumed.output;
}

TEST(DataParallel, AHungRankEndsTheJobAfterTheTimeout) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string(), log = (dir.path / "log").string();
  const pid_t job = start_job(run, log, "--timeout 8");
  const pid_t victim = rank_pid(job, 1);
  ASSERT_GT(victim, 0);
  ::kill(victim, SIGSTOP);
  int status = 0;
  ASSERT_EQ(::waitpid(job, &status, 0), job);
  EXPECT_EQ(WEXITSTATUS(status), kExitPeerLost);
  const std::string out = read_all(log);
  EXPECT_NE(out.find("no answer from another rank within 8 s"), std::string::npos) << out;
  EXPECT_NE(out.find("rank 1 of 2 hung"), std::string::npos) << out;
  EXPECT_NE(::kill(victim, 0), 0);
}

TEST(DataParallel, ARankThatCannotReachTheStoreSaysWhere) {
  test::ScratchDir dir;
  const int port = free_local_port();
  const CliRun r =
      ftquad_command("RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(port) + " " +
                     FTQUAD_BINARY + " " + kTinyRanks + " --timeout 2 --run-dir " + (dir.path / "r").string());
  EXPECT_EQ(r.code, kExitPeerLost);
  EXPECT_NE(r.output.find("rank 1: cannot reach the store at 127.0.0.1:" + std::to_string(port) + " within 2 s"),
            std::string::npos)
      << r.output;
}

TEST(DataParallel, RanksWithDifferentConfigsAreRefused) {
  test::ScratchDir dir;
  const std::string vars = "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(free_local_port());
  auto rank = [&](int r, const std::string& seed) {
    return "RANK=" + std::to_string(r) + " " + vars + " " + FTQUAD_BINARY + " " + kTinyRanks + " --timeout 30 --seed " +
           seed + " --run-dir " + (dir.path / "r").string() + " > " +
           (dir.path / ("log" + std::to_string(r))).string() + " 2>&1";
  };
  const CliRun r =
      ftquad_command("{ (" + rank(0, "1") + "; echo rank0=$?) & (" + rank(1, "2") + "; echo rank1=$?); wait; }");
  EXPECT_NE(r.output.find("rank0=2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rank1=2"), std::string::npos) << r.output;
  const std::string log = read_all((dir.path / "log0").string());
  EXPECT_NE(log.find("rank 1's config differs from rank 0's: '  seed: 2' against rank 0's '  seed: 1'"),
            std::string::npos)
      << log;
}

TEST(DataParallel, ARankThatFailsByItselfIsNamedByTheOthers) {
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string();
  ASSERT_EQ(ftquad(std::string(kTinyRanks) + " --frames 32 --run-dir " + run).code, 0);
  // A resume whose rank 1 cannot place rank 0's checkpoint: its run folder cannot be made.
  const std::string vars = "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(free_local_port());
  auto rank = [&](int r, const std::string& run_dir) {
    return "RANK=" + std::to_string(r) + " " + vars + " " + FTQUAD_BINARY +
           " train --resume --frames 64 --timeout 60 --run-dir " + run_dir + " > " +
           (dir.path / ("log" + std::to_string(r))).string() + " 2>&1";
  };
  ftquad_command("{ " + rank(0, run) + " & " + rank(1, "/proc/ftquad_cannot_be_made") + "; wait; }");
  const std::string log = read_all((dir.path / "log0").string());
  EXPECT_NE(log.find("rank 0: "), std::string::npos) << log;
  EXPECT_NE(log.find("stopping because rank 1 failed: "), std::string::npos) << log;
  EXPECT_NE(read_all((dir.path / "log1").string()).find("ftquad_cannot_be_made"), std::string::npos);
}

TEST(DataParallel, TorchrunStartsTheRanks) {
  if (!std::filesystem::exists("/usr/bin/torchrun")) GTEST_SKIP() << "no torchrun (Debian's python3-torch)";
  test::ScratchDir dir;
  const std::string run = (dir.path / "run").string();
  // Debian's torchrun (1.13 on Python 3.11) fails on its own default stream settings ("0"):
  // --redirects 1 --tee 1 keeps every rank's output on the console.
  const CliRun r =
      ftquad_command("torchrun --no_python --nnodes 1 --nproc_per_node 2 --redirects 1 --tee 1 --log_dir " +
                     (dir.path / "logs").string() + " --master_port " + std::to_string(free_local_port()) + " " +
                     FTQUAD_BINARY + " " + kTinyRanks + " --frames 128 --run-dir " + run);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto lines = metrics(run);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1]["world_size"], 2);
  EXPECT_EQ(lines[1]["frames"], 128);
}

TEST(DataParallel, BenchLearnReportsEachRankTheTotalAndTheScalingEfficiency) {
  const CliRun r = ftquad("bench learn --nproc 2 --envs 8 --threads 1 --iterations 1 --set ppo.steps_per_env=8 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  ASSERT_EQ(j["ranks"].size(), 2u);
  double sum = 0;
  for (const auto& rank : j["ranks"]) {
    for (const char* key : {"env_steps_per_s", "update_samples_per_s", "train_fps", "collective_share"})
      EXPECT_GT(rank[key].get<double>(), 0) << key;
    sum += rank["train_fps"].get<double>();
  }
  EXPECT_NEAR(j["total_train_fps"].get<double>(), sum, 0.05 * sum);  // each rank's share of the same frames
  EXPECT_GT(j["one_rank_train_fps"].get<double>(), 0);
  EXPECT_GT(j["scaling_efficiency"].get<double>(), 0);
}

TEST(DataParallel, MalformedLauncherVariablesAreInputErrors) {
  for (const std::string vars : {"WORLD_SIZE=two", "WORLD_SIZE=2", "WORLD_SIZE=2 RANK=2 MASTER_ADDR=x MASTER_PORT=1",
                                 "WORLD_SIZE=2 RANK=0 MASTER_ADDR=127.0.0.1 MASTER_PORT=70000"}) {
    const CliRun r = ftquad_command(vars + " " + FTQUAD_BINARY + " " + kTinyRanks + " --run-dir /tmp/never");
    EXPECT_EQ(r.code, kExitInputError) << vars << ": " << r.output;
    EXPECT_NE(r.output.find("ftquad: error:"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace ftquad
