// `ftquad deploy`: an exported policy in the real-time 50 Hz controller against a robot
// (udp://HOST:PORT, unitree-a1://HOST[:PORT]) or the simulated robot in-process (sim).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "ftquad/cli/commands.h"
#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/deploy/a1_robot.h"
#include "ftquad/deploy/controller.h"
#include "ftquad/deploy/policy_export.h"
#include "ftquad/deploy/realtime.h"
#include "ftquad/deploy/sim_robot.h"

namespace ftquad::cli {
namespace {

struct DeployCliOptions {
  ConfigOptions config;  // the simulated robot's (--robot sim)
  std::string policy, robot, log, terrain, key_file;
  std::vector<std::string> softlocks;
  deploy::DeployOptions deploy;
  double physics_hz = 1000;
  bool dry_run = false;
};

// The policy's joint names as a robot spec, for reading --softlock JOINT@TIME[:TOL].
RobotSpec joint_names_of(const deploy::DeployInfo& info) {
  RobotSpec r;
  r.joints = info.joints;
  return r;
}

void run(const DeployCliOptions& o) {
  torch::set_num_threads(1);
  deploy::ExportedPolicy policy(o.policy);
  const deploy::DeployInfo& info = policy.info();
  deploy::require_command_match(info, false);  // before any robot is reached
  deploy::DeployOptions options = o.deploy;
  for (const auto& s : o.softlocks)
    options.softlocks.push_back(parse_failure_event("--softlock", s, FailureKind::kSoftLock, joint_names_of(info)));
  options.limits.max_tilt_deg = info.max_tilt_deg;

  const Config config = o.config.load();
  const bool a1 = o.robot.rfind("unitree-a1://", 0) == 0;
  if (o.dry_run && !a1) throw InputError("--dry-run is for --robot unitree-a1://HOST (other robots: --robot sim)");
  if (!o.key_file.empty() && (a1 || o.robot == "sim"))
    throw InputError("--key-file authenticates ftquad's protocol (udp://); " + o.robot + " has no key");
  // The simulated robot: --robot sim, and the stand-in A1 of a dry run.
  std::unique_ptr<deploy::SimRobot> sim;
  if (o.robot == "sim" || o.dry_run) {
    deploy::SimRobotOptions sim_options;
    sim_options.physics_hz = o.physics_hz;
    sim = std::make_unique<deploy::SimRobot>(deploy::sim_robot_spec(config, o.terrain), sim_options);
  }
  std::unique_ptr<deploy::RobotInterface> robot;
  deploy::A1Robot* a1_robot = nullptr;
  if (o.robot == "sim") {
    robot = std::make_unique<deploy::InProcessRobot>(*sim, info.control_dt);
  } else if (a1) {
    const deploy::A1Options a1_options = deploy::A1Options::from_config(config);
    const auto [host, port] = deploy::parse_a1_url(o.robot);
    std::unique_ptr<deploy::A1Transport> transport;
    if (o.dry_run) transport = std::make_unique<deploy::DryRunA1Transport>(*sim, a1_options.rate_hz, o.robot);
    else transport = std::make_unique<deploy::UdpA1Transport>(host, port, a1_options.local_port);
    auto owned = std::make_unique<deploy::A1Robot>(std::move(transport), a1_options);
    a1_robot = owned.get();
    robot = std::move(owned);
    options.start_on_remote = config.boolean("unitree_a1.start_on_remote");
  } else {
    robot = std::make_unique<deploy::UdpRobot>(
        o.robot, 1.5, o.key_file.empty() ? deploy::PacketAuth() : deploy::PacketAuth::from_file(o.key_file));
  }
  StopOnSignal stop;
  options.stop = &stop.flag();
  const bool realtime = deploy::use_realtime_scheduling(70);  // below simrobot's 80: the robot's own loop comes first
  deploy::Controller controller(info, [&policy](const float* h, float* a) { policy.act(h, a); }, *robot, options);
  nlohmann::json log = controller.run();
  log["policy"] = o.policy;
  log["robot"] = o.robot;
  log["realtime_scheduling"] = realtime;
  if (a1_robot) log["unitree_a1"] = a1_robot->log();
  if (!o.log.empty()) write_file_atomic(o.log, log.dump(1) + "\n");
  std::cout << log["summary"].dump(2) << "\n";
  for (const auto& e : log["events"]) std::cout << "safety: " << e["reason"].get<std::string>() << " at " << e["t"] << " s: "
                                                << e["detail"].get<std::string>() << " -> damping\n";
  // The robot (its destructor sends damping) goes before the exit code does.
  if (!log["events"].empty()) throw CLI::RuntimeError(kExitSafetyStop);
}

}  // namespace

void add_deploy(CLI::App& app) {
  auto o = std::make_shared<DeployCliOptions>();
  CLI::App* cmd = app.add_subcommand("deploy", "run an exported policy in the 50 Hz controller against a robot");
  cmd->add_option("--policy", o->policy, "policy.ts from `ftquad export`")->required();
  cmd->add_option("--robot", o->robot,
                  "udp://HOST:PORT (ftquad's protocol: a robot or `ftquad simrobot`), unitree-a1://HOST[:PORT] (the A1's "
                  "low-level UDP, port 8007 by default) or sim (in-process)")->required();
  cmd->add_flag("--dry-run", o->dry_run,
                "unitree-a1:// only: everything but the send (loop, ramp, safety, log), against a simulated A1 in-process");
  cmd->add_option("--softlock", o->softlocks, "clamp JOINT's target into +-TOL rad of its angle at TIME s (repeatable): JOINT@TIME[:TOL]");
  cmd->add_option("--seconds", o->deploy.seconds, "length of the run, start-up included (default 10)");
  cmd->add_option("--startup", o->deploy.startup_s, "seconds moving from the measured to the default pose (default 2)");
  cmd->add_option("--log", o->log, "JSON log: per-tick timing, safety events, summary");
  cmd->add_option("--key-file", o->key_file, "shared key of --robot udp://... (the robot's --key-file)");
  o->config.add_to(cmd, "configs/defaults.yaml (the simulated robot; unitree_a1.* for the A1)");
  cmd->add_option("--terrain", o->terrain, "terrain of --robot sim");
  cmd->add_option("--physics-hz", o->physics_hz, "physics rate of --robot sim (default 1000)");
  cmd->callback([o] { run(*o); });
}

}  // namespace ftquad::cli
