#pragma once
// The `ftquad` subcommands. Each registers its options and a callback; callbacks throw
// InputError for bad input, which main turns into a message and exit code 2.
#include <CLI/CLI.hpp>

#include <atomic>
#include <string>
#include <vector>

#include "ftquad/common/config.h"

namespace ftquad::cli {

// Options every subcommand that reads a config shares.
struct ConfigOptions {
  std::string file;               // --config; empty: the defaults alone
  std::vector<std::string> sets;  // --set key=value, applied in order
  void add_to(CLI::App* app, const std::string& default_hint);
  Config load(const std::string& default_file = "") const;
  // A run's own config (stored in its checkpoint) with the --set overrides, unless --config
  // names another file.
  Config load_over(const Config& stored) const;
};

// While alive, SIGINT and SIGTERM set flag() instead of killing the process, so a long
// command can write its checkpoint and stop cleanly.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  const std::atomic<bool>& flag() const;
};

void add_info(CLI::App& app);
void add_rollout(CLI::App& app);
void add_bench(CLI::App& app);
void add_bench_learn(CLI::App* bench);  // `bench learn`, registered by add_bench
void add_bench_infer(CLI::App* bench);  // `bench infer`, registered by add_bench
void add_export(CLI::App& app);
void add_infer(CLI::App& app);
void add_simrobot(CLI::App& app);
void add_deploy(CLI::App& app);
void add_play(CLI::App& app);
void add_train(CLI::App& app);
void add_eval(CLI::App& app);
void add_gait(CLI::App& app);
void add_report(CLI::App& app);
void add_reproduce(CLI::App& app);

}  // namespace ftquad::cli
