#include "ftquad/deploy/export/policy_export.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/deploy/control/policy_graph.h"
#include "ftquad/deploy/control/policy_runtime.h"
#include "ftquad/env/layout.h"
#include "ftquad/rl/checkpoint/archive_check.h"

namespace ftquad::deploy {
namespace {

const char* kFormat = "ftquad-policy-ts-1";

void add_tensors(torch::jit::Module& m, const std::string& prefix, const torch::nn::Module& net) {
  for (const auto& p : net.named_parameters()) {
    std::string name = prefix + "_" + p.key();
    std::replace(name.begin(), name.end(), '.', '_');
    m.register_parameter(name, p.value().detach().clone(), false);
  }
}

// A kConv in TorchScript: unfold's windows [B, L, C, span] (every dilation-th tap kept)
// flattened to [B, L, C * kernel] and one linear. For these small layers it runs in about
// half the time of LibTorch 1.13's conv1d, whose per-call set-up dominates (docs/performance.md).
std::string conv(const Op& op) {
  const int64_t span = (op.kernel - 1) * op.dilation + 1;
  std::string taps = op.in[0] + ".unfold(1, " + std::to_string(span) + ", " + std::to_string(op.stride) + ")";
  if (op.dilation > 1) taps += "[:, :, :, ::" + std::to_string(op.dilation) + "]";
  return "torch.linear(" + taps + ".flatten(2), self." + op.param + "_weight, self." + op.param + "_bias)";
}

// One TorchScript line per operation of the student's graph.
std::string forward_source(const rl::NetSpec& s) {
  std::ostringstream o;
  o << "def forward(self, history):\n"
    << "        assert history.dim() == 3 and history.size(1) == " << s.history
    << " and history.size(2) == " << s.obs_dim << ", 'history must be [batch, " << s.history << ", " << s.obs_dim
    << "]'\n";
  for (const Op& op : student_graph(s)) {
    const std::string& x = op.in[0];
    o << "        " << op.out << " = ";
    switch (op.kind) {
      case OpKind::kNormalize:
        o << "(" << x << " - self.obs_mean) / self.obs_scale";
        break;
      case OpKind::kLinear:
        o << "torch.linear(" << x << ", self." << op.param << "_weight, self." << op.param << "_bias)";
        break;
      case OpKind::kElu:
        o << "torch.elu(" << x << ")";
        break;
      case OpKind::kConv:
        o << conv(op);
        break;
      case OpKind::kCausalPad:
        o << "torch.constant_pad_nd(" << x << ", [0, 0, " << op.pad << ", 0])";
        break;
      case OpKind::kAdd:
        o << x << " + " << op.in[1];
        break;
      case OpKind::kFlatten:
        o << x << ".flatten(1)";
        break;
      case OpKind::kLastStep:
        o << x << "[:, -1]";
        break;
      case OpKind::kConcat:
        o << "torch.cat([" << x << ", " << op.in[1] << "], -1)";
        break;
    }
    o << "\n";
  }
  o << "        return actions\n";
  return o.str();
}

std::array<double, kNumJoints> joint_doubles(const torch::jit::Module& m, const std::string& name) {
  const auto list = m.attr(name).toDoubleList();
  if (list.size() != kNumJoints)
    throw InputError("attribute '" + name + "' does not hold " + std::to_string(kNumJoints) + " values");
  std::array<double, kNumJoints> out{};
  for (int j = 0; j < kNumJoints; ++j) out[j] = list.get(j);
  return out;
}

// What a controller needs, by the attribute names of policy.ts (and the metadata keys of
// policy.onnx).
// The observation layout goes with it: group names and sizes (layout.h), whether o_t holds
// a command (takes_command 1, at command_offset) or not (0, -1), and where the angular
// velocity sits (angular_velocity_offset; -1: not in o_t).
nlohmann::json metadata(const DeployInfo& d) {
  auto list = [](const std::array<double, kNumJoints>& v) { return std::vector<double>(v.begin(), v.end()); };
  std::vector<std::string> groups;
  std::vector<int64_t> sizes;
  int64_t angular_velocity_offset = -1;
  for (const Slice& s : obs_layout(d.commands, d.obs)) {
    groups.push_back(s.name), sizes.push_back(s.size);
    if (s.name == "angular_velocity") angular_velocity_offset = s.offset;
  }
  std::vector<double> scales{d.obs.scale_q, d.obs.scale_qdot, d.obs.scale_gravity, 1.0, d.obs.scale_action};
  if (d.commands.enabled) scales.push_back(1.0);
  if (d.obs.angular_velocity) scales.push_back(d.obs.scale_angular_velocity);
  return {{"format", kFormat},
          {"joint_names", d.joints},
          {"default_pose", list(d.default_pose)},
          {"kp", list(d.kp)},
          {"kd", list(d.kd)},
          {"torque_limits", list(d.torque_limits)},
          {"joint_lower", list(d.joint_lower)},
          {"joint_upper", list(d.joint_upper)},
          {"action_scale", d.action_scale},
          {"action_clip", d.action_clip},
          {"control_dt", d.control_dt},
          {"history", static_cast<int64_t>(d.history)},
          {"obs_dim", static_cast<int64_t>(d.obs_dim())},
          {"takes_command", static_cast<int64_t>(d.commands.enabled)},
          {"command_offset", static_cast<int64_t>(d.commands.enabled ? kObsDim : -1)},
          {"angular_velocity_offset", angular_velocity_offset},
          {"command_ranges",
           std::vector<double>{d.commands.vx.first, d.commands.vx.second, d.commands.vy.first, d.commands.vy.second,
                               d.commands.yaw_rate.first, d.commands.yaw_rate.second}},
          {"action_dim", static_cast<int64_t>(kNumJoints)},
          {"max_tilt_deg", d.max_tilt_deg},
          {"obs_layout", groups},
          {"obs_sizes", sizes},
          {"obs_scales", scales},
          {"trained_mujoco", d.trained_mujoco}};
}

void add_info(torch::jit::Module& m, const DeployInfo& d) {
  using c10::ListType;
  const nlohmann::json all = metadata(d);
  for (const auto& [name, v] : all.items()) {
    if (v.is_string()) m.register_attribute(name, c10::StringType::get(), v.get<std::string>());
    else if (v.is_number_integer()) m.register_attribute(name, c10::IntType::get(), v.get<int64_t>());
    else if (v.is_number()) m.register_attribute(name, c10::FloatType::get(), v.get<double>());
    else if (v[0].is_string())
      m.register_attribute(name, ListType::ofStrings(), c10::List<std::string>(v.get<std::vector<std::string>>()));
    else if (v[0].is_number_integer())
      m.register_attribute(name, ListType::ofInts(), c10::List<int64_t>(v.get<std::vector<int64_t>>()));
    else m.register_attribute(name, ListType::ofFloats(), c10::List<double>(v.get<std::vector<double>>()));
  }
}

DeployInfo read_info(const torch::jit::Module& m) {
  DeployInfo d;
  for (const auto& name : m.attr("joint_names").toListRef()) d.joints.push_back(name.toStringRef());
  if (d.joints.size() != kNumJoints)
    throw InputError("attribute 'joint_names' does not hold " + std::to_string(kNumJoints) + " names");
  d.default_pose = joint_doubles(m, "default_pose");
  d.kp = joint_doubles(m, "kp");
  d.kd = joint_doubles(m, "kd");
  d.torque_limits = joint_doubles(m, "torque_limits");
  d.joint_lower = joint_doubles(m, "joint_lower");
  d.joint_upper = joint_doubles(m, "joint_upper");
  d.action_scale = m.attr("action_scale").toDouble();
  d.action_clip = m.attr("action_clip").toDouble();
  d.control_dt = m.attr("control_dt").toDouble();
  d.history = static_cast<int>(m.attr("history").toInt());
  d.max_tilt_deg = m.attr("max_tilt_deg").toDouble();
  if (m.hasattr("trained_mujoco")) d.trained_mujoco = m.attr("trained_mujoco").toStringRef();
  // Exports from before commands have no takes_command: they take none.
  d.commands.enabled = m.hasattr("takes_command") && m.attr("takes_command").toInt() == 1;
  if (d.commands.enabled) {
    if (!m.hasattr("command_ranges") || m.attr("command_ranges").toDoubleList().size() != 6)
      throw InputError("this export takes a command but does not record its ranges (command_ranges): export it again");
    const auto r = m.attr("command_ranges").toDoubleList();
    d.commands.vx = {r.get(0), r.get(1)};
    d.commands.vy = {r.get(2), r.get(3)};
    d.commands.yaw_rate = {r.get(4), r.get(5)};
  }
  // Exports from before the option have no angular_velocity_offset: o_t holds none.
  d.obs.angular_velocity = m.hasattr("angular_velocity_offset") && m.attr("angular_velocity_offset").toInt() >= 0;
  const auto scales = m.attr("obs_scales").toDoubleList();
  const size_t groups = obs_layout(d.commands, d.obs).size();
  if (scales.size() != groups || m.attr("obs_dim").toInt() != d.obs_dim() || m.attr("action_dim").toInt() != kNumJoints)
    throw InputError("observation or action sizes differ from this build's (" + std::to_string(d.obs_dim()) + ", " +
                     std::to_string(kNumJoints) + ")");
  d.obs.scale_q = scales.get(0);
  d.obs.scale_qdot = scales.get(1);
  d.obs.scale_gravity = scales.get(2);
  d.obs.scale_action = scales.get(4);
  if (d.obs.angular_velocity) d.obs.scale_angular_velocity = scales.get(groups - 1);
  return d;
}

// The module's parameters and buffers by name (obs_mean, phi_embed_weight, ...), as the
// graph's operations name them.
GraphParams graph_params(const torch::jit::Module& m) {
  GraphParams out;
  auto add = [&out](const std::string& name, const torch::Tensor& t) {
    const auto c = t.detach().to(torch::kFloat32).contiguous();
    out[name] = {c.sizes().vec(), std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel())};
  };
  for (const auto& p : m.named_parameters(false)) add(p.name, p.value);
  for (const auto& b : m.named_buffers(false)) add(b.name, b.value);
  return out;
}

}  // namespace

torch::jit::Module build_module(const rl::LoadedPolicy& policy) {
  if (!policy.student)
    throw InputError(
        "this is a teacher policy: its encoder mu needs privileged information (terrain, friction, "
        "velocity) that a robot does not measure; export a student ([JT] or [SS])");
  auto& agent = *policy.agent;
  const rl::NetSpec& s = agent.spec();
  torch::jit::Module m("__torch__.ftquad.Policy");
  if (s.normalize) {
    m.register_buffer("obs_mean", agent.obs_norm->mean.detach().clone());
    m.register_buffer("obs_var", agent.obs_norm->var.detach().clone());
    m.register_buffer("obs_scale", (agent.obs_norm->var.detach().sqrt() + 0.01).clone());  // once, not per forward
  }
  add_tensors(m, "phi", *agent.phi);
  add_tensors(m, "pi", *agent.pi);
  DeployInfo info = deploy_info(policy.config);
  info.trained_mujoco = policy.mujoco;
  add_info(m, info);
  m.register_attribute("arch", c10::StringType::get(), s.describe());
  m.register_attribute("graph", c10::StringType::get(), graph_json(student_graph(s)).dump());
  m.define(forward_source(s));
  m.eval();
  return m;
}

void export_policy(const std::string& checkpoint, const std::string& out) {
  const rl::LoadedPolicy policy = rl::load_policy(checkpoint);
  const torch::jit::Module m = build_module(policy);
  std::ostringstream bytes;
  m.save(bytes);
  write_file_atomic(out, bytes.str());
}

void export_onnx(const std::string& checkpoint, const std::string& out) {
  const rl::LoadedPolicy policy = rl::load_policy(checkpoint);
  const torch::jit::Module m = build_module(policy);
  nlohmann::json graph;
  const rl::NetSpec& s = policy.agent->spec();
  graph["history"] = s.history;
  graph["obs_dim"] = s.obs_dim;
  graph["metadata"] = metadata(read_info(m));
  graph["metadata"]["arch"] = s.describe();
  graph["ops"] = graph_json(student_graph(s));
  for (const auto& [name, p] : graph_params(m)) graph["params"][name] = {{"shape", p.shape}, {"data", p.data}};
  const std::string json = out + ".graph.json.tmp", onnx = out + ".tmp";
  write_file_atomic(json, graph.dump());
  const std::string command = std::string("'") + FTQUAD_PYTHON + "' '" + FTQUAD_SCRIPT_DIR + "/export_onnx.py' '" +
                              json + "' '" + onnx + "' 2>&1";
  std::string output;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buf[512];
    while (size_t n = fread(buf, 1, sizeof buf, pipe)) output.append(buf, n);
    const int status = pclose(pipe);
    std::filesystem::remove(json);
    if (status != 0) {
      std::filesystem::remove(onnx);
      throw InputError("ONNX export failed (it needs Debian's python3-onnx; scripts/setup.sh installs it): " + output);
    }
  }
  std::filesystem::rename(onnx, out);
}

ExportedPolicy::ExportedPolicy(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("policy '" + path + "' does not exist");
  const std::vector<uint64_t> tensor_records = rl::check_archive(path);
  try {
    module_ = torch::jit::load(path);
  } catch (const std::exception&) {  // c10::Error, or TorchScript's parser on damaged code (jit::ErrorReport)
    throw InputError("cannot read '" + path + "' as a TorchScript module (export one with `ftquad export`)");
  }
  rl::check_tensors(module_._ivalue(), tensor_records, path);
  try {
    if (!module_.hasattr("format") || module_.attr("format").toStringRef() != kFormat)
      throw InputError("'" + path + "' is a TorchScript module but not an ftquad policy export (" + kFormat + ")");
    info_ = read_info(module_);
  } catch (const c10::Error& e) {
    throw InputError("'" + path + "' lacks deployment data: " + e.what_without_backtrace());
  }
  module_.eval();
  const std::string what = "'" + path + "'";
  if (!module_.hasattr("graph"))
    throw InputError(what +
                     " is an export of an earlier ftquad, without its graph: export it again with `ftquad export`");
  nlohmann::json graph;
  try {
    graph = nlohmann::json::parse(module_.attr("graph").toStringRef());
  } catch (const nlohmann::json::exception&) {
    throw InputError(what + ": its graph attribute is not JSON");
  }
  runtime_ = std::make_unique<PolicyRuntime>(graph_from_json(graph, what), graph_params(module_), info_.history,
                                             info_.obs_dim(), what);
  // The graph and the TorchScript forward are written from one description; an export whose
  // two disagree on a probe was edited or damaged. The probe also pays the JIT's first-call
  // profiling (tens of ms) here rather than in the first control ticks. It is a fixed
  // pattern of values in [-2, 2], so that loading leaves LibTorch's random state alone.
  const auto probe = 2 * torch::sin(0.37 * torch::arange(3 * info_.history * info_.obs_dim(), torch::kFloat32) + 0.5)
                             .view({3, info_.history, info_.obs_dim()});
  torch::Tensor expected;
  try {
    torch::InferenceMode guard;
    for (int k = 0; k < 3; ++k) expected = forward(probe);
  } catch (const c10::Error& e) {
    throw InputError(what + " does not run on a history of its own size: " + e.what_without_backtrace());
  }
  std::vector<float> action(kNumJoints);
  for (int64_t b = 0; b < probe.size(0); ++b) {
    const auto one = probe[b].contiguous();
    act(one.data_ptr<float>(), action.data());
    for (int j = 0; j < kNumJoints; ++j)
      if (!(std::abs(action[j] - expected[b][j].item<float>()) <= 1e-4f))
        throw InputError(what + ": its graph and its TorchScript forward give different actions");
  }
}

ExportedPolicy::~ExportedPolicy() = default;

torch::Tensor ExportedPolicy::forward(const torch::Tensor& history) { return module_.forward({history}).toTensor(); }

void ExportedPolicy::act(const float* history, float* action) { runtime_->act(history, action); }

}  // namespace ftquad::deploy
