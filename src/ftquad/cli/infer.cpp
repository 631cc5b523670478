// `ftquad infer`: an exported policy's actions for a history given as JSON, so anyone can
// check an export against another runtime (Python's torch.jit.load, for one).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/policy_export.h"

namespace ftquad::cli {
namespace {

std::vector<float> read_history(const std::string& path, int length) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("history file '" + path + "' does not exist");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(std::ifstream(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError("'" + path + "' is not valid JSON: " + e.what());
  }
  const std::string shape = "{\"history\": [[" + std::to_string(kObsDim) + " numbers] x " + std::to_string(length) + "]}";
  if (!j.is_object() || !j.contains("history") || !j["history"].is_array() || j["history"].size() != static_cast<size_t>(length))
    throw InputError("'" + path + "' must hold " + shape);
  std::vector<float> out;
  for (const auto& step : j["history"]) {
    if (!step.is_array() || step.size() != static_cast<size_t>(kObsDim)) throw InputError("'" + path + "' must hold " + shape);
    for (const auto& v : step) {
      if (!v.is_number()) throw InputError("'" + path + "': every history value must be a number");
      out.push_back(v.get<float>());
    }
  }
  return out;
}

}  // namespace

void add_infer(CLI::App& app) {
  auto policy = std::make_shared<std::string>(), history = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("infer", "print an exported policy's actions for a history (oldest first)");
  cmd->add_option("--policy", *policy, "policy.ts from `ftquad export`")->required();
  cmd->add_option("--history", *history, "JSON file: {\"history\": [[42 numbers] x 50]}")->required();
  cmd->add_flag("--json", *json, "print JSON: {\"actions\": [12 numbers]}");
  cmd->callback([policy, history, json] {
    deploy::ExportedPolicy p(*policy);
    const std::vector<float> h = read_history(*history, p.info().history);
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
