#include "ftquad/cli/op_profile.h"

#include <torch/csrc/autograd/profiler_legacy.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace ftquad::cli {

nlohmann::json profile_ops(const std::function<void()>& work, int top) {
  namespace prof = torch::autograd::profiler;
  prof::thread_event_lists events;
  {
    prof::TLSLegacyProfilerGuard guard(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU),
                                       [&events](const prof::thread_event_lists& e) { events = e; });
    work();
  }
  struct Sum {
    double self_us = 0;
    int64_t calls = 0;
  };
  std::map<std::string, Sum> sums;
  double total_us = 0;
  for (const auto& thread : events) {
    struct Open {
      const prof::LegacyEvent* push;
      double children_us;
    };
    std::vector<Open> stack;
    for (const auto& e : thread) {
      if (e.kind() == prof::EventKind::PushRange) {
        stack.push_back({&e, 0});
      } else if (e.kind() == prof::EventKind::PopRange && !stack.empty()) {
        const Open open = stack.back();
        stack.pop_back();
        const double us = open.push->cpuElapsedUs(e);
        Sum& s = sums[open.push->name()];
        s.self_us += us - open.children_us;
        s.calls += 1;
        if (stack.empty()) total_us += us;
        else stack.back().children_us += us;
      }
    }
  }
  std::vector<std::pair<std::string, Sum>> rows(sums.begin(), sums.end());
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second.self_us > b.second.self_us; });
  nlohmann::json out = nlohmann::json::array();
  double listed_us = 0;
  for (size_t k = 0; k < rows.size() && k < static_cast<size_t>(top); ++k) {
    const auto& [name, s] = rows[k];
    listed_us += s.self_us;
    out.push_back({{"op", name},
                   {"self_s", s.self_us / 1e6},
                   {"calls", s.calls},
                   {"share", s.self_us / std::max(total_us, 1.0)}});
  }
  out.push_back({{"op", "other"},
                 {"self_s", (total_us - listed_us) / 1e6},
                 {"share", (total_us - listed_us) / std::max(total_us, 1.0)}});
  return {{"ops", out}, {"op_total_s", total_us / 1e6}};
}

}  // namespace ftquad::cli
