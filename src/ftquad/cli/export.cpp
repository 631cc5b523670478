// `ftquad export`: a checkpoint or policy.pt -> policy.ts, the deployable TorchScript module.
#include <iostream>
#include <memory>

#include "ftquad/cli/commands.h"
#include "ftquad/deploy/policy_export.h"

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
    std::cout << "wrote " << *out << ": history [batch, " << check.info().history << ", " << check.info().obs_dim()
              << "] -> 12 actions" << (check.info().commands ? ", o_t[42:45] the velocity command" : "")
              << (check.info().obs.angular_velocity
                      ? ", o_t[" + std::to_string(check.info().obs_dim() - 3) + ":" +
                            std::to_string(check.info().obs_dim()) + "] the angular velocity"
                      : "")
              << ", control dt " << check.info().control_dt << " s\n";
  });
}

}  // namespace ftquad::cli
