// `ftquad export`: a checkpoint or policy.pt -> policy.ts, the deployable TorchScript module.
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/env/layout.h"

namespace ftquad::cli {

void add_export(CLI::App& app) {
  auto checkpoint = std::make_shared<std::string>(), out = std::make_shared<std::string>(),
       format = std::make_shared<std::string>("torchscript");
  CLI::App* cmd =
      app.add_subcommand("export", "export a student policy as one TorchScript module (policy.ts) or ONNX graph");
  cmd->add_option("--checkpoint", *checkpoint, "training checkpoint or policy.pt")->required();
  cmd->add_option("--out", *out, "the file to write")->required();
  cmd->add_option("--format", *format, "torchscript (default) | onnx")->check(CLI::IsMember({"torchscript", "onnx"}));
  cmd->callback([checkpoint, out, format] {
    if (*format == "onnx") {
      deploy::export_onnx(*checkpoint, *out);
      std::cout << "wrote " << *out
                << ": ONNX (opset 13), history [batch, H, obs_dim] -> actions [batch, 12], deployment data as "
                   "metadata_props\n";
      return;
    }
    deploy::export_policy(*checkpoint, *out);
    const deploy::ExportedPolicy check(*out);  // what a controller will load
    const deploy::DeployInfo& info = check.info();
    std::cout << "wrote " << *out << ": history [batch, " << info.history << ", " << info.obs_dim()
              << "] -> 12 actions";
    for (const Slice& s : obs_layout(info.commands, info.obs))  // the groups beyond the paper's o_t
      if (s.offset >= kObsDim)
        std::cout << ", o_t[" << s.offset << ":" << s.offset + s.size << "] "
                  << (s.name == "command" ? "the velocity command" : "the angular velocity");
    std::cout << ", control dt " << info.control_dt << " s\n";
  });
}

}  // namespace ftquad::cli
