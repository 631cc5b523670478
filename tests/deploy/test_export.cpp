// Deployment: the exported policy against the training networks (the ONNX runtime against
// `ftquad infer`: tests/cli/test_deploy_cli.cpp), and exports that are damaged or not exports.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "deploy_helpers.h"
#include "ftquad/common/error.h"
#include "ftquad/deploy/control/controller.h"
#include "ftquad/deploy/control/policy_runtime.h"
#include "ftquad/deploy/export/policy_export.h"
#include "ftquad/deploy/robots/realtime.h"
#include "ftquad/deploy/robots/sim_server.h"
#include "ftquad/deploy/wire/history.h"
#include "ftquad/env/observation.h"
#include "helpers.h"

namespace ftquad {
namespace {

using deploy::MotorCommand;
using deploy::RobotMode;
using deploy::RobotState;

// The exported module against the training networks on the same histories.
void expect_export_parity(const std::string& checkpoint) {
  test::ScratchDir dir;
  const std::string out = (dir.path / "policy.ts").string();
  deploy::export_policy(checkpoint, out);
  rl::LoadedPolicy trained = rl::load_policy(checkpoint);
  deploy::ExportedPolicy exported(out);
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  const auto history = torch::randn({16, 50, trained.agent->spec().obs_dim}) * 2;
  const auto expected = trained.agent->act(history.select(1, -1), history, {}, true);
  const auto actual = exported.forward(history);
  ASSERT_EQ(actual.sizes(), expected.sizes());
  EXPECT_LT((actual - expected).abs().max().item<float>(), 1e-5);
  EXPECT_GT(expected.abs().max().item<float>(), 1e-2) << "the actions are not trivially zero";
  // The single-history call the controller uses gives the same as row 0 of the batch.
  std::vector<float> one(kNumJoints);
  const auto first = history[0].contiguous();
  exported.act(first.data_ptr<float>(), one.data());
  for (int j = 0; j < kNumJoints; ++j) EXPECT_NEAR(one[j], expected[0][j].item<float>(), 1e-5);
}

// A damaged policy.pt or export (bytes flipped, or cut short) loads or is an InputError,
// never another exception or a crash: 40 damaged copies of each, from a fixed seed.
TEST(Export, DamagedPoliciesAndExportsAreInputErrors) {
  test::ScratchDir dir;
  const std::string ts = (dir.path / "p.ts").string();
  deploy::export_policy(test::source_path(test::kShippedPolicy), ts);
  std::mt19937 rng(11);
  int refused = 0;
  for (const std::string& original : {test::source_path(test::kShippedPolicy), ts}) {
    std::ifstream in(original, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(in), {});
    for (int k = 0; k < 40; ++k) {
      std::string damaged = bytes;
      if (k % 4 == 0) {
        damaged.resize(rng() % bytes.size());
      } else {
        for (int flips = 1 + static_cast<int>(rng() % 8); flips > 0; --flips)
          damaged[rng() % bytes.size()] ^= static_cast<char>(1 + rng() % 255);
      }
      const std::string path = dir.write("damaged.pt", damaged);
      try {
        if (original == ts) {
          deploy::ExportedPolicy p(path);
        } else {
          rl::load_policy(path);
        }
      } catch (const InputError&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "copy " << k << " of " << original << ": " << e.what();
      }
    }
  }
  EXPECT_GT(refused, 20);  // most damage is seen (flips inside tensor data may load)
}

// Loading fuzz/corpus/checkpoint/NAME (one of fuzz_checkpoint's findings, kept as a seed)
// is an InputError whose message holds `words`.
void expect_refused(const std::string& name, const std::string& words) {
  try {
    rl::load_policy(test::source_path("fuzz/corpus/checkpoint/" + name));
    ADD_FAILURE() << name << " was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << name << ": " << e.what();
  }
}

// fuzz_checkpoint's finding: LibTorch's TorchScript parser crashed (SIGSEGV) on this damaged
// checkpoint. Its damaged entry fails the zip's CRC-32, checked before LibTorch parses it.
TEST(Export, ACheckpointThatCrashedLibTorchsParserIsAnInputErrorNamingItsEntry) {
  expect_refused("regression_libtorch_script_parser_segv",
                 "the zip entry 'iter_000001.pt/code/__torch__/___torch_mangle_17.py.debug_pkl' fails its CRC-32");
}

// fuzz_checkpoint's second such finding: a policy.pt with one byte changed inside a
// deflated entry of TorchScript code (LibTorch deflates some), whose CRC-32 was not checked;
// the code LibTorch inflated from it crashed its parser (SIGSEGV).
TEST(Export, APolicyDamagedInsideADeflatedEntryIsAnInputErrorNamingTheEntry) {
  expect_refused("regression_deflated_entry_crashed_libtorchs_parser",
                 "the zip entry 'policy.pt/code/__torch__/___torch_mangle_10.py'");
}

// The finding of stop 48's CI (met again here with seed 1 in 240 s): a damaged policy.pt
// whose classic zip end record was zeroed (0 entries), so the CRC check read no entry, while
// LibTorch's reader took the 50 entries from the zip64 end record LibTorch writes beside it
// and crashed in its TorchScript parser (SIGSEGV). The check reads the zip64 record as
// LibTorch's reader does and holds the classic one to it.
TEST(Export, APolicyWhoseClassicEndRecordDisagreesWithItsZip64OneIsAnInputError) {
  expect_refused("regression_zeroed_end_record_hid_a_damaged_policy",
                 "has a damaged zip end record (its zip64 record disagrees)");
}

// A policy.pt whose record of a tensor is empty, its CRC-32 and sizes made to fit (zero),
// loads in LibTorch as a tensor with no storage, and the first read of it (the finite
// check) crashed (SIGSEGV). The files are written by Python's zipfile from
// student_policy.pt, one with policy.pt/data/3 emptied and one with it cut to 8 of its 672
// bytes (a read past that storage, unseen by ASan: Debian's LibTorch is not instrumented).
TEST(Export, APolicyWhoseTensorRecordIsEmptyOrShortIsAnInputError) {
  for (const char* name : {"regression_empty_tensor_record_crashed_isfinite", "regression_short_tensor_record"})
    expect_refused(name, "tensor storages do not have the sizes of its 17 tensor records");
}

// An emptied tensor record in an export, made here as a fuzzer makes it: the zip's directory and
// local header of the first tensor record say 0 bytes with CRC-32 0, which fits an empty
// record, so only the tensor's check sees it.
TEST(Export, AnExportWhoseTensorRecordIsEmptiedIsAnInputError) {
  test::ScratchDir dir;
  std::ifstream in(test::exported_shipped_policy(dir), std::ios::binary);
  std::string bytes(std::istreambuf_iterator<char>(in), {});
  const auto u32_at = [&](size_t at) {
    uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = v << 8 | static_cast<uint8_t>(bytes[at + k]);
    return v;
  };
  const auto zero = [&](size_t at, size_t n) { bytes.replace(at, n, n, '\0'); };
  const size_t name = bytes.find("/data/0", bytes.find("PK\x01\x02"));  // in the zip's directory
  ASSERT_NE(name, std::string::npos);
  const size_t central = bytes.rfind("PK\x01\x02", name);
  const size_t local = u32_at(central + 42);
  ASSERT_EQ(bytes.compare(local, 4, "PK\x03\x04"), 0);
  zero(central + 16, 12);  // CRC-32, packed and unpacked sizes
  zero(local + 14, 12);
  const std::string path = dir.write("emptied.ts", bytes);
  try {
    deploy::ExportedPolicy p(path);
    ADD_FAILURE() << "the emptied export was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tensor storages do not have the sizes of its"), std::string::npos)
        << e.what();
  }
}

// A NaN in a weight or a normaliser loads as a valid tensor; it must not reach the robot.
TEST(Export, NonFiniteWeightsAreInputErrorsNamingThePart) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({});
  for (const char* part : {"pi", "obs_norm"}) {
    rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
    {
      torch::NoGradGuard no_grad;
      if (std::string(part) == "pi") {
        agent->pi->parameters()[0].view(-1)[3] = std::nan("");
      } else {
        agent->obs_norm->mean[2] = std::numeric_limits<float>::infinity();
      }
    }
    const std::string path = (dir.path / (std::string(part) + ".pt")).string();
    rl::save_policy(path, agent, true, cfg.dump());
    try {
      rl::load_policy(path);
      ADD_FAILURE() << part << ": a non-finite value was loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(part) + "' holds non-finite values"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Export, ShippedCnnStudentMatchesTheTrainingNetworks) {
  expect_export_parity(test::source_path(test::kShippedPolicy));
}

TEST(Export, TcnStudentWithNormaliserMatchesTheTrainingNetworks) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({"networks.adaptor.kind=tcn"});
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  {
    torch::NoGradGuard no_grad;
    torch::manual_seed(5);
    agent->obs_norm->mean.uniform_(-1, 1);
    agent->obs_norm->var.uniform_(0.2, 3);
  }
  const std::string path = (dir.path / "tcn.pt").string();
  rl::save_policy(path, agent, true, cfg.dump());
  expect_export_parity(path);
}

TEST(Export, StoresWhatDeploymentNeeds) {
  test::ScratchDir dir;
  const deploy::ExportedPolicy p(test::exported_shipped_policy(dir));
  const deploy::DeployInfo& d = p.info();
  const RobotSpec robot = test::spec_with({}).robot;
  EXPECT_EQ(d.joints, robot.joints);
  EXPECT_EQ(d.default_pose, robot.default_pose);
  EXPECT_EQ(d.kp[4], robot.kp);
  EXPECT_EQ(d.kd[4], robot.kd);
  EXPECT_EQ(d.action_scale, robot.action_scale);
  EXPECT_DOUBLE_EQ(d.control_dt, 0.02);
  EXPECT_EQ(d.history, 50);
  EXPECT_DOUBLE_EQ(d.obs.scale_qdot, 0.05);
  for (int j = 0; j < kNumJoints; ++j) EXPECT_LT(d.joint_lower[j], d.joint_upper[j]);
  EXPECT_EQ(d.trained_mujoco, rl::load_policy(test::source_path(test::kShippedPolicy)).mujoco);
}

// A command policy's export says it takes a command and where (o_t[42:45]), runs on
// 45-wide histories as its networks do, and a controller refuses it without a command
// source, as it refuses a source for a policy that takes none.
// An untrained student of the command preset with `sets`, saved as NAME.pt, checked against
// its export (expect_export_parity) and exported to NAME.ts, whose path it returns.
std::string exported_command_student(const test::ScratchDir& dir, const std::vector<std::string>& sets,
                                     const std::string& name) {
  const Config cfg = test::config_with(sets, "configs/train/failure_jt_cnn_commands.yaml");
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  const std::string path = (dir.path / (name + ".pt")).string(), out = (dir.path / (name + ".ts")).string();
  rl::save_policy(path, agent, true, cfg.dump());
  expect_export_parity(path);
  deploy::export_policy(path, out);
  return out;
}

TEST(Export, RecordsWhetherThePolicyTakesACommandAndDeployRefusesAMismatch) {
  test::ScratchDir dir;
  const std::string out = exported_command_student(dir, {}, "commands");
  const torch::jit::Module m = torch::jit::load(out);
  EXPECT_EQ(m.attr("takes_command").toInt(), 1);
  EXPECT_EQ(m.attr("command_offset").toInt(), 42);
  EXPECT_EQ(m.attr("obs_dim").toInt(), 45);
  EXPECT_EQ(m.attr("obs_layout").toListRef().back().toStringRef(), "command");
  const deploy::ExportedPolicy with(out), without(test::exported_shipped_policy(dir));
  EXPECT_TRUE(with.info().commands.enabled);
  EXPECT_FALSE(without.info().commands.enabled);
  EXPECT_THROW(deploy::require_command_match(with.info(), false), InputError);
  EXPECT_THROW(deploy::require_command_match(without.info(), true), InputError);
  EXPECT_NO_THROW(deploy::require_command_match(with.info(), true));
  EXPECT_NO_THROW(deploy::require_command_match(without.info(), false));
}

// With obs.angular_velocity the export records where the gyroscope's reading sits
// (o_t[45:48], after the command) and its scale, runs on 48-wide histories as its networks
// do, and reads back into the controller's layout; an export from before the option takes none.
TEST(Export, RecordsTheAngularVelocityItsPlaceAndItsScale) {
  test::ScratchDir dir;
  const std::string out =
      exported_command_student(dir, {"obs.angular_velocity=true", "obs.scales.angular_velocity=0.3"}, "gyro");
  const torch::jit::Module m = torch::jit::load(out);
  EXPECT_EQ(m.attr("command_offset").toInt(), 42);
  EXPECT_EQ(m.attr("angular_velocity_offset").toInt(), 45);
  EXPECT_EQ(m.attr("obs_dim").toInt(), 48);
  EXPECT_EQ(m.attr("obs_layout").toListRef().back().toStringRef(), "angular_velocity");
  const auto scales = m.attr("obs_scales").toDoubleList();
  EXPECT_EQ(scales.get(scales.size() - 1), 0.3);
  const deploy::ExportedPolicy with(out), without(test::exported_shipped_policy(dir));
  EXPECT_TRUE(with.info().obs.angular_velocity);
  EXPECT_EQ(with.info().obs.scale_angular_velocity, 0.3);
  EXPECT_EQ(with.info().obs_dim(), 48);
  EXPECT_FALSE(without.info().obs.angular_velocity);
  EXPECT_EQ(without.info().obs_dim(), 42);
}

TEST(Export, RefusesTeachersAndFilesThatAreNotExports) {
  test::ScratchDir dir;
  const Config cfg = test::config_with({});
  rl::Agent agent(rl::NetSpec::from_config(cfg, EnvSpec::from_config(cfg)));
  const std::string teacher = (dir.path / "teacher.pt").string();
  rl::save_policy(teacher, agent, false, cfg.dump());
  EXPECT_THROW(deploy::export_policy(teacher, (dir.path / "t.ts").string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "t.ts"));
  EXPECT_THROW(deploy::ExportedPolicy(test::source_path(test::kShippedPolicy)), InputError)
      << "policy.pt is not policy.ts";
  EXPECT_THROW(deploy::ExportedPolicy(dir.write("x.ts", "not a module")), InputError);
  EXPECT_THROW(deploy::ExportedPolicy((dir.path / "missing.ts").string()), InputError);
}

// The controller acts by the export's graph in plain C++ (expect_export_parity checks it
// against the training networks); an export whose graph was edited so that it no longer
// computes what its TorchScript forward does, or names an operation there is none of, or
// is not JSON, is refused at load.
TEST(Export, RefusesAGraphThatDisagreesWithItsTorchScript) {
  test::ScratchDir dir;
  const torch::jit::Module shipped = deploy::build_module(rl::load_policy(test::source_path(test::kShippedPolicy)));
  auto graph = nlohmann::json::parse(shipped.attr("graph").toStringRef());
  auto with_graph = [&](const std::string& text) {
    torch::jit::Module m = shipped.clone();
    m.setattr("graph", text);
    const std::string path = (dir.path / "edited.ts").string();
    m.save(path);
    return path;
  };
  const std::string as_exported = with_graph(graph.dump());
  torch::manual_seed(7);
  const auto drawn = torch::randn({4});
  torch::manual_seed(7);
  EXPECT_NO_THROW(deploy::ExportedPolicy{as_exported}) << "the graph as exported";
  EXPECT_TRUE(torch::equal(torch::randn({4}), drawn)) << "loading drew from LibTorch's random state";
  auto no_elu = graph;
  const auto elu = std::find_if(no_elu.begin(), no_elu.end(), [](const auto& op) { return op["kind"] == "elu"; });
  ASSERT_NE(elu, no_elu.end());
  no_elu.erase(elu);
  auto unknown = graph;
  unknown[2]["kind"] = "gelu";
  for (const std::string& text : {no_elu.dump(), unknown.dump(), std::string("[{\"kind\": ")}) {
    try {
      deploy::ExportedPolicy p(with_graph(text));
      ADD_FAILURE() << "loaded an export with the graph " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("edited.ts"), std::string::npos) << e.what();
    }
  }
}

// A graph is read from a file: one that asks for steps or values no student has (a kernel,
// stride or dilation beyond its input, a pad beyond the history, a value concatenated with
// itself until it outgrows memory, a value used before it is made) is one InputError at
// planning, never an allocation that fails or a read out of bounds.
TEST(Export, AGraphThatAsksForTheImpossibleIsAnInputErrorAtPlanning) {
  const deploy::GraphParams params = {{"w_weight", {{12, 3}, std::vector<float>(36, 0.1f)}},
                                      {"w_bias", {{12}, std::vector<float>(12, 0.0f)}}};
  auto op = [](deploy::OpKind kind, const std::string& out, std::vector<std::string> in) {
    return deploy::Op{kind, out, std::move(in), "w"};
  };
  using deploy::OpKind;
  const deploy::Op last = op(OpKind::kLastStep, "h", {"history"}), linear = op(OpKind::kLinear, "actions", {"h"});
  EXPECT_NO_THROW(deploy::PolicyRuntime({last, linear}, params, 5, 3, "g")) << "a graph that fits";
  std::vector<std::vector<deploy::Op>> bad;
  for (auto [kernel, stride, dilation] : {std::array<int64_t, 3>{6, 1, 1}, {2, 1, int64_t{1} << 62}, {2, 0, 1}}) {
    deploy::Op conv = op(OpKind::kConv, "c", {"history"});
    conv.kernel = kernel, conv.stride = stride, conv.dilation = dilation;
    bad.push_back({conv, last, linear});
  }
  deploy::Op pad = op(OpKind::kCausalPad, "p", {"history"});
  pad.pad = int64_t{1} << 40;
  bad.push_back({pad, last, linear});
  std::vector<deploy::Op> doubling;
  for (int k = 0; k < 40; ++k) doubling.push_back(op(OpKind::kConcat, "history", {"history", "history"}));
  bad.push_back(doubling);
  bad.push_back({op(OpKind::kAdd, "h", {"history", "later"}), linear});
  bad.push_back({last});  // no actions
  for (const auto& graph : bad) {
    try {
      deploy::PolicyRuntime runtime(graph, params, 5, 3, "g");
      ADD_FAILURE() << "planned a graph of " << graph.size() << " operations starting with "
                    << deploy::op_name(graph[0].kind);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("g", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace ftquad
