#include "ftquad/env/failure.h"

#include <algorithm>
#include <cmath>

#include "ftquad/common/error.h"

namespace ftquad {

const char* failure_kind_name(FailureKind kind) {
  switch (kind) {
    case FailureKind::kLock:
      return "lock";
    case FailureKind::kFreeSwing:
      return "free_swing";
    case FailureKind::kSoftLock:
      return "softlock";
  }
  return "";
}

FailureKind parse_failure_kind(const std::string& name) {
  if (name == "lock") return FailureKind::kLock;
  if (name == "free_swing") return FailureKind::kFreeSwing;
  if (name == "softlock") return FailureKind::kSoftLock;
  throw InputError("unknown failure kind '" + name + "' (kinds: lock, free_swing, softlock)");
}

Placement parse_placement(const std::string& name) {
  if (name == "any") return Placement::kAny;
  if (name == "same_leg") return Placement::kSameLeg;
  if (name == "across_legs") return Placement::kAcrossLegs;
  throw InputError("unknown placement '" + name + "' (any, same_leg, across_legs)");
}

int max_failure_count(Placement placement) {
  return placement == Placement::kSameLeg ? 3 : placement == Placement::kAcrossLegs ? kNumFeet : kNumJoints;
}

FailureEvent parse_failure_event(const std::string& flag, const std::string& text, FailureKind kind,
                                 const RobotSpec& robot) {
  const auto at = text.find('@');
  if (at == std::string::npos || at == 0) throw InputError(flag + " expects JOINT@TIME, got '" + text + "'");
  FailureEvent e;
  e.kind = kind;
  e.joint = joint_index(robot, text.substr(0, at));
  const std::string rest = text.substr(at + 1);
  const auto colon = rest.find(':');
  if (colon != std::string::npos && kind == FailureKind::kFreeSwing)
    throw InputError(flag + " takes no tolerance, got '" + text + "'");
  try {
    size_t used = 0;
    const std::string time = rest.substr(0, colon);
    e.time = std::stod(time, &used);
    if (used != time.size()) throw std::invalid_argument(time);
    if (colon != std::string::npos) {
      const std::string tol = rest.substr(colon + 1);
      e.tolerance = std::stod(tol, &used);
      if (used != tol.size()) throw std::invalid_argument(tol);
    }
  } catch (const std::logic_error&) {
    throw InputError(flag + ": cannot read the numbers in '" + text + "'");
  }
  // A lock at an infinite time would never come: refused with the negative and NaN ones.
  if (!std::isfinite(e.time) || e.time < 0 || !std::isfinite(e.tolerance))
    throw InputError(flag + ": bad time or tolerance in '" + text + "'");
  return e;
}

FailureSpec FailureSpec::from_config(const Config& cfg, const RobotSpec& robot) {
  FailureSpec s;
  std::pair<double, double> time;
  std::string placement;
  cfg.read("failure", {{"enabled", s.enabled},
                       {"time", time},
                       {"theta_max", s.theta_max},
                       {"count", s.count},
                       {"placement", placement},
                       {"free_swing_probability", s.free_swing_probability},
                       {"softlock_probability", s.softlock_probability}});
  std::tie(s.time_min, s.time_max) = time;
  try {
    s.placement = parse_placement(placement);
  } catch (const InputError& e) {
    throw InputError(std::string("config key 'failure.placement': ") + e.what());
  }
  const int max_count = max_failure_count(s.placement);
  if (s.count < 1 || s.count > max_count)
    throw InputError("config key 'failure.count': " + std::to_string(s.count) + " is outside 1.." +
                     std::to_string(max_count) + " for placement '" + placement + "'");
  for (const double p : {s.free_swing_probability, s.softlock_probability})
    if (!(p >= 0 && p <= 1))
      throw InputError("config keys 'failure.free_swing_probability' and '.softlock_probability' must lie in [0, 1]");
  const auto solref = cfg.nums("failure.lock_solref", 2);
  const auto solimp = cfg.nums("failure.lock_solimp", 5);
  std::copy(solref.begin(), solref.end(), s.lock_solref.begin());
  std::copy(solimp.begin(), solimp.end(), s.lock_solimp.begin());
  if (s.time_min < 0 || s.theta_max < 0)
    throw InputError("config keys 'failure.time' and 'failure.theta_max' must not be negative");

  const YAML::Node schedule = cfg.node("failure.schedule");
  if (!schedule.IsSequence()) throw InputError("config key 'failure.schedule' must be a list");
  for (const auto& entry : schedule) {
    if (!entry.IsMap()) throw InputError("config key 'failure.schedule': each entry must be a mapping");
    FailureEvent e;
    for (const auto& kv : entry) {
      if (!kv.first.IsScalar()) throw InputError("config key 'failure.schedule': an entry's key must be a name");
      const std::string key = kv.first.Scalar();
      try {
        if (key == "joint") e.joint = joint_index(robot, kv.second.as<std::string>());
        else if (key == "time") e.time = kv.second.as<double>();
        else if (key == "tolerance") e.tolerance = kv.second.as<double>();
        else if (key == "kind") e.kind = parse_failure_kind(kv.second.as<std::string>());
        else
          throw InputError("config key 'failure.schedule': unknown entry key '" + key +
                           "' (joint, time, tolerance, kind)");
      } catch (const YAML::Exception&) {
        throw InputError("config key 'failure.schedule': bad value for '" + key + "'");
      }
    }
    if (!entry["joint"] || !entry["time"])
      throw InputError("config key 'failure.schedule': each entry needs 'joint' and 'time'");
    s.schedule.push_back(e);
  }
  if (s.schedule.size() > static_cast<size_t>(FailureState::kMax))
    throw InputError("config key 'failure.schedule': at most 12 failures");
  return s;
}

void FailureState::update(double t, const double* q) {
  for (int k = 0; k < count; ++k) {
    if (active[k] || t < events[k].time) continue;
    active[k] = true;
    center[k] = q[events[k].joint];
    if (flag == 0) flag = events[k].joint + 1;
  }
}

double FailureState::first_time() const {
  double t = -1;
  for (int k = 0; k < count; ++k)
    if (t < 0 || events[k].time < t) t = events[k].time;
  return t;
}

bool FailureState::free_swinging(int joint) const {
  for (int k = 0; k < count; ++k)
    if (active[k] && events[k].joint == joint && events[k].kind == FailureKind::kFreeSwing) return true;
  return false;
}

double FailureState::softlock_target(int joint, double target) const {
  for (int k = 0; k < count; ++k) {
    if (!active[k] || events[k].joint != joint || events[k].kind != FailureKind::kSoftLock) continue;
    const double half = std::abs(events[k].tolerance);
    target = std::clamp(target, center[k] - half, center[k] + half);
  }
  return target;
}

std::vector<int> draw_failure_joints(Placement placement, int count, Rng& rng) {
  constexpr int kJointsPerLeg = kNumJoints / kNumFeet;
  if (count < 1 || count > max_failure_count(placement))
    throw InputError(std::to_string(count) + " failing joints is more than the placement allows (" +
                     std::to_string(max_failure_count(placement)) + ")");
  std::vector<int> pool;
  if (placement == Placement::kSameLeg) {
    const int leg = rng.integer(0, kNumFeet - 1);
    for (int j = 0; j < kJointsPerLeg; ++j) pool.push_back(leg * kJointsPerLeg + j);
  } else if (placement == Placement::kAcrossLegs) {
    for (int leg = 0; leg < kNumFeet; ++leg) pool.push_back(leg * kJointsPerLeg + rng.integer(0, kJointsPerLeg - 1));
  } else {
    for (int j = 0; j < kNumJoints; ++j) pool.push_back(j);
  }
  // Partial Fisher-Yates: the first `count` entries become a uniform sample without replacement.
  for (int k = 0; k < count; ++k) std::swap(pool[k], pool[rng.integer(k, static_cast<int>(pool.size()) - 1)]);
  pool.resize(count);
  return pool;
}

void sample_failures(const FailureSpec& spec, Rng& rng, FailureState& state) {
  state.clear();
  if (!spec.schedule.empty()) {
    for (const auto& e : spec.schedule) state.events[state.count++] = e;
    return;
  }
  if (!spec.enabled) return;
  const double time = rng.uniform(spec.time_min, spec.time_max);
  for (int joint : draw_failure_joints(spec.placement, spec.count, rng)) {
    FailureEvent& e = state.events[state.count++];
    e.joint = joint;
    e.time = time;
    e.tolerance = spec.theta_max * rng.normal();
    e.kind = rng.uniform() < spec.free_swing_probability ? FailureKind::kFreeSwing : FailureKind::kLock;
    // Drawn only when softlocks are asked for, so the paper's setting keeps its random stream.
    if (e.kind == FailureKind::kLock && spec.softlock_probability > 0 && rng.uniform() < spec.softlock_probability)
      e.kind = FailureKind::kSoftLock;
  }
}

}  // namespace ftquad
