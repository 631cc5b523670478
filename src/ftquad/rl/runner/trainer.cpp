#include "ftquad/rl/runner/trainer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include <ATen/CPUGeneratorImpl.h>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/rl/algorithm/env_tensors.h"
#include "ftquad/rl/runner/evaluate.h"

namespace ftquad::rl {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

const int kCheckpointsKept = 3;

// Rank r > 0 draws its own episodes and action noise: seeds offset by r (rank 0 keeps the
// one-process seeds).
unsigned long rank_offset(const DataParallel& dp) { return 1000003ul * static_cast<unsigned long>(dp.rank()); }

// [N] uint8 flags as a float tensor.
torch::Tensor flags(const uint8_t* f, int64_t n) {
  return torch::from_blob(const_cast<uint8_t*>(f), {n}, torch::kUInt8).to(torch::kFloat32);
}

// The rollout's figures for the metrics line: sums over its steps and envs.
struct RolloutTally {
  double velocity = 0, returns = 0, lengths = 0, episodes = 0;
  std::array<double, kNumRewardTerms> terms{};

  void add(const VecEnv& env) {
    const float* vel = env.forward_velocity();
    const float* rt = env.reward_terms();
    for (int i = 0; i < env.num_envs(); ++i) {
      velocity += vel[i];
      for (int k = 0; k < kNumRewardTerms; ++k) terms[k] += rt[i * kNumRewardTerms + k];
      if (env.done()[i]) {
        ++episodes;
        returns += env.episode_return()[i];
        lengths += env.episode_length()[i];
      }
    }
  }
  // {samples, velocity, returns, lengths, episodes, terms...}, to sum over ranks.
  std::vector<double> totals(int64_t samples) const {
    std::vector<double> v{static_cast<double>(samples), velocity, returns, lengths, episodes};
    v.insert(v.end(), terms.begin(), terms.end());
    return v;
  }
};

// A run killed while saving leaves its atomic writes' temporary files (`<file>.tmp`) behind;
// what they were to replace is whole.
void remove_partial_writes(const fs::path& run_dir) {
  for (const fs::path& dir : {run_dir, run_dir / "checkpoints"})
    if (fs::is_directory(dir))
      for (const auto& f : fs::directory_iterator(dir))
        if (f.path().extension() == ".tmp") fs::remove(f.path());
}

}  // namespace

Trainer::Trainer(const Config& cfg, const std::string& run_dir, bool resume, const DataParallel& dp)
    : dp_(dp),
      cfg_(cfg),
      config_yaml_(cfg.dump()),
      run_dir_(run_dir),
      spec_(TrainSpec::from_config(cfg)),
      ppo_spec_(PpoSpec::from_config(cfg)),
      schedule_(ScheduleSpec::from_config(cfg)),
      penalties_(PenaltyCurriculumSpec::from_config(cfg), spec_.penalty_frames()),
      learner_reward_(spec_.envs),
      progress_(dp.leader() ? spec_.progress : "off") {
  const EnvSpec env_spec = EnvSpec::from_config(cfg);
  const NetSpec net = NetSpec::from_config(cfg, env_spec);
  dp_.require_same("config", config_yaml_);
  std::string checkpoint = newest_checkpoint(run_dir);
  if (resume && dp_.world_size() > 1) checkpoint = receive_checkpoint(checkpoint);
  if (resume && checkpoint.empty()) throw InputError("--resume: no checkpoint in '" + run_dir + "/checkpoints'");
  if (dp_.leader() && !resume && !checkpoint.empty())
    throw InputError("run folder '" + run_dir +
                     "' already holds a run; pass --resume to continue it or choose another --run-dir");
  if (dp_.leader()) remove_partial_writes(run_dir);

  torch::manual_seed(spec_.seed);
  torch::set_num_threads(spec_.threads);
  agent_ = Agent(net);
  ppo_ = std::make_unique<Ppo>(agent_, ppo_spec_, dp_);
  regression_ = std::make_unique<AdaptorRegression>(
      agent_,
      RegressionSpec{ppo_spec_.steps_per_env, spec_.ss_epochs, spec_.ss_minibatches, ppo_spec_.minibatch_by,
                     spec_.ss_learning_rate, spec_.ss_teacher_rollouts},
      dp_);
  if (resume) {
    state_ = load_checkpoint(checkpoint, agent_, ppo_->optimizer(), regression_->optimizer());
    // One run, one physics: its curves and its policy would otherwise belong to neither.
    if (state_.mujoco != mujoco_version())
      throw InputError("run folder '" + run_dir + "' was trained under MuJoCo " + state_.mujoco +
                       "; this ftquad runs MuJoCo " + mujoco_version() +
                       ": resume it with a build of its version or start a new run");
    ppo_->set_learning_rate(state_.learning_rate);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(state_.rng);  // rank 0's; the others reseed below
  } else if (spec_.method == Method::kSeparateSupervised && !spec_.ss_teacher.empty()) {
    state_ = load_teacher(spec_.ss_teacher, agent_);
    if (state_.frames < spec_.ss_phase1)
      throw InputError("'train.ss.teacher': '" + spec_.ss_teacher + "' trained " + std::to_string(state_.frames) +
                       " frames, fewer than phase 1's " + std::to_string(spec_.ss_phase1));
    // Its frames count as phase 1's: a teacher that trained past both phases' budget would
    // leave no phase 2, and the run would end at once.
    if (state_.frames >= spec_.total_frames())
      throw InputError("'train.ss.teacher': '" + spec_.ss_teacher + "' trained " + std::to_string(state_.frames) +
                       " frames, the whole budget of both phases (" + std::to_string(spec_.total_frames()) +
                       "): set train.ss.phase1_frames to its frames");
  } else if (spec_.method == Method::kJointTraining && !spec_.jt_teacher.empty()) {
    // The public reproduction's recipe: [JT] from a trained teacher, its optimiser state and
    // learning rate carried over (a fresh optimiser spiked the first updates' KL there).
    state_ = load_teacher(spec_.jt_teacher, agent_, &ppo_->optimizer());
    ppo_->set_learning_rate(state_.learning_rate);
    if (state_.frames >= spec_.frames)
      throw InputError("'train.jt.teacher': '" + spec_.jt_teacher + "' trained " + std::to_string(state_.frames) +
                       " frames, the whole budget (" + std::to_string(spec_.frames) + ")");
  }
  // The curricula keep the budget of the run's first start: a resume with a larger --frames
  // goes on from the penalty weight and alpha it reached instead of lowering them.
  if (state_.curriculum_frames < 0) state_.curriculum_frames = spec_.penalty_frames();
  if (state_.curriculum_frames != spec_.penalty_frames()) {
    penalties_ = PenaltyCurriculum(PenaltyCurriculumSpec::from_config(cfg), state_.curriculum_frames);
    ScheduleSpec laid = ScheduleSpec::from_config(cfg);
    laid.budget_frames = state_.curriculum_frames;
    schedule_ = JointSchedule(laid);
  }
  if (resume) schedule_.restore(state_.schedule_held, state_.schedule_ramp, state_.schedule_ramp_start, state_.frames);
  // Every rank starts from rank 0's parameters and normalisers (equal already, by seed or
  // checkpoint: this makes it so).
  dp_.broadcast(agent_->parameters());
  dp_.broadcast(agent_->buffers());
  if (dp_.rank() > 0) torch::manual_seed(spec_.seed + rank_offset(dp_) + 7919ul * state_.iteration);
  if (dp_.leader()) fs::create_directories(fs::path(run_dir) / "checkpoints");
  // The env is not in the checkpoint (its curriculum levels are): a resumed run starts fresh
  // episodes, seeded apart.
  const unsigned long env_seed = spec_.seed + rank_offset(dp_) + 7919ul * state_.iteration;
  env_ = std::make_unique<VecEnv>(env_spec, spec_.envs, spec_.threads, env_seed);
  curriculum_ =
      std::make_unique<TerrainCurriculum>(CurriculumSpec::from_config(cfg), *env_, env_seed, state_.terrain_levels);
  if (spec_.stagger) env_->stagger_episodes();
  ppo_->init_storage(spec_.envs, spec_.method == Method::kJointTraining);
  if (spec_.method == Method::kSeparateSupervised || spec_.jt_dagger_every > 0) regression_->init_storage(spec_.envs);
  if (dp_.leader()) {
    write_file_atomic((fs::path(run_dir) / "config.yaml").string(), config_yaml_);
    write_file_atomic((fs::path(run_dir) / "build.json").string(),
                      nlohmann::json{{"mujoco", mujoco_version()}}.dump(2) + "\n");
    log_ = std::make_unique<MetricsLog>(run_dir, resume ? state_.iteration : -1);
  }
}

std::string Trainer::receive_checkpoint(const std::string& leader_checkpoint) {
  // An empty name: rank 0 has no checkpoint, and every rank reports it.
  const std::string name = dp_.share("resume_name", fs::path(leader_checkpoint).filename().string());
  if (name.empty()) return "";
  const std::string content = dp_.share("resume_checkpoint", dp_.leader() ? read_file(leader_checkpoint) : "");
  if (dp_.leader()) return leader_checkpoint;
  const fs::path path = fs::path(run_dir_) / "checkpoints" / name;
  if (!fs::exists(path) || read_file(path.string()) != content) {  // else a folder shared with rank 0
    fs::create_directories(path.parent_path());
    write_file_atomic(path.string(), content);
  }
  return path.string();
}

JointWeights Trainer::weights() const {
  JointWeights w;
  w.adaptation_moves_mu = spec_.adaptation_moves_mu;
  if (spec_.method == Method::kJointTraining) {
    w.alpha = schedule_.alpha();
    w.beta = schedule_.beta();
    const double end = spec_.jt_regularization_end * static_cast<double>(state_.curriculum_frames);
    w.regularization = spec_.jt_regularization * std::min(1.0, static_cast<double>(state_.frames) / end);
  }
  return w;
}

void Trainer::collect(Learner& learner) {
  const auto start = Clock::now();
  const int64_t T = ppo_spec_.steps_per_env, N = spec_.envs;
  const bool with_history = learner.needs_history();
  double env_s = 0;
  RolloutTally tally;
  const SimFaultCounts faults_before = env_->sim_faults();
  for (int64_t t = 0; t < T; ++t) {
    const torch::Tensor action = learner.act({obs_tensor(*env_), privileged_tensor(*env_),
                                              with_history ? history_tensor(*env_) : torch::Tensor(), env_->done()});
    const auto env_start = Clock::now();
    env_->step(action.data_ptr<float>());
    env_s += since(env_start);
    curriculum_->update();
    learner.process_step(torch::from_blob(const_cast<float*>(learner_reward()), {N}), flags(env_->done(), N),
                         flags(env_->timeout(), N));
    tally.add(*env_);
  }
  learner.compute_returns({obs_tensor(*env_), privileged_tensor(*env_), torch::Tensor(), nullptr});

  // The figures of all ranks' envs: the schedule's criterion moves alpha on every rank at once.
  std::vector<double> totals = tally.totals(T * N);
  const SimFaultCounts faults_after = env_->sim_faults();
  for (int k = 0; k < kNumSimFaults; ++k) totals.push_back(static_cast<double>(faults_after[k] - faults_before[k]));
  dp_.sum(totals);
  const double samples = totals[0], velocity_sum = totals[1], return_sum = totals[2], length_sum = totals[3];
  const int episodes = static_cast<int>(totals[4]);
  for (int k = 0; k < kNumSimFaults; ++k) last_.sim_faults[k] = static_cast<int64_t>(totals[5 + kNumRewardTerms + k]);
  last_.collect_s = since(start);
  last_.env_s = env_s;
  last_.act_s = last_.collect_s - env_s;
  last_.forward_velocity = velocity_sum / samples;
  for (int k = 0; k < kNumRewardTerms; ++k) last_.reward_terms[k] = totals[5 + k] / samples;
  if (episodes > 0) {  // else the previous iteration's figures stand
    last_.mean_reward = return_sum / episodes;
    last_.mean_episode_length = length_sum / episodes;
  }
}

const float* Trainer::learner_reward() {
  if (last_.penalty_weight >= 1) return env_->reward();
  const RewardSpec& reward = env_->spec().reward;
  for (int i = 0; i < env_->num_envs(); ++i)
    learner_reward_[i] =
        reward_total(reward, env_->reward_terms() + static_cast<size_t>(i) * kNumRewardTerms, last_.penalty_weight);
  return learner_reward_.data();
}

void Trainer::iterate(bool with_check) {
  const auto start = Clock::now();
  const bool adapt = adapt_phase();
  const JointWeights w = weights();
  last_.alpha = adapt ? 1.0 : w.alpha;
  last_.beta = adapt ? 1.0 : w.beta;
  // [SS] phase 1 trains a teacher.
  last_.phase =
      adapt ? "adaptation" : method_name(spec_.method == Method::kSeparateSupervised ? Method::kTeacher : spec_.method);
  last_.penalty_weight = penalties_.weight(state_.frames);
  last_.regularization = w.regularization;
  agent_->train();
  // DAgger inside [JT]: phi alone regressed on z over a rollout the student drives, before
  // the PPO rollout (whose figures the iteration reports and the schedule reads).
  last_.dagger_loss = -1;
  if (spec_.method == Method::kJointTraining && spec_.jt_dagger_every > 0 && state_.iteration > 0 &&
      state_.iteration % spec_.jt_dagger_every == 0) {
    collect(*regression_);
    last_.dagger_loss = regression_->update().adaptation_loss;
    state_.frames += rollout_frames();
  }
  ppo_->set_weights(w);
  Learner& learner = adapt ? static_cast<Learner&>(*regression_) : *ppo_;
  collect(learner);
  const auto update_start = Clock::now();
  last_.update = learner.update();
  last_.update_s = since(update_start);

  state_.iteration += 1;
  state_.frames += rollout_frames();
  if (spec_.method == Method::kJointTraining)
    schedule_.observe(last_.mean_episode_length * env_->spec().task.control_dt(), last_.forward_velocity,
                      last_.mean_reward, state_.frames);
  const double iteration_s = since(start);
  state_.wall_s += iteration_s;
  last_fps_ = rollout_frames() / iteration_s;
  if (!dp_.leader()) return;
  nlohmann::json line = metrics_line();
  if (last_.dagger_loss >= 0) line["dagger_loss"] = last_.dagger_loss;
  if (with_check) {
    const CheckStats c = check();
    line["check"] = {{"forward_velocity", c.forward_velocity},
                     {"survival", c.survival},
                     {"mean_return", c.mean_return},
                     {"seconds", c.seconds}};
  }
  log_->write(line);
  show_progress();
}

nlohmann::json Trainer::metrics_line() const {
  nlohmann::json terms;
  for (int k = 0; k < kNumRewardTerms; ++k) terms[reward_term_names()[k]] = last_.reward_terms[k];
  nlohmann::json faults;
  for (int k = 0; k < kNumSimFaults; ++k) faults[sim_fault_name(static_cast<SimFault>(k))] = last_.sim_faults[k];
  const double dt = env_->spec().task.control_dt();
  return {{"iteration", state_.iteration},
          {"frames", state_.frames},
          {"wall_s", state_.wall_s},
          {"fps", last_fps_},
          {"world_size", dp_.world_size()},
          {"collect_s", last_.collect_s},
          {"env_s", last_.env_s},
          {"act_s", last_.act_s},
          {"update_s", last_.update_s},
          {"mean_reward", last_.mean_reward},
          {"mean_episode_length", last_.mean_episode_length},
          {"mean_episode_length_s", last_.mean_episode_length * dt},
          {"forward_velocity", last_.forward_velocity},
          {"reward_terms", terms},
          {"sim_faults", faults},
          {"value_loss", last_.update.value_loss},
          {"surrogate_loss", last_.update.surrogate_loss},
          {"entropy", last_.update.entropy},
          {"kl", last_.update.kl},
          {"lr", last_.update.learning_rate},
          {"alpha", last_.alpha},
          {"beta", last_.beta},
          {"penalty_weight", last_.penalty_weight},
          {"adaptation_loss", last_.update.adaptation_loss},
          {"kl_first", last_.update.kl_first},
          {"kl_stopped", last_.update.kl_stopped},
          {"regularization", last_.regularization},
          {"action_std", agent_->std().mean().item<double>()},
          {"terrain_level", curriculum_->mean_level()},
          {"phase", last_.phase}};
}

CheckStats Trainer::check() {
  const auto start = Clock::now();
  LoadedPolicy policy;
  policy.agent = agent_;
  policy.student = spec_.student();
  Config env_cfg = cfg_;
  env_cfg.set("failure.enabled", YAML::Node(spec_.eval_failures));
  FixedEpisodes o;
  o.episodes = spec_.eval_episodes;
  o.seconds = spec_.eval_seconds;
  o.threads = spec_.threads;
  o.seed = spec_.seed + 104729ul * static_cast<unsigned long>(state_.iteration + 1);
  agent_->eval();
  const EpisodeTotals r = evaluate(policy, env_cfg, o);
  agent_->train();
  return CheckStats{since(start), r.forward_velocity, r.survival, r.mean_return};
}

void Trainer::show_progress() {
  const double left = static_cast<double>(spec_.total_frames() - state_.frames);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "it %ld  %.2fM/%.2fM frames  %.0f fps  reward %.2f  len %.1fs  v %.2f m/s  alpha %.2f  ETA %s",
                static_cast<long>(state_.iteration), state_.frames / 1e6, spec_.total_frames() / 1e6, last_fps_,
                last_.mean_reward, last_.mean_episode_length * env_->spec().task.control_dt(), last_.forward_velocity,
                last_.alpha, format_duration(std::max(0.0, left) / std::max(last_fps_, 1.0)).c_str());
  progress_.show(buf);
}

void Trainer::save() {
  dp_.require_identical(agent_->parameters(), "parameters");
  if (!dp_.leader()) return;
  state_.learning_rate = ppo_->learning_rate();
  state_.schedule_held = schedule_.held();
  state_.schedule_ramp = schedule_.ramp();
  state_.schedule_ramp_start = schedule_.ramp_start();
  state_.rng = at::detail::getDefaultCPUGenerator().get_state();
  state_.terrain_levels = curriculum_->levels();
  char name[32];
  std::snprintf(name, sizeof name, "iter_%06ld.pt", static_cast<long>(state_.iteration));
  const fs::path dir = fs::path(run_dir_) / "checkpoints";
  save_checkpoint((dir / name).string(), agent_, ppo_->optimizer(), regression_->optimizer(), state_, config_yaml_);
  save_policy((fs::path(run_dir_) / "policy.pt").string(), agent_, spec_.student(), config_yaml_);
  std::vector<std::string> old;
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().extension() == ".pt" && f.path().filename().string().rfind("iter_", 0) == 0)
      old.push_back(f.path().string());
  std::sort(old.begin(), old.end());
  for (size_t k = 0; k + kCheckpointsKept < old.size(); ++k) fs::remove(old[k]);
}

void Trainer::run(const std::atomic<bool>& stop, int64_t max_iterations, int64_t until) {
  // A stop on any rank stops every rank at the same iteration.
  for (int64_t n = 0; !finished() && (until < 0 || state_.frames < until) && !dp_.any(stop) &&
                      (max_iterations < 0 || n < max_iterations);
       ++n) {
    iterate(spec_.eval_every > 0 && (state_.iteration + 1) % spec_.eval_every == 0);
    if (state_.iteration % spec_.checkpoint_every == 0) save();
  }
  progress_.finish();
  save();
}

bool train_run(const Config& cfg, const std::string& run_dir, const std::atomic<bool>& stop, int64_t until) {
  Trainer trainer(cfg, run_dir, !newest_checkpoint(run_dir).empty());
  trainer.run(stop, -1, until);
  return until < 0 ? trainer.finished() : trainer.frames() >= until;
}

}  // namespace ftquad::rl
