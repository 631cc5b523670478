// `ftquad bench learn`: where a [JT] student's training iteration goes, each part against
// what it could be (env steps, batched acting, PPO minibatch updates against plain LibTorch
// forward + backward + Adam of the same networks, the whole iteration against the sum), and
// its frames/s against a teacher's on the same envs, threads and terrains in the same run, the
// two trainers' iterations alternating.
// With --nproc N: the student's figures per rank and in total for N data-parallel ranks,
// against one rank measured in the same run.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/cli/launcher.h"
#include "ftquad/cli/op_profile.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/rl/runner/trainer.h"

namespace ftquad::cli {
namespace {

namespace fs = std::filesystem;

struct BenchLearnOptions {
  ConfigOptions config;
  int iterations = 4, envs = -1, threads = -1;
  std::string adaptor;                // empty: the config's
  std::vector<std::string> terrains;  // empty: the config's
  bool profile = false;
  bool json = false;
  int nproc = 0;
};

// Where rank 0 of a `bench learn --nproc` job leaves the ranks' figures for the launcher.
const char* kRanksOut = "FTQUAD_BENCH_LEARN_RANKS_OUT";

// Samples/s of forward + backward + Adam through every network the update trains, on
// random inputs of the update's minibatch shapes, with no PPO around it. phi sees the rows
// of `envs` uninterrupted rollouts of `steps` steps (a minibatch by env).
double raw_update_rate(rl::Agent agent, int64_t envs, int64_t steps, int repeats) {
  const auto& s = agent->spec();
  const int64_t minibatch = envs * steps, rows_per_env = s.history + steps - 1;
  torch::optim::Adam opt(agent->parameters(), torch::optim::AdamOptions(1e-4));
  const auto obs = torch::randn({minibatch, s.obs_dim}), priv = torch::randn({minibatch, s.privileged_dim});
  const auto rows = torch::randn({envs * rows_per_env, s.obs_dim});
  const auto starts =
      (torch::arange(envs, torch::kLong).unsqueeze(1) * rows_per_env + torch::arange(steps, torch::kLong)).flatten();
  auto step = [&] {
    const auto z = agent->z(priv), z_hat = agent->phi->forward_windows(rows, starts);
    const auto loss = agent->action_mean(obs, z).square().mean() + agent->value(obs, priv).square().mean() +
                      (z - z_hat).square().mean();
    opt.zero_grad();
    loss.backward();
    opt.step();
  };
  step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < repeats; ++k) step();
  return minibatch * repeats / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// What the timed iterations of one run took (frames: all ranks').
struct Measured {
  double env_s = 0, act_s = 0, update_s = 0, wall = 0, frames = 0, samples = 0;
  double collective_s = 0;  // in the data-parallel collectives
  double train_fps() const { return frames / wall; }
};

// A trainer of `cfg` in a scratch folder of its own (`name`), and what its timed iterations took.
class Timed {
 public:
  Timed(Config cfg, const std::string& name, const rl::DataParallel& dp)
      : dir_(fs::temp_directory_path() / ("ftquad-bench-learn-" + name + "-" + std::to_string(::getpid()))) {
    cfg.set("train.progress", YAML::Node("off"));
    cfg.set("train.frames", YAML::Node(1e12));
    cfg.set("train.eval.every", YAML::Node(0));
    fs::remove_all(dir_);
    trainer_ = std::make_unique<rl::Trainer>(cfg, dir_.string(), false, dp);
  }
  ~Timed() {
    trainer_.reset();
    fs::remove_all(dir_);
  }
  rl::Trainer& trainer() { return *trainer_; }
  void untimed(int iterations) {  // first allocations, normaliser start, schedule
    for (int k = 0; k < iterations; ++k) trainer_->iterate();
  }
  void timed() {
    const auto t0 = std::chrono::steady_clock::now();
    trainer_->iterate();
    m.wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& s = trainer_->last();
    m.env_s += s.env_s;
    m.act_s += s.act_s;
    m.update_s += s.update_s;
    m.samples += static_cast<double>(s.update.samples);
    m.frames += static_cast<double>(trainer_->rollout_frames());
  }
  Measured m;

 private:
  fs::path dir_;
  std::unique_ptr<rl::Trainer> trainer_;
};

// Times `iterations` training iterations of `cfg` after `warmup` untimed ones; `after` sees
// the trainer once the timed iterations are done.
Measured measure(const Config& cfg, int warmup, int iterations, const std::function<void(rl::Trainer&)>& after = {},
                 const rl::DataParallel& dp = rl::single_process()) {
  Timed run(cfg, "run", dp);
  run.untimed(warmup);
  const double collectives_before = dp.collective_seconds();
  for (int k = 0; k < iterations; ++k) run.timed();
  run.m.collective_s = dp.collective_seconds() - collectives_before;
  if (after) after(run.trainer());
  return run.m;
}

// One rank of a `bench learn --nproc` job: its student's figures, gathered on rank 0.
void run_rank(const Config& student, int iterations) {
  const rl::DataParallel dp(rl::WorldSpec::from_environment(300));
  // One minibatch's gradient allreduce alone, repeated: the communication term of the cost model.
  double allreduce_s = 0, bucket_bytes = 0;
  const Measured m = measure(
      student, 2, iterations,
      [&](rl::Trainer& trainer) {
        const auto params = trainer.agent()->parameters();
        for (const auto& p : params) bucket_bytes += p.grad().defined() ? static_cast<double>(p.grad().nbytes()) : 0;
        std::vector<double> scalars(4, 0.0);
        const int repeats = 50;
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 0; k < repeats; ++k) dp.average_gradients(params, scalars);
        allreduce_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
      },
      dp);
  const int n = dp.world_size(), r = dp.rank();
  std::vector<double> figures(4 * n, 0.0);  // each rank fills its slots; the sum gathers them
  const double rank_frames = m.frames / n;
  figures[4 * r] = rank_frames / m.env_s;
  figures[4 * r + 1] = m.samples / m.update_s;
  figures[4 * r + 2] = rank_frames / m.wall;
  figures[4 * r + 3] = m.collective_s / m.wall;
  dp.sum(figures);
  if (!dp.leader()) return;
  nlohmann::json ranks = nlohmann::json::array();
  for (int k = 0; k < n; ++k)
    ranks.push_back({{"rank", k},
                     {"env_steps_per_s", figures[4 * k]},
                     {"update_samples_per_s", figures[4 * k + 1]},
                     {"train_fps", figures[4 * k + 2]},
                     {"collective_share", figures[4 * k + 3]}});
  const char* out = std::getenv(kRanksOut);
  if (!out) throw InputError(std::string(kRanksOut) + " is not set: run `bench learn --nproc N`, not its ranks");
  write_file_atomic(out, nlohmann::json{{"ranks", ranks},
                                        {"total_train_fps", m.train_fps()},
                                        {"gradient_bucket_bytes", bucket_bytes},
                                        {"gradient_allreduce_s", allreduce_s},
                                        {"allreduces_per_iteration", rl::PpoSpec::from_config(student).epochs *
                                                                         rl::PpoSpec::from_config(student).minibatches}}
                             .dump());
}

// `--nproc N`: one rank in this process, then N ranks as processes; their figures and ratio.
nlohmann::json scaling(const Config& student, const BenchLearnOptions& o) {
  const Measured one = measure(student, 2, o.iterations);
  const fs::path out = fs::temp_directory_path() / ("ftquad-bench-ranks-" + std::to_string(::getpid()) + ".json");
  ::setenv(kRanksOut, out.c_str(), 1);
  const int code = run_ranks(o.nproc);
  if (code != 0)
    throw std::runtime_error("bench learn --nproc: the ranks' job failed with exit code " + std::to_string(code));
  nlohmann::json j = nlohmann::json::parse(read_file(out.string()));
  fs::remove(out);
  j["nproc"] = o.nproc;
  j["one_rank_train_fps"] = one.train_fps();
  j["one_rank_env_steps_per_s"] = one.frames / one.env_s;
  j["one_rank_update_samples_per_s"] = one.samples / one.update_s;
  j["scaling_efficiency"] = j["total_train_fps"].get<double>() / (o.nproc * one.train_fps());
  return j;
}

void run(const BenchLearnOptions& o) {
  Config cfg = o.config.load("train/failure_jt_cnn.yaml");
  if (o.envs > 0) cfg.set("train.envs", YAML::Node(o.envs));
  if (o.threads >= 0) cfg.set("train.threads", YAML::Node(o.threads));
  if (o.iterations < 1) throw InputError("--iterations must be at least 1");
  if (!o.terrains.empty()) {
    cfg.set("terrain.types", YAML::Node(o.terrains));
  }
  Config student = cfg, teacher = cfg;
  // The student is timed in the phase that takes most of a [JT] run: alpha = 1, phi drives
  // the policy while acting and trains in every minibatch. The criterion holds at once.
  student.set("train.method", YAML::Node(rl::method_name(rl::Method::kJointTraining)));
  if (!o.adaptor.empty()) student.set("networks.adaptor.kind", YAML::Node(o.adaptor));
  student.set("train.jt.criterion.episode_length_s", YAML::Node(0.0));
  student.set("train.jt.criterion.forward_velocity", YAML::Node(-1e9));
  student.set("train.jt.criterion.return_share", YAML::Node(0.0));
  student.set("train.jt.criterion.hold", YAML::Node(1));
  student.set("train.jt.ramp", YAML::Node("iterations"));
  student.set("train.jt.ramp_iterations", YAML::Node(1));
  teacher.set("train.method", YAML::Node(rl::method_name(rl::Method::kTeacher)));
  if (std::getenv("WORLD_SIZE")) return run_rank(student, o.iterations);

  nlohmann::json j;
  if (o.nproc > 0) {
    j = scaling(student, o);
    j["envs_per_rank"] = student.integer("train.envs");
    j["threads_per_rank"] = rl::TrainSpec::from_config(student).threads;
    j["terrain"] = student.strs("terrain.types");
    std::cout << (o.json ? j.dump(2) : j.dump()) << "\n";
    return;
  }
  const auto ppo = rl::PpoSpec::from_config(student);
  // The student's and the teacher's iterations alternate, so that the ratio compares the two
  // under the same load, however the machine's speed moves during the run.
  Measured s, t;
  {
    Timed timed_student(student, "student", rl::single_process()),
        timed_teacher(teacher, "teacher", rl::single_process());
    timed_student.untimed(2);
    timed_teacher.untimed(1);
    for (int k = 0; k < o.iterations; ++k) timed_student.timed(), timed_teacher.timed();
    s = timed_student.m, t = timed_teacher.m;
    rl::Trainer& trainer = timed_student.trainer();
    const int64_t envs_per_minibatch = trainer.spec().envs / ppo.minibatches;
    j["minibatch"] = ppo.steps_per_env * envs_per_minibatch;
    j["raw_update_samples_per_s"] =
        raw_update_rate(trainer.agent(), envs_per_minibatch, ppo.steps_per_env, 2 * ppo.minibatches);
    j["alpha"] = trainer.last().alpha;
    j["envs"] = trainer.spec().envs;
    j["threads"] = trainer.spec().threads;
    j["networks"] = trainer.agent()->spec().describe();
  }
  const double env_rate = s.frames / s.env_s, act_rate = s.frames / s.act_s, update_rate = s.samples / s.update_s;
  j["config"] = o.config.file.empty() ? "configs/train/failure_jt_cnn.yaml" : o.config.file;
  j["terrain"] = student.strs("terrain.types");
  j["mujoco"] = mujoco_version();
  j["iterations"] = o.iterations;
  j["epochs"] = ppo.epochs;
  j["env_steps_per_s"] = env_rate;
  j["act_samples_per_s"] = act_rate;
  j["update_samples_per_s"] = update_rate;
  j["update_ratio"] = update_rate / j["raw_update_samples_per_s"].get<double>();
  j["train_fps"] = s.train_fps();
  j["expected_fps"] = 1.0 / (1.0 / env_rate + 1.0 / act_rate + ppo.epochs / update_rate);
  j["train_ratio"] = s.train_fps() / j["expected_fps"].get<double>();
  j["teacher_train_fps"] = t.train_fps();
  j["teacher_env_steps_per_s"] = t.frames / t.env_s;
  j["teacher_update_samples_per_s"] = t.samples / t.update_s;
  j["student_teacher_fps_ratio"] = s.train_fps() / t.train_fps();
  if (o.profile) {
    // Two more student iterations under LibTorch's profiler: where the operators' time goes.
    measure(student, 2, 0, [&](rl::Trainer& trainer) {
      j["profile"] = profile_ops([&] {
        for (int k = 0; k < 2; ++k) trainer.iterate();
      });
      j["profile"]["iterations"] = 2;
    });
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& [k, v] : j.items()) std::cout << k << ": " << v << "\n";
  }
}

}  // namespace

void add_bench_learn(CLI::App* bench) {
  auto o = std::make_shared<BenchLearnOptions>();
  CLI::App* cmd = bench->add_subcommand("learn", "a training iteration's parts against their bare costs");
  o->config.add_to(cmd, "configs/train/failure_jt_cnn.yaml");
  cmd->add_option("--iterations", o->iterations, "timed training iterations of each run (after warm-up ones)");
  cmd->add_option("--envs", o->envs, "parallel envs (default: the config's)");
  cmd->add_option("--threads", o->threads, "threads (0: every core; default: the config's)");
  cmd->add_option("--adaptor", o->adaptor, "the student's phi: cnn | tcn (default: the config's)")
      ->check(CLI::IsMember({"cnn", "tcn"}));
  cmd->add_option("--terrain", o->terrains, "terrain types, comma-separated (default: the config's)")
      ->delimiter(',')
      ->check(CLI::IsMember(tile_type_names()));
  cmd->add_flag("--profile", o->profile, "also profile two student iterations by LibTorch operator");
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->add_option("--nproc", o->nproc,
                  "the student's figures for this many data-parallel ranks (--envs, --threads per rank)"
                  " against one rank, in the same run")
      ->check(CLI::PositiveNumber);
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
