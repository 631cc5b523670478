#include "ftquad/eval/latent_study.h"

#include <cmath>
#include <limits>
#include <tuple>

#include "ftquad/common/error.h"
#include "ftquad/eval/stats.h"

namespace ftquad::eval {

namespace {

using nlohmann::json;

constexpr double kNotDetected = std::numeric_limits<double>::infinity();

// What each episode shows of its latents.
struct LatentEpisode {
  std::vector<double> error_before, error_after;  // (z - z_hat)^2 summed per dimension
  int steps_before = 0, steps_after = 0;
  double latency = kNotDetected;  // s from the failure to the detection (below)
  bool false_alarm = false;       // the same detection in the second before the failure
  std::vector<float> trace;       // the coordinate s around the failure (NaN: not up)
};

class LatentWatcher : public SumsWatcher {
 public:
  // `dim`: the latents' D (the probe sets latents.dim at its first read, after the starts).
  LatentWatcher(const std::vector<EpisodeSetup>& setups, const rl::Latents& latents, int dim, double dt)
      : SumsWatcher(setups.size()), setups_(setups), latents_(latents), dim_(dim), dt_(dt), episodes_(setups.size()) {}

  int bins() const { return static_cast<int>(std::lround((kTraceBefore + kTraceAfter) / dt_)) + 1; }
  int first_bin() const { return static_cast<int>(std::lround(kTraceBefore / dt_)); }

  void start(const VecEnv& env, int i, size_t e) override {
    SumsWatcher::start(env, i, e);
    if (flags_.size() < static_cast<size_t>(env.num_envs())) flags_.resize(env.num_envs());
    flags_[i] = setups_[e].failures.front().joint + 1;
    LatentEpisode& ep = episodes_[e];
    ep.error_before.assign(dim_, 0);
    ep.error_after.assign(dim_, 0);
    ep.trace.assign(bins(), std::nanf(""));
  }

  // The latents were read at the start of the step that reached t.
  void step(const VecEnv& env, int i, size_t e, double t, bool fell, bool ends) override {
    const bool after = add(env, i, e, t, fell);
    (void)ends;
    LatentEpisode& ep = episodes_[e];
    const size_t d = dim_;
    std::vector<double>& error = after ? ep.error_after : ep.error_before;
    for (size_t k = 0; k < d; ++k) {
      const double gap = latents_.z[i * d + k] - latents_.z_hat[i * d + k];
      error[k] += gap * gap;
    }
    ++(after ? ep.steps_after : ep.steps_before);
    const double since = t - dt_ - sums_[e].failure_time, s = latents_.failure[i];
    const long bin = std::lround(since / dt_) + first_bin();
    if (bin >= 0 && bin < bins()) ep.trace[bin] = static_cast<float>(s);
    if (e == 0 && bin >= 0 && bin < bins()) example_.push_back({since, row(latents_.z, i), row(latents_.z_hat, i)});
  }

  const std::vector<int>& flags() const { return flags_; }

  // Each episode's detection from its trace: the first step from which s stays at
  // kDetectedAt or above for kDetectionHeld, from the failure on (its latency) and in the
  // second before it (a false alarm). One step's crossing is not one: s is noisy.
  const std::vector<LatentEpisode>& detected() {
    const int held = static_cast<int>(std::lround(kDetectionHeld / dt_));
    for (LatentEpisode& ep : episodes_) {
      auto first_run = [&](int from, int to) {  // the first bin in [from, to) that starts a held run
        for (int b = from, run = 0; b < bins(); ++b) {
          run = ep.trace[b] >= kDetectedAt ? run + 1 : 0;  // NaN (not up) breaks a run
          if (run == held && b - held + 1 < to) return b - held + 1;
          if (b - held + 1 >= to) break;
        }
        return -1;
      };
      const int at = first_run(first_bin(), bins());
      ep.latency = at < 0 ? kNotDetected : (at - first_bin()) * dt_;
      ep.false_alarm = first_run(0, first_bin()) >= 0;
    }
    return episodes_;
  }

  json example(const std::vector<std::string>& joints) const {
    json j = {{"joint", joints[setups_[0].failures.front().joint]}};
    for (const auto& [since, z, z_hat] : example_) {
      j["t"].push_back(since);
      j["z"].push_back(z);
      j["z_hat"].push_back(z_hat);
    }
    return j;
  }

 private:
  std::vector<float> row(const std::vector<float>& m, int i) const {
    return std::vector<float>(m.begin() + static_cast<long>(i) * dim_, m.begin() + static_cast<long>(i + 1) * dim_);
  }

  const std::vector<EpisodeSetup>& setups_;
  const rl::Latents& latents_;
  int dim_;
  double dt_;
  std::vector<LatentEpisode> episodes_;
  std::vector<int> flags_;
  std::vector<std::tuple<double, std::vector<float>, std::vector<float>>> example_;
};

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Quartiles of the latencies, undetected robots beyond every finite one.
json latency_quartiles(std::vector<double> latencies) {
  if (latencies.empty()) return nullptr;
  return {{"q25", finite_or_null(percentile(latencies, 25))},
          {"median", finite_or_null(percentile(latencies, 50))},
          {"q75", finite_or_null(percentile(latencies, 75))}};
}

json detection(const std::vector<const LatentEpisode*>& episodes) {
  std::vector<double> latencies;
  int detected = 0, false_alarms = 0;
  for (const LatentEpisode* ep : episodes) {
    latencies.push_back(ep->latency);
    detected += std::isfinite(ep->latency);
    false_alarms += ep->false_alarm;
  }
  const double n = std::max<size_t>(episodes.size(), 1);
  return {{"robots", episodes.size()},
          {"detected", detected / n},
          {"false_alarms", false_alarms / n},
          {"latency_s", latency_quartiles(latencies)}};
}

json summary(const std::vector<const LatentEpisode*>& episodes, int dim, int bins) {
  json row = detection(episodes);
  for (const bool after : {false, true}) {
    std::vector<double> sum(dim, 0);
    int steps = 0;
    for (const LatentEpisode* ep : episodes) {
      for (int k = 0; k < dim; ++k) sum[k] += (after ? ep->error_after : ep->error_before)[k];
      steps += after ? ep->steps_after : ep->steps_before;
    }
    json& out = row[after ? "z_error_after" : "z_error_before"];
    for (int k = 0; k < dim; ++k) out.push_back(steps ? json(sum[k] / steps) : json(nullptr));
  }
  json& trace = row["failure_coordinate"];
  for (int b = 0; b < bins; ++b) {
    std::vector<double> v;
    for (const LatentEpisode* ep : episodes)
      if (!std::isnan(ep->trace[b])) v.push_back(ep->trace[b]);
    trace["robots"].push_back(v.size());
    for (const auto& [name, p] : {std::pair{"q25", 25.0}, std::pair{"median", 50.0}, std::pair{"q75", 75.0}})
      trace[name].push_back(v.empty() ? json(nullptr) : json(percentile(v, p)));
  }
  return row;
}

}  // namespace

json latent_study(const EvaluatedAgent& agent, const EnvSpec& spec, const std::vector<EpisodeSetup>& setups,
                  const std::vector<std::string>& terrains, int instances, int threads, unsigned long seed,
                  EpisodeRunStats* stats, const StepObserver& observe) {
  if (!agent.latents)
    throw InputError(
        "the latent protocol reads a student's z_hat against its teacher's z: give a [JT] or [SS] training "
        "checkpoint (it holds mu and phi), not a policy.pt or a teacher");
  rl::Latents latents;
  const double dt = spec.task.control_dt();
  const int dim = static_cast<int>(agent.config.integer("networks.latent"));
  LatentWatcher watcher(setups, latents, dim, dt);
  const Actor act = [&](const VecEnv& env, float* actions) { agent.latents(env, watcher.flags(), latents, actions); };
  run_episodes(act, spec, setups, threads, seed, watcher, stats, observe);

  const auto& episodes = watcher.detected();
  json j;
  for (int b = 0; b < watcher.bins(); ++b) j["trace_t"].push_back((b - watcher.first_bin()) * dt);
  for (size_t c = 0; c <= terrains.size(); ++c) {
    const bool whole = c == terrains.size();
    std::vector<const LatentEpisode*> of;
    for (size_t e = whole ? 0 : c * instances; e < (whole ? episodes.size() : (c + 1) * instances); ++e)
      of.push_back(&episodes[e]);
    j["terrains"][whole ? "all" : terrains[c]] = summary(of, dim, watcher.bins());
  }
  for (int joint = 0; joint < kNumJoints; ++joint) {
    std::vector<const LatentEpisode*> of;
    for (size_t e = 0; e < episodes.size(); ++e)
      if (setups[e].failures.front().joint == joint) of.push_back(&episodes[e]);
    j["joints"][spec.robot.joints[joint]] = detection(of);
  }
  // Each robot's latency (null: not detected) and failed joint, in the order of terrain_types
  // x instances, for pooling seeds.
  for (size_t e = 0; e < episodes.size(); ++e) {
    j["per_robot"]["latency_s"].push_back(finite_or_null(episodes[e].latency));
    j["per_robot"]["joint"].push_back(spec.robot.joints[setups[e].failures.front().joint]);
  }
  j["detected_at"] = kDetectedAt;
  j["detection_held_s"] = kDetectionHeld;
  j["example"] = watcher.example(spec.robot.joints);
  return j;
}

}  // namespace ftquad::eval
