#include "ftquad/env/vec_env.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/env/observation.h"
#include "ftquad/env/sim_fault.h"

namespace ftquad {
namespace {

// Base orientation and velocities from the free joint (MuJoCo: linear velocity in the world
// frame, angular velocity in the body frame).
struct BaseState {
  mjtNum rot[9];                               // body to world, row-major
  std::array<double, 3> lin_vel{}, ang_vel{};  // body frame
  std::array<double, 3> gravity{};             // unit gravity direction, body frame
  double x = 0, y = 0, z = 0, yaw = 0;
  double heading_velocity = 0;  // world velocity along the heading: progress over the ground
};

BaseState base_state(const mjData* d, const RobotIndex& r) {
  BaseState b;
  const mjtNum* p = d->qpos + r.root_qpos;
  const mjtNum* v = d->qvel + r.root_dof;
  mju_quat2Mat(b.rot, p + 3);
  b.gravity = body_gravity(p + 3);
  for (int i = 0; i < 3; ++i) {
    b.lin_vel[i] = b.rot[i] * v[0] + b.rot[3 + i] * v[1] + b.rot[6 + i] * v[2];
    b.ang_vel[i] = v[3 + i];
  }
  b.x = p[0];
  b.y = p[1];
  b.z = p[2];
  b.yaw = std::atan2(b.rot[3], b.rot[0]);
  b.heading_velocity = std::cos(b.yaw) * v[0] + std::sin(b.yaw) * v[1];
  return b;
}

}  // namespace

VecEnv::VecEnv(const EnvSpec& spec, int num_envs, int threads, unsigned long seed)
    : spec_(spec),
      num_envs_(num_envs),
      privileged_dim_(::ftquad::privileged_dim(spec.terrain.num_points(), spec.task.commands)),
      terrain_(spec.terrain),
      scene_(spec.robot, terrain_, spec.task.physics_dt, spec.task.nativeccd),
      baseline_(scene_.model(), scene_.robot()),
      pool_(threads),
      obs_dim_(::ftquad::obs_dim(spec.task.commands, spec.obs)),
      resample_steps_(
          std::max(1, static_cast<int>(std::lround(spec.task.commands.resample_s / spec.task.control_dt())))) {
  if (num_envs < 1) throw InputError("env count must be at least 1, got " + std::to_string(num_envs));
  for (int w = 0; w < threads; ++w) worker_models_.push_back(scene_.copy_model());
  envs_.resize(num_envs);
  for (int i = 0; i < num_envs; ++i) {
    envs_[i].data.reset(mj_makeData(scene_.model()));
    envs_[i].rng = Rng(seed, static_cast<uint64_t>(i));
  }
  const size_t n = num_envs;
  obs_.assign(n * obs_dim_, 0);
  history_.assign(n * 2 * spec_.task.history * obs_dim_, 0);
  privileged_.assign(n * privileged_dim_, 0);
  reward_.assign(n, 0);
  reward_terms_.assign(n * kNumRewardTerms, 0);
  torques_.assign(n * kNumJoints, 0);
  done_.assign(n, 0);
  timeout_.assign(n, 0);
  episode_return_.assign(n, 0);
  episode_velocity_.assign(n, 0);
  step_velocity_.assign(n, 0);
  episode_length_.assign(n, 0);
  episode_failures_.resize(n);
  reset();
}

HistoryView VecEnv::history() const {
  const int h = spec_.task.history;
  // Each observation is written to ring slots p and p + H, so slots p+1 .. p+H always
  // hold the window oldest first, contiguous, with no copy of the window per step.
  return {history_.data() + static_cast<size_t>(history_head_ + 1) * obs_dim_, 2L * h * obs_dim_, obs_dim_, h,
          obs_dim_};
}

void VecEnv::set_tile(int env, int level, int column) {
  if (env < 0 || env >= num_envs_) throw InputError("env index " + std::to_string(env) + " out of range");
  if (level < -1 || column < -1 || level >= terrain_.levels() || column >= terrain_.num_types())
    throw InputError("tile (" + std::to_string(level) + ", " + std::to_string(column) + ") is outside the terrain");
  envs_[env].pinned_level = level;
  envs_[env].pinned_column = column;
}

void VecEnv::write_model(int env, mjModel* m) const {
  write_env_model(baseline_, scene_.robot(), spec_.failure, envs_[env].params, envs_[env].failures, m);
}

void VecEnv::reset() {
  history_head_ = spec_.task.history - 1;
  pool_.parallel_for(num_envs_, [this](int begin, int end, int worker) {
    for (int i = begin; i < end; ++i) {
      reset_env(i, worker_models_[worker].get());
      write_observation(i, true);
    }
  });
}

void VecEnv::stagger_episodes() {
  for (Env& e : envs_) e.time_limit = e.rng.integer(std::max(e.steps, 1), spec_.task.max_episode_steps());
}

void VecEnv::step(const float* actions) {
  history_head_ = (history_head_ + 1) % spec_.task.history;
  pool_.parallel_for(num_envs_, [this, actions](int begin, int end, int worker) {
    for (int i = begin; i < end; ++i)
      step_env(i, worker_models_[worker].get(), actions + static_cast<size_t>(i) * kNumJoints);
  });
}

SimFaultCounts VecEnv::sim_faults() const {
  SimFaultCounts total{};
  for (const Env& e : envs_)
    for (int k = 0; k < kNumSimFaults; ++k) total[k] += e.faults[k];
  return total;
}

void VecEnv::add_failure(int env, const FailureEvent& e) {
  FailureState& f = envs_[env].failures;
  if (f.count >= FailureState::kMax)
    throw InputError("at most " + std::to_string(FailureState::kMax) + " failures at once");
  f.events[f.count] = e;
  f.active[f.count] = false;
  ++f.count;
}

void VecEnv::reset_env(int i, mjModel* m) {
  Env& e = envs_[i];
  mjData* d = e.data.get();
  const RobotIndex& r = scene_.robot();
  const TaskSpec& task = spec_.task;
  e.params = DomainParams::sample(spec_.randomization, e.rng);
  sample_failures(spec_.failure, e.rng, e.failures);
  if (!e.pinned_failures.empty()) {
    e.failures.clear();
    for (const auto& f : e.pinned_failures) e.failures.events[e.failures.count++] = f;
  }
  write_env_model(baseline_, r, spec_.failure, e.params, e.failures, m);
  mj_resetData(m, d);

  e.level = e.pinned_level >= 0 ? e.pinned_level : e.rng.integer(0, terrain_.levels() - 1);
  e.column = e.pinned_column >= 0 ? e.pinned_column : i % terrain_.num_types();
  const auto center = terrain_.tile_center(e.level, e.column);
  const double x = center[0] + e.rng.uniform(-task.init_xy_jitter, task.init_xy_jitter);
  const double y = center[1] + e.rng.uniform(-task.init_xy_jitter, task.init_xy_jitter);
  const double yaw = e.rng.uniform(-task.init_yaw, task.init_yaw);
  mjtNum* root = d->qpos + r.root_qpos;
  root[0] = x;
  root[1] = y;
  root[2] = terrain_.height(x, y) + spec_.robot.spawn_height;
  root[3] = std::cos(0.5 * yaw);
  root[4] = root[5] = 0;
  root[6] = std::sin(0.5 * yaw);
  for (int j = 0; j < kNumJoints; ++j) {
    const double q = spec_.robot.default_pose[j] + e.rng.uniform(-task.init_joint_noise, task.init_joint_noise);
    d->qpos[r.qpos[j]] = std::clamp(q, r.range_lo[j], r.range_hi[j]);
  }
  mj_forward(m, d);
  // env.init.settle_s: the robot first stands, zero actions held by its PD, for U(0, settle_s),
  // as deploy's start-up ramp leaves it before the policy's first step.
  // torques() keeps the step that ended the episode, as without settling.
  if (task.init_settle_s > 0) {
    const float zero[kNumJoints] = {};
    float* tau = torques_.data() + static_cast<size_t>(i) * kNumJoints;
    std::array<float, kNumJoints> last;
    std::copy(tau, tau + kNumJoints, last.begin());
    const int steps = static_cast<int>(e.rng.uniform(0, task.init_settle_s) / task.control_dt());
    for (int k = 0; k < steps; ++k) simulate(i, m, zero);
    std::copy(last.begin(), last.end(), tau);
  }
  // A fresh guard after the settling, which it does not count.
  e.power_guard = PowerGuard(task.power_limit_w, task.power_guard_steps());

  e.steps = 0;
  e.time_limit = task.max_episode_steps();
  e.last_action.fill(0);
  e.qdot_prev.fill(0);
  e.air_time.fill(0);
  e.episode_return = e.episode_velocity = 0;
  e.contact = ground_contacts(d, r).feet;
  if (spec_.task.commands.enabled) draw_command(i, yaw);
}

void VecEnv::set_command(int env, const std::optional<CommandState>& c) {
  if (c && !spec_.task.commands.enabled) throw InputError("this env takes no command (task.commands.enabled is false)");
  envs_[env].pinned_command = c;
  if (c) draw_command(env, yaw_of(envs_[env].data->qpos + scene_.robot().root_qpos + 3));
}

void VecEnv::draw_command(int i, double yaw) {
  Env& e = envs_[i];
  if (e.pinned_command) {
    e.command = *e.pinned_command;
    e.command.heading += yaw;
  } else {
    e.command = sample_command(spec_.task.commands, yaw, e.rng);
  }
}

void VecEnv::step_env(int i, mjModel* m, const float* action) {
  Env& e = envs_[i];
  // A non-finite action (a learner's bug) ends the episode like a fall, before it reaches
  // the physics or the observation.
  if (!std::all_of(action, action + kNumJoints, [](float a) { return std::isfinite(a); })) {
    ++e.faults[static_cast<int>(SimFault::kNonFiniteAction)];
    clear_reward(i);
    finish_step(i, m, true, false);
    return;
  }
  mjData* d = e.data.get();
  const RobotIndex& r = scene_.robot();
  const TaskSpec& task = spec_.task;

  double q[kNumJoints];
  r.joint_positions(d, q);
  e.failures.update(e.steps * task.control_dt(), q);
  write_env_model(baseline_, r, spec_.failure, e.params, e.failures, m);
  clear_warnings(d);
  const Effort effort = simulate(i, m, action);
  ++e.steps;

  const std::optional<SimFault> fault = step_fault(m, d, effort.completed);
  if (fault) ++e.faults[static_cast<int>(*fault)];
  const GroundContacts contacts = ground_contacts(d, r);
  e.contact = contacts.feet;
  const BaseState base = base_state(d, r);

  RewardInputs in;
  in.lin_vel = base.lin_vel;
  in.ang_vel = base.ang_vel;
  r.joint_velocities(d, in.qdot.data());
  in.qdot_prev = e.qdot_prev;
  in.action = action;
  in.prev_action = e.last_action.data();
  in.power = effort.power;
  in.torque_sq = effort.torque_sq;
  in.collisions = contacts.collisions;
  double q_after[kNumJoints];
  r.joint_positions(d, q_after);
  in.joint_limit_excess =
      joint_limit_excess(q_after, r.range_lo.data(), r.range_hi.data(), spec_.reward.soft_joint_limit);
  if (task.commands.enabled)  // without commands the command reads zero, and stand_still must not fire
    for (int j = 0; j < kNumJoints; ++j) in.pose_deviation += std::abs(q_after[j] - spec_.robot.default_pose[j]);
  in.command = e.command.command;
  for (int f = 0; f < kNumFeet; ++f) {
    e.air_time[f] += task.control_dt();
    if (e.contact[f]) {
      if (e.air_time[f] > task.control_dt()) in.air_time_reward += e.air_time[f] - spec_.reward.air_time_target;
      e.air_time[f] = 0;
    }
  }
  if (!fault)
    reward_[i] = compute_reward(spec_.reward, in, task.control_dt(),
                                reward_terms_.data() + static_cast<size_t>(i) * kNumRewardTerms);
  else clear_reward(i);
  e.qdot_prev = in.qdot;
  std::copy(action, action + kNumJoints, e.last_action.begin());
  e.episode_return += reward_[i];
  e.episode_velocity += base.heading_velocity;
  step_velocity_[i] = static_cast<float>(base.heading_velocity);

  const bool fell = fault || effort.power_stop || contacts.terminate ||
                    base.gravity[2] > -std::cos(task.max_tilt_deg * M_PI / 180.0) ||
                    base.z - terrain_.height(base.x, base.y) < task.min_height;
  finish_step(i, m, fell, !fell && e.steps >= e.time_limit);
}

VecEnv::Effort VecEnv::simulate(int i, mjModel* m, const float* action) {
  Env& e = envs_[i];
  mjData* d = e.data.get();
  const RobotIndex& r = scene_.robot();
  const RobotSpec& robot = spec_.robot;
  const TaskSpec& task = spec_.task;
  double target[kNumJoints];
  bool free_swing[kNumJoints];
  for (int j = 0; j < kNumJoints; ++j) {
    const double a = std::clamp(static_cast<double>(action[j]), -task.action_clip, task.action_clip);
    target[j] = e.failures.softlock_target(j, robot.default_pose[j] + robot.action_scale * a);
    free_swing[j] = e.failures.free_swinging(j);
  }
  float* tau_out = torques_.data() + static_cast<size_t>(i) * kNumJoints;
  Effort effort;
  for (int k = 0; k < task.decimation; ++k) {
    for (int j = 0; j < kNumJoints; ++j) {
      const double qj = d->qpos[r.qpos[j]], vj = d->qvel[r.dof[j]];
      double tau = e.params.motor_strength[j] * (robot.kp * (target[j] - qj) - robot.kd * vj);
      tau = free_swing[j] ? 0.0 : std::clamp(tau, -robot.torque_limits[j], robot.torque_limits[j]);
      r.set_torque(d, j, tau);
      tau_out[j] = static_cast<float>(tau);
    }
    if (!guarded(mj_step, m, d)) {
      effort.completed = false;
      break;
    }
    double power = 0;  // this physics step's, for the guard
    for (int j = 0; j < kNumJoints; ++j) {
      const double p = std::abs(tau_out[j] * d->qvel[r.dof[j]]);
      power += p;
      effort.power += p / task.decimation;
      effort.torque_sq += tau_out[j] * tau_out[j] / task.decimation;
    }
    if (task.power_limit_w > 0 && e.power_guard.over(power)) effort.power_stop = true;
  }
  return effort;
}

void VecEnv::clear_reward(int i) {
  reward_[i] = 0;
  step_velocity_[i] = 0;
  float* terms = reward_terms_.data() + static_cast<size_t>(i) * kNumRewardTerms;
  std::fill(terms, terms + kNumRewardTerms, 0.0f);
}

void VecEnv::finish_step(int i, mjModel* m, bool fell, bool timed_out) {
  Env& e = envs_[i];
  done_[i] = fell || timed_out;
  timeout_[i] = timed_out;
  if (done_[i]) {
    episode_return_[i] = static_cast<float>(e.episode_return);
    episode_length_[i] = e.steps;
    episode_velocity_[i] = e.steps > 0 ? static_cast<float>(e.episode_velocity / e.steps) : 0.0f;
    episode_failures_[i] = e.failures;
    reset_env(i, m);
  } else if (spec_.task.commands.enabled && !e.pinned_command && e.steps % resample_steps_ == 0) {
    draw_command(i, yaw_of(e.data->qpos + scene_.robot().root_qpos + 3));
  }
  write_observation(i, done_[i]);
}

void VecEnv::write_observation(int i, bool fill_history) {
  Env& e = envs_[i];
  const mjData* d = e.data.get();
  const RobotIndex& r = scene_.robot();
  const ObsSpec& os = spec_.obs;
  const BaseState base = base_state(d, r);
  if (e.command.hold_heading) e.command.command[2] = heading_yaw_rate(spec_.task.commands, e.command.heading, base.yaw);
  const double* command = spec_.task.commands.enabled ? e.command.command.data() : nullptr;
  double q[kNumJoints], qdot[kNumJoints];
  r.joint_positions(d, q);
  r.joint_velocities(d, qdot);
  float* o = obs_.data() + static_cast<size_t>(i) * obs_dim_;
  build_observation(os, spec_.robot.default_pose,
                    {q, qdot, base.gravity, e.contact, e.last_action.data(), command, base.ang_vel.data()}, &e.rng, o);

  const int h = spec_.task.history;
  float* ring = history_.data() + static_cast<size_t>(i) * 2 * h * obs_dim_;
  if (fill_history) {
    for (int s = 0; s < 2 * h; ++s) std::copy(o, o + obs_dim_, ring + static_cast<size_t>(s) * obs_dim_);
  } else {
    std::copy(o, o + obs_dim_, ring + static_cast<size_t>(history_head_) * obs_dim_);
    std::copy(o, o + obs_dim_, ring + static_cast<size_t>(history_head_ + h) * obs_dim_);
  }

  float* p = privileged_.data() + static_cast<size_t>(i) * privileged_dim_;
  e.params.write_privileged(p);
  p += DomainParams::kDim;
  for (int k = 0; k < 3; ++k) *p++ = static_cast<float>(base.lin_vel[k]);
  for (int k = 0; k < 3; ++k) *p++ = static_cast<float>(base.ang_vel[k]);
  terrain_.sample_heights(base.x, base.y, base.yaw, base.z, p);
  p += spec_.terrain.num_points();
  *p++ = static_cast<float>(e.failures.flag);
  if (command) std::copy(command, command + kCommandDim, p);
}

}  // namespace ftquad
