// `ftquad infer`: an exported policy's actions for a history given as JSON, so anyone can
// check an export against another runtime (Python's torch.jit.load, for one).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/io.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/wire/history.h"

namespace ftquad::cli {

void add_infer(CLI::App& app) {
  auto policy = std::make_shared<std::string>(), history = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("infer", "print an exported policy's actions for a history (oldest first)");
  cmd->add_option("--policy", *policy, "policy.ts from `ftquad export`")->required();
  cmd->add_option("--history", *history, "JSON file: {\"history\": [[42 numbers] x 50]}")->required();
  cmd->add_flag("--json", *json, "print JSON: {\"actions\": [12 numbers]}");
  cmd->callback([policy, history, json] {
    deploy::ExportedPolicy p(*policy);
    const std::vector<float> h =
        deploy::parse_history(read_file(*history), "'" + *history + "'", p.info().history, p.info().obs_dim());
    std::vector<float> action(kNumJoints);
    p.act(h.data(), action.data());
    if (*json) {
      std::cout << nlohmann::json({{"actions", action}}).dump() << "\n";
    } else {
      for (int j = 0; j < kNumJoints; ++j) std::cout << p.info().joints[j] << " " << action[j] << "\n";
    }
  });
}

}  // namespace ftquad::cli
