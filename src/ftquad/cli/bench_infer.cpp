// `ftquad bench infer`: single-thread latency of one forward of an exported policy, by the
// controller's runtime (the graph in plain C++) against the module's TorchScript forward.
#include <algorithm>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/percentile.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/robots/realtime.h"

namespace ftquad::cli {

void add_bench_infer(CLI::App* bench) {
  auto policy = std::make_shared<std::string>();
  auto iterations = std::make_shared<int>(5000);
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = bench->add_subcommand(
      "infer", "single-thread inference latency of policy.ts (p50, p99): the controller's runtime and TorchScript's");
  cmd->add_option("--policy", *policy, "policy.ts from `ftquad export`")->required();
  cmd->add_option("--iterations", *iterations, "timed forwards of each runtime (after 200 warm-up ones)");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([policy, iterations, json] {
    if (*iterations < 1) throw InputError("--iterations must be at least 1");
    torch::set_num_threads(1);
    deploy::ExportedPolicy p(*policy);
    torch::manual_seed(0);
    const torch::Tensor history = torch::randn({1, p.info().history, p.info().obs_dim()});
    std::vector<float> action(kNumJoints);
    // The controller's act (the graph in plain C++) and the module's TorchScript forward,
    // alternated so that both meet the same load.
    auto graph = [&] { p.act(history.data_ptr<float>(), action.data()); };
    auto torchscript = [&] {
      torch::InferenceMode guard;
      p.forward(history);
    };
    for (int k = 0; k < 200; ++k) graph(), torchscript();
    std::vector<double> graph_us(*iterations), torchscript_us(*iterations);
    auto time = [](const auto& f) {
      const double start = deploy::monotonic_s();
      f();
      return (deploy::monotonic_s() - start) * 1e6;
    };
    for (int k = 0; k < *iterations; ++k) graph_us[k] = time(graph), torchscript_us[k] = time(torchscript);
    const double p50 = percentile(graph_us, 50), p99 = percentile(graph_us, 99);
    const double max = *std::max_element(graph_us.begin(), graph_us.end());
    const double ts50 = percentile(torchscript_us, 50), ts99 = percentile(torchscript_us, 99);
    const nlohmann::json j = {
        {"policy", *policy},          {"iterations", *iterations},  {"threads", 1},
        {"inference_us_p50", p50},    {"inference_us_p99", p99},    {"inference_us_max", max},
        {"torchscript_us_p50", ts50}, {"torchscript_us_p99", ts99}, {"torchscript_over_graph_p50", ts50 / p50}};
    if (*json) std::cout << j.dump(2) << "\n";
    else
      std::cout << "inference p50 " << p50 << " us, p99 " << p99 << " us, max " << max << " us; TorchScript p50 "
                << ts50 << " us, p99 " << ts99 << " us (1 thread, " << *iterations << " forwards each)\n";
  });
}

}  // namespace ftquad::cli
