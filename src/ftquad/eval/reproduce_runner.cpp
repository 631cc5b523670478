#include "ftquad/eval/reproduce_runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "ftquad/eval/svg.h"

namespace ftquad::eval {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string hours(double s) {
  char buf[32];
  if (s < 60) return fmt(s, 2) + " s";
  std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(std::fmod(s, 3600) / 60));
  return buf;
}

bool done(const Stage& s, const fs::path& out) {
  if (s.outputs.empty()) return false;
  for (const auto& o : s.outputs)
    if (!fs::exists(out / o)) return false;
  return true;
}

}  // namespace

bool run_stages(const std::vector<Stage>& stages, const fs::path& out) {
  double cost_done = 0, seconds_done = 0, cost_left = 0;
  for (const auto& s : stages)
    if (!done(s, out)) cost_left += s.cost;
  for (size_t k = 0; k < stages.size(); ++k) {
    const Stage& s = stages[k];
    if (done(s, out)) continue;
    std::cout << "[reproduce " << k + 1 << "/" << stages.size() << "] " << s.what;
    if (seconds_done > 0)
      std::cout << " (ETA of the whole reproduction: " << hours(cost_left * seconds_done / cost_done) << ")";
    std::cout << std::endl;
    const auto start = Clock::now();
    if (!s.run()) return false;
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    cost_done += s.cost, seconds_done += seconds, cost_left -= s.cost;
    std::cout << "  done in " << hours(seconds) << std::endl;
  }
  std::cout << "report: " << (out / "report.html").string() << " and " << (out / "report.md").string() << "\n";
  return true;
}

}  // namespace ftquad::eval
