// ftquad: train, evaluate and deploy fault-tolerant quadruped locomotion controllers.
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "ftquad/cli/commands.h"
#include "ftquad/cli/launcher.h"
#include "ftquad/common/error.h"

int main(int argc, char** argv) {
  // LibTorch's OpenMP threads spin between calls unless told not to, and then slow the
  // physics threads; c10d's glog lines repeat what our error messages say. Both settings
  // are read when the libraries load, so restart with them set.
  if (!std::getenv("OMP_WAIT_POLICY") || !std::getenv("GLOG_minloglevel")) {
    setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
    setenv("GLOG_minloglevel", "3", 0);
    execv("/proc/self/exe", argv);
  }
  ftquad::cli::set_command_line(argc, argv);
  CLI::App app{"ftquad: fault-tolerant quadruped locomotion (RL in MuJoCo)"};
  app.require_subcommand(1);
  ftquad::cli::add_info(app);
  ftquad::cli::add_rollout(app);
  ftquad::cli::add_bench(app);
  ftquad::cli::add_export(app);
  ftquad::cli::add_infer(app);
  ftquad::cli::add_simrobot(app);
  ftquad::cli::add_deploy(app);
  ftquad::cli::add_play(app);
  ftquad::cli::add_train(app);
  ftquad::cli::add_eval(app);
  ftquad::cli::add_gait(app);
  ftquad::cli::add_report(app);
  ftquad::cli::add_reproduce(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a deliberate exit code, such as 130 after a stop
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return ftquad::kExitInputError;
  } catch (const ftquad::InputError& e) {
    std::cerr << "ftquad: error: " << e.what() << "\n";
    return ftquad::kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "ftquad: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
