// `ftquad bench infer`: single-thread latency of one forward of an exported policy.
#include <algorithm>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/percentile.h"
#include "ftquad/deploy/policy_export.h"
#include "ftquad/deploy/realtime.h"

namespace ftquad::cli {

void add_bench_infer(CLI::App* bench) {
  auto policy = std::make_shared<std::string>();
  auto iterations = std::make_shared<int>(5000);
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = bench->add_subcommand("infer", "single-thread inference latency of policy.ts (p50, p99)");
  cmd->add_option("--policy", *policy, "policy.ts from `ftquad export`")->required();
  cmd->add_option("--iterations", *iterations, "timed forwards (after 200 warm-up ones)");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([policy, iterations, json] {
    if (*iterations < 1) throw InputError("--iterations must be at least 1");
    torch::set_num_threads(1);
    deploy::ExportedPolicy p(*policy);
    torch::manual_seed(0);
    const torch::Tensor history = torch::randn({p.info().history, p.info().obs_dim()});
    std::vector<float> action(kNumJoints);
    for (int k = 0; k < 200; ++k) p.act(history.data_ptr<float>(), action.data());
    std::vector<double> us(*iterations);
    for (auto& t : us) {
      const double start = deploy::monotonic_s();
      p.act(history.data_ptr<float>(), action.data());
      t = (deploy::monotonic_s() - start) * 1e6;
    }
    const double p50 = percentile(us, 50), p99 = percentile(us, 99);
    const double max = *std::max_element(us.begin(), us.end());
    const nlohmann::json j = {{"policy", *policy},       {"iterations", *iterations}, {"threads", 1},
                              {"inference_us_p50", p50}, {"inference_us_p99", p99},   {"inference_us_max", max}};
    if (*json) std::cout << j.dump(2) << "\n";
    else
      std::cout << "inference p50 " << p50 << " us, p99 " << p99 << " us, max " << max << " us (1 thread, "
                << *iterations << " forwards)\n";
  });
}

}  // namespace ftquad::cli
