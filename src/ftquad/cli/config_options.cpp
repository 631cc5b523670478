// ConfigOptions (cli/commands.h): --config and --set, shared by every subcommand that reads
// a config.
#include "ftquad/cli/commands.h"

namespace ftquad::cli {

void ConfigOptions::add_to(CLI::App* app, const std::string& default_hint) {
  app->add_option("--config", file, "config file (YAML) overlaying configs/defaults.yaml; default: " + default_hint);
  app->add_option("--set", sets, "override one config key, key=value (repeatable)");
}

Config ConfigOptions::load(const std::string& default_file) const {
  const std::string path = !file.empty() ? file : default_file.empty() ? "" : Config::config_dir() + "/" + default_file;
  Config cfg = path.empty() ? Config() : Config::load(path);
  for (const auto& s : sets) cfg.set(s);
  return cfg;
}

Config ConfigOptions::load_over(const Config& stored) const {
  if (!file.empty()) return load();
  Config cfg = stored;
  for (const auto& s : sets) cfg.set(s);
  return cfg;
}

}  // namespace ftquad::cli
