// `ftquad export`: a checkpoint or policy.pt -> policy.ts, the deployable TorchScript module.
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/deploy/policy_export.h"

namespace ftquad::cli {

void add_export(CLI::App& app) {
  auto checkpoint = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("export", "export a student policy as one TorchScript module (policy.ts)");
  cmd->add_option("--checkpoint", *checkpoint, "training checkpoint or policy.pt")->required();
  cmd->add_option("--out", *out, "the TorchScript file to write")->required();
  cmd->callback([checkpoint, out] {
    deploy::export_policy(*checkpoint, *out);
    const deploy::ExportedPolicy check(*out);  // what a controller will load
    std::cout << "wrote " << *out << ": history [batch, " << check.info().history << ", 42] -> 12 actions, control dt "
              << check.info().control_dt << " s\n";
  });
}

}  // namespace ftquad::cli
