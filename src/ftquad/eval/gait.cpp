#include "ftquad/eval/gait.h"

#include <algorithm>
#include <sstream>

#include "ftquad/eval/episode_record.h"
#include "ftquad/eval/svg.h"

namespace ftquad::eval {

namespace {

// Drawing order FL, FR, RL, RR (the paper's) when the feet carry those prefixes.
std::vector<int> drawing_order(const std::vector<std::string>& feet) {
  std::vector<int> order;
  for (const char* prefix : {"FL", "FR", "RL", "RR"})
    for (size_t f = 0; f < feet.size(); ++f)
      if (feet[f].rfind(prefix, 0) == 0) order.push_back(static_cast<int>(f));
  if (order.size() != feet.size()) {
    order.clear();
    for (size_t f = 0; f < feet.size(); ++f) order.push_back(static_cast<int>(f));
  }
  return order;
}

}  // namespace

GaitTrace record_gait(const EvaluatedAgent& agent, Config env_cfg, const FailureEvent& failure, double seconds,
                      unsigned long seed, const std::string& terrain) {
  env_cfg.set("terrain.types", YAML::Node(std::vector<std::string>{terrain}));
  env_cfg.set("failure.enabled", YAML::Node(false));
  const EnvSpec spec = EnvSpec::from_config(env_cfg);
  const std::vector<int> order = drawing_order(spec.robot.feet);
  GaitTrace trace;
  trace.dt = spec.task.control_dt();
  for (int f : order) trace.feet.push_back(spec.robot.feet[f].substr(0, spec.robot.feet[f].find('_')));
  trace.failure_time = failure.time;
  trace.failure =
      spec.robot.joints[failure.joint] + " " + failure_kind_name(failure.kind) +
      (failure.kind == FailureKind::kFreeSwing ? "" : " (tol " + fmt(std::abs(failure.tolerance)) + " rad)");
  EpisodeSetup setup;
  setup.level = 0;
  setup.column = 0;
  setup.failures = {failure};
  setup.end_time = seconds;
  const auto records = record_episodes(agent.act, spec, {setup}, 1, seed, nullptr, [&](const VecEnv& env, double) {
    std::array<bool, 4> c{};
    for (size_t k = 0; k < order.size() && k < 4; ++k) c[k] = env.contacts(0)[order[k]];
    trace.contacts.push_back(c);
  });
  trace.fall_time = records[0].fall_time;
  if (trace.fall_time >= 0)  // after the fall the env has reset
    trace.contacts.resize(static_cast<size_t>(std::lround(trace.fall_time / trace.dt)) - 1);
  return trace;
}

std::string gait_svg(const GaitTrace& t, const std::string& title) {
  const int left = 40, right = 20, top = 30, row = 26, width = 760;
  const double seconds = std::max(1.0, t.contacts.size() * t.dt);
  const int height = top + row * static_cast<int>(t.feet.size()) + 40;
  auto x = [&](double s) { return left + s / seconds * (width - left - right); };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
      << "<text x=\"" << width / 2 << "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\">" << xml_escape(title)
      << "</text>\n";
  for (size_t f = 0; f < t.feet.size(); ++f) {
    const int y = top + row * static_cast<int>(f);
    svg << "<text x=\"" << left - 6 << "\" y=\"" << y + row / 2 + 4 << "\" text-anchor=\"end\">"
        << xml_escape(t.feet[f]) << "</text>\n";
    // One bar per run of contact steps.
    for (size_t k = 0; k < t.contacts.size();) {
      if (!t.contacts[k][f]) {
        ++k;
        continue;
      }
      size_t end = k;
      while (end < t.contacts.size() && t.contacts[end][f]) ++end;
      svg << "<rect x=\"" << fmt(x(k * t.dt), 5) << "\" y=\"" << y + 4 << "\" width=\""
          << fmt(x(end * t.dt) - x(k * t.dt), 5) << "\" height=\"" << row - 8 << "\" fill=\"#222\"/>\n";
      k = end;
    }
  }
  const int bottom = top + row * static_cast<int>(t.feet.size());
  for (int s = 0; s <= static_cast<int>(seconds); ++s)
    svg << "<text x=\"" << fmt(x(s), 5) << "\" y=\"" << bottom + 14 << "\" text-anchor=\"middle\">" << s << "</text>\n";
  svg << "<text x=\"" << width / 2 << "\" y=\"" << bottom + 30
      << "\" text-anchor=\"middle\">time (s); black: foot in contact"
      << (t.fall_time >= 0 ? "; the robot fell at " + fmt(t.fall_time) + " s" : "") << "</text>\n";
  svg << "<line x1=\"" << fmt(x(t.failure_time), 5) << "\" x2=\"" << fmt(x(t.failure_time), 5) << "\" y1=\"" << top - 4
      << "\" y2=\"" << bottom << "\" stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"5,3\"/>\n"
      << "<text x=\"" << fmt(x(t.failure_time) + 4, 5) << "\" y=\"" << top - 6 << "\" fill=\"#d62728\">"
      << xml_escape(t.failure) << " at " << fmt(t.failure_time) << " s</text>\n";
  return svg.str() + "</svg>\n";
}

}  // namespace ftquad::eval
