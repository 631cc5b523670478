#include "ftquad/deploy/control/controller.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"
#include "ftquad/common/percentile.h"
#include "ftquad/deploy/robots/realtime.h"
#include "ftquad/env/observation.h"

namespace ftquad::deploy {

void require_command_match(const DeployInfo& info, bool command_source) {
  if (info.commands.enabled && !command_source)
    throw InputError(
        "this policy takes a velocity command (o_t[" + std::to_string(kObsDim) + ":" +
        std::to_string(kObsDim + kCommandDim) +
        "]) and the controller has no command source: give one (--keyboard, --gamepad INDEX, --command-udp PORT or, "
        "with unitree-a1://, --remote)");
  if (!info.commands.enabled && command_source)
    throw InputError("this policy takes no velocity command: drop the command source");
}

const char* phase_name(Phase p) {
  return p == Phase::kStartup ? "startup" : p == Phase::kPolicy ? "policy" : "damping";
}

Controller::Controller(const DeployInfo& info, PolicyFn policy, RobotInterface& robot, const DeployOptions& options)
    : info_(info),
      policy_(std::move(policy)),
      robot_(robot),
      options_(options),
      safety_(options.limits, info),
      history_(info.history, info.obs_dim()),
      obs_(info.obs_dim(), 0.0f) {
  require_command_match(info, options.command != nullptr);
  if (!(options.seconds > 0)) throw InputError("--seconds must be positive");
  if (!(options.startup_s >= 0)) throw InputError("--startup must not be negative");
  if (options.softlocks.size() > static_cast<size_t>(FailureState::kMax)) throw InputError("at most 12 softlocks");
  for (const auto& e : options.softlocks) {
    if (e.kind != FailureKind::kSoftLock) throw InputError("the controller takes softlocks only");
    softlocks_.events[softlocks_.count++] = e;
  }
}

void Controller::observe() {
  const RobotState& s = *state_;
  build_observation(info_.obs, info_.default_pose,
                    {s.q.data(), s.qdot.data(), body_gravity(s.quat.data()), s.contacts, last_action_.data(),
                     info_.commands.enabled ? command_.data() : nullptr, s.gyro.data()},
                    nullptr, obs_.data());
}

// The source is read every tick (a UDP source drains its socket); stale: a zero command.
void Controller::take_command(double t, const std::optional<RobotState>& fresh) {
  if (!options_.command) return;
  const std::optional<Command> c = options_.command->poll(t, fresh ? &*fresh : nullptr);
  command_live_ = c.has_value();
  command_ = c ? clamp_command(info_.commands, *c) : Command{0, 0, 0};
}

// While the policy drives, the supervisor reports the source going stale and coming back.
void Controller::supervise_command(double t) {
  if (!options_.command || phase_ != Phase::kPolicy) return;
  if (auto e = safety_.check_command(command_live_, options_.command->name())) {
    command_events_.push_back(*e);
    command_event_times_.push_back(t);
  }
}

MotorCommand Controller::startup_command(double t) const {
  const double alpha = options_.startup_s > 0 ? std::min(1.0, (t + info_.control_dt) / options_.startup_s) : 1.0;
  MotorCommand c;
  for (int j = 0; j < kNumJoints; ++j) {
    c.q[j] = startup_pose_[j] + alpha * (info_.default_pose[j] - startup_pose_[j]);
    c.kp[j] = info_.kp[j];
    c.kd[j] = info_.kd[j];
  }
  return c;
}

MotorCommand Controller::policy_command(double t) {
  const double start = monotonic_s();
  policy_(history_.data(), action_.data());
  inference_us_ = (monotonic_s() - start) * 1e6;
  MotorCommand c;
  for (int j = 0; j < kNumJoints; ++j) {
    const double a = std::clamp(static_cast<double>(action_[j]), -info_.action_clip, info_.action_clip);
    c.q[j] = info_.default_pose[j] + info_.action_scale * a;
    c.kp[j] = info_.kp[j];
    c.kd[j] = info_.kd[j];
  }
  softlocks_.update(t, state_->q.data());  // a softlock's theta_bar: the joint's angle at its time
  for (int j = 0; j < kNumJoints; ++j) {
    // Beyond the widened range a target adds nothing (the torque limit saturates first) and robots refuse it.
    c.q[j] = std::clamp(softlocks_.softlock_target(j, c.q[j]), info_.joint_lower[j] - kTargetMargin,
                        info_.joint_upper[j] + kTargetMargin);
  }
  last_action_ = action_;
  return c;
}

MotorCommand Controller::tick(const std::optional<RobotState>& fresh, bool missed_deadline) {
  const double t = ticks_ * info_.control_dt;
  ++ticks_;
  if (fresh) state_ = fresh;
  take_command(t, fresh);
  inference_us_ = 0;
  MotorCommand command = MotorCommand::damping();
  bool acted = false;
  const auto held = [this](uint16_t chord) { return state_ && state_->remote && state_->remote->held(chord); };
  operator_stop_ = operator_stop_ || held(kStopChord);
  if (state_ && phase_ != Phase::kDamping && !operator_stop_) {
    if (phase_ == Phase::kStartup && t >= options_.startup_s && (!options_.start_on_remote || held(kStartChord))) {
      phase_ = Phase::kPolicy;
      last_action_.fill(0);
      observe();
      history_.reset(obs_.data());
      start_position_ = state_->position;
      start_yaw_ = yaw_of(state_->quat.data());
      start_time_ = t;
    } else {
      if (!have_startup_pose_) startup_pose_ = state_->q;
      have_startup_pose_ = true;
      observe();
      if (phase_ == Phase::kPolicy) history_.push(obs_.data());
    }
    acted = phase_ == Phase::kPolicy;
    command = acted ? policy_command(t) : startup_command(t);
  }
  const auto fault = robot_.fault();
  const auto event = safety_.check({fresh.has_value(), state_ ? &*state_ : nullptr, state_ ? obs_.data() : nullptr,
                                    acted ? action_.data() : nullptr, missed_deadline, fault ? &*fault : nullptr});
  if (event) {
    events_.push_back(*event);
    event_times_.push_back(t);
  }
  if (safety_.tripped() || operator_stop_) {
    phase_ = Phase::kDamping;
    command = MotorCommand::damping();
  }
  supervise_command(t);
  return command;
}

nlohmann::json Controller::run() {
  const double dt = info_.control_dt;
  const long total = std::lround(options_.seconds / dt);
  // The loop only fills preallocated records; the JSON is built after the last tick, so that
  // no tick allocates.
  struct TickRecord {
    Phase phase;
    double late_us, cycle_us, inference_us;
    bool missed, has_position;
    std::array<double, 3> position;
    Command command;
  };
  std::vector<TickRecord> records;
  std::vector<double> inference;
  records.reserve(static_cast<size_t>(std::max(total, 0L)));
  inference.reserve(records.capacity());
  long misses = 0;
  bool missed = false;
  const double start = monotonic_s();
  long k = 0;
  for (; k < total && !(options_.stop && *options_.stop) && !operator_stop_; ++k) {
    const double deadline = start + k * dt;
    if (options_.realtime) sleep_until(deadline);
    const double woke = monotonic_s();
    const MotorCommand command = tick(robot_.poll(), missed);
    robot_.send(command);
    const double done = monotonic_s();
    missed = options_.realtime && done > deadline + dt;
    misses += missed;
    if (inference_us_ > 0) inference.push_back(inference_us_);
    records.push_back({phase_, options_.realtime ? (woke - deadline) * 1e6 : 0.0, (done - woke) * 1e6, inference_us_,
                       missed, state_.has_value() && robot_.odometry(),
                       state_ ? state_->position : std::array<double, 3>{}, command_});
  }
  for (int n = 0; n < 3; ++n) robot_.send(MotorCommand::damping());  // never leave the robot on the last target

  nlohmann::json ticks = nlohmann::json::array();
  for (size_t i = 0; i < records.size(); ++i) {
    const TickRecord& r = records[i];
    ticks.push_back({{"t", static_cast<long>(i) * dt},
                     {"phase", phase_name(r.phase)},
                     {"late_us", r.late_us},
                     {"cycle_us", r.cycle_us},
                     {"inference_us", r.inference_us},
                     {"missed", r.missed},
                     {"position", r.has_position ? nlohmann::json(r.position) : nlohmann::json()}});
    if (options_.command) ticks.back()["command"] = r.command;
  }

  auto event_list = [](const std::vector<SafetyEvent>& list, const std::vector<double>& times) {
    nlohmann::json out = nlohmann::json::array();
    for (size_t e = 0; e < list.size(); ++e)
      out.push_back({{"t", times[e]}, {"reason", list[e].reason}, {"detail", list[e].detail}});
    return out;
  };
  const nlohmann::json events = event_list(events_, event_times_);
  nlohmann::json locks = nlohmann::json::array();
  const FailureState& ls = softlocks_;
  for (int e = 0; e < ls.count; ++e)
    locks.push_back({{"joint", info_.joints[ls.events[e].joint]},
                     {"time", ls.events[e].time},
                     {"tolerance", std::abs(ls.events[e].tolerance)},
                     {"fired", static_cast<bool>(ls.active[e])},
                     {"center", ls.active[e] ? nlohmann::json(ls.center[e]) : nlohmann::json()}});
  // Unknown (null) where the robot's state carries no position.
  nlohmann::json distance = robot_.odometry() ? nlohmann::json(0.0) : nlohmann::json(), velocity = distance;
  const double policy_time = start_time_ >= 0 ? k * dt - start_time_ : 0;
  if (state_ && robot_.odometry() && start_time_ >= 0 && policy_time > 0) {
    const double d = (state_->position[0] - start_position_[0]) * std::cos(start_yaw_) +
                     (state_->position[1] - start_position_[1]) * std::sin(start_yaw_);
    distance = d;
    velocity = d / policy_time;
  }
  const char* stopped_by = operator_stop_ ? "remote" : options_.stop && *options_.stop ? "signal" : nullptr;
  nlohmann::json summary = {{"survived", events_.empty()},
                            {"stopped_by", stopped_by ? nlohmann::json(stopped_by) : nlohmann::json()},
                            {"safety_reason", events_.empty() ? nlohmann::json() : nlohmann::json(events_[0].reason)},
                            {"seconds", k * dt},
                            {"policy_seconds", std::max(0.0, policy_time)},
                            {"distance_m", distance},
                            {"mean_forward_velocity", velocity},
                            {"deadline_misses", misses},
                            {"inference_us_p50", percentile(inference, 50)},
                            {"inference_us_p99", percentile(inference, 99)},
                            {"rejected_packets", robot_.rejected_packets()},
                            {"robot_rejected_commands", state_ ? state_->rejected_commands : 0}};
  nlohmann::json log = {{"control_dt", dt},
                        {"startup_s", options_.startup_s},
                        {"softlocks", locks},
                        {"events", events},
                        {"ticks", ticks}};
  if (options_.command) {
    const long stale = std::count_if(command_events_.begin(), command_events_.end(),
                                     [](const SafetyEvent& e) { return e.reason == "stale_command"; });
    summary["command_source"] = options_.command->name();
    summary["stale_commands"] = stale;
    log["command_events"] = event_list(command_events_, command_event_times_);
    log["command_source"] = options_.command->log();
    log["command_source"]["name"] = options_.command->name();
  }
  log["summary"] = summary;
  return log;
}

}  // namespace ftquad::deploy
