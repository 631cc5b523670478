#include "ftquad/deploy/policy_export.h"

#include <filesystem>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"
#include "ftquad/env/scene.h"

namespace ftquad::deploy {
namespace {

const char* kFormat = "ftquad-policy-ts-1";

// The observation layout, stored with the module: group names and sizes (env_config.h).
const std::vector<std::string> kObsGroups = {"q_minus_default", "qdot", "gravity_xy", "foot_contacts", "previous_action"};
const std::vector<int64_t> kObsSizes = {kNumJoints, kNumJoints, 2, kNumFeet, kNumJoints};

void add_tensors(torch::jit::Module& m, const std::string& prefix, const torch::nn::Module& net) {
  for (const auto& p : net.named_parameters()) {
    std::string name = prefix + "_" + p.key();
    std::replace(name.begin(), name.end(), '.', '_');
    m.register_parameter(name, p.value().detach().clone(), false);
  }
}

std::string linear(const std::string& x, const std::string& layer) {
  return "torch.linear(" + x + ", self." + layer + "_weight, self." + layer + "_bias)";
}

// TemporalConv's window stack as TorchScript: tap k of output step t reads input step
// t * stride + k * dilation of a [B, T, C] tensor.
std::string windows(const std::string& x, int64_t kernel, int64_t stride, int64_t dilation, int64_t out_length) {
  std::string s = "torch.stack([";
  for (int64_t k = 0; k < kernel; ++k) {
    const int64_t begin = k * dilation, end = begin + (out_length - 1) * stride + 1;
    s += (k ? ", " : "") + x + "[:, " + std::to_string(begin) + ":" + std::to_string(end) + ":" + std::to_string(stride) + "]";
  }
  return s + "], -1).flatten(2)";
}

// phi's forward as TorchScript lines on `x` (normalised history) ending in `z`: CnnAdaptor's,
// and the TCN over whole sequences, which gives TcnAdaptor's numbers and, one history at a
// time, ran faster than its newest-steps-only form (p50 130-141 us against 172-176 us).
std::string adaptor_source(const rl::NetSpec& s) {
  std::ostringstream o;
  o << "        h = torch.elu(" << linear("x", "phi_embed") << ")\n";
  if (s.adaptor == "cnn") {
    int64_t length = s.history;
    for (size_t k = 0; k < s.kernels.size(); ++k) {
      length = (length - s.kernels[k]) / s.strides[k] + 1;
      const std::string layer = "phi_conv" + std::to_string(k) + "_linear";
      o << "        h = torch.elu(" << linear(windows("h", s.kernels[k], s.strides[k], 1, length), layer) << ")\n";
    }
    o << "        z = " << linear("h.flatten(1)", "phi_out") << "\n";
  } else {
    for (size_t b = 0; b < s.dilations.size(); ++b) {
      const int64_t span = (s.tcn_kernel - 1) * s.dilations[b] + 1;
      o << "        y = h\n";
      for (int k = 0; k < 2; ++k) {
        const std::string layer = "phi_conv" + std::to_string(b) + "_" + std::to_string(k) + "_linear";
        o << "        y = torch.constant_pad_nd(y, [0, 0, " << span - 1 << ", 0])\n";
        o << "        y = " << linear(windows("y", s.tcn_kernel, 1, s.dilations[b], s.history), layer) << "\n";
        if (k == 0) o << "        y = torch.elu(y)\n";
      }
      o << "        h = torch.elu(h + y)\n";
    }
    o << "        z = " << linear("h[:, -1]", "phi_out") << "\n";
  }
  return o.str();
}

std::string forward_source(const rl::NetSpec& s) {
  std::ostringstream o;
  o << "def forward(self, history):\n"
    << "        assert history.dim() == 3 and history.size(1) == " << s.history << " and history.size(2) == " << s.obs_dim
    << ", 'history must be [batch, " << s.history << ", " << s.obs_dim << "]'\n";
  if (s.normalize)
    o << "        x = (history - self.obs_mean) / (torch.sqrt(self.obs_var) + 0.01)\n";
  else
    o << "        x = history\n";
  o << adaptor_source(s);
  o << "        a = torch.cat([x[:, -1], z], -1)\n";
  const size_t layers = s.policy.size() + 1;  // Linear at even Sequential indices, ELU between
  for (size_t l = 0; l < layers; ++l) {
    o << "        a = " << linear("a", "pi_" + std::to_string(2 * l)) << "\n";
    if (l + 1 < layers) o << "        a = torch.elu(a)\n";
  }
  o << "        return a\n";
  return o.str();
}

c10::List<double> doubles(const std::array<double, kNumJoints>& v) { return c10::List<double>(std::vector<double>(v.begin(), v.end())); }

std::array<double, kNumJoints> joint_doubles(const torch::jit::Module& m, const std::string& name) {
  const auto list = m.attr(name).toDoubleList();
  if (list.size() != kNumJoints) throw InputError("attribute '" + name + "' does not hold " + std::to_string(kNumJoints) + " values");
  std::array<double, kNumJoints> out{};
  for (int j = 0; j < kNumJoints; ++j) out[j] = list.get(j);
  return out;
}

void add_info(torch::jit::Module& m, const DeployInfo& d) {
  using c10::FloatType;
  using c10::IntType;
  using c10::ListType;
  m.register_attribute("format", c10::StringType::get(), std::string(kFormat));
  m.register_attribute("joint_names", ListType::ofStrings(), c10::List<std::string>(d.joints));
  for (const auto& [name, values] : std::vector<std::pair<std::string, std::array<double, kNumJoints>>>{
           {"default_pose", d.default_pose}, {"kp", d.kp}, {"kd", d.kd}, {"torque_limits", d.torque_limits},
           {"joint_lower", d.joint_lower}, {"joint_upper", d.joint_upper}})
    m.register_attribute(name, ListType::ofFloats(), doubles(values));
  m.register_attribute("action_scale", FloatType::get(), d.action_scale);
  m.register_attribute("action_clip", FloatType::get(), d.action_clip);
  m.register_attribute("control_dt", FloatType::get(), d.control_dt);
  m.register_attribute("history", IntType::get(), static_cast<int64_t>(d.history));
  m.register_attribute("obs_dim", IntType::get(), static_cast<int64_t>(kObsDim));
  m.register_attribute("action_dim", IntType::get(), static_cast<int64_t>(kNumJoints));
  m.register_attribute("max_tilt_deg", FloatType::get(), d.max_tilt_deg);
  m.register_attribute("obs_layout", ListType::ofStrings(), c10::List<std::string>(kObsGroups));
  m.register_attribute("obs_sizes", ListType::ofInts(), c10::List<int64_t>(kObsSizes));
  m.register_attribute("obs_scales", ListType::ofFloats(),
                       c10::List<double>({d.obs.scale_q, d.obs.scale_qdot, d.obs.scale_gravity, 1.0, d.obs.scale_action}));
}

DeployInfo read_info(const torch::jit::Module& m) {
  DeployInfo d;
  for (const auto& name : m.attr("joint_names").toListRef()) d.joints.push_back(name.toStringRef());
  if (d.joints.size() != kNumJoints) throw InputError("attribute 'joint_names' does not hold " + std::to_string(kNumJoints) + " names");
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
  const auto scales = m.attr("obs_scales").toDoubleList();
  if (scales.size() != kObsGroups.size() || m.attr("obs_dim").toInt() != kObsDim || m.attr("action_dim").toInt() != kNumJoints)
    throw InputError("observation or action sizes differ from this build's (" + std::to_string(kObsDim) + ", " +
                     std::to_string(kNumJoints) + ")");
  d.obs.scale_q = scales.get(0);
  d.obs.scale_qdot = scales.get(1);
  d.obs.scale_gravity = scales.get(2);
  d.obs.scale_action = scales.get(4);
  return d;
}

}  // namespace

DeployInfo deploy_info(const Config& config) {
  Config flat = config;  // the joint ranges need the robot compiled; terrain does not matter
  flat.set("terrain.types", YAML::Load("[flat]"));
  const EnvSpec spec = EnvSpec::from_config(flat);
  const Terrain terrain(spec.terrain);
  const Scene scene(spec.robot, terrain, spec.task.physics_dt);
  DeployInfo d;
  d.joints = spec.robot.joints;
  d.default_pose = spec.robot.default_pose;
  d.kp.fill(spec.robot.kp);
  d.kd.fill(spec.robot.kd);
  d.torque_limits = spec.robot.torque_limits;
  d.joint_lower = scene.robot().range_lo;
  d.joint_upper = scene.robot().range_hi;
  d.action_scale = spec.robot.action_scale;
  d.action_clip = spec.task.action_clip;
  d.control_dt = spec.task.control_dt();
  d.history = spec.task.history;
  d.max_tilt_deg = spec.task.max_tilt_deg;
  d.obs = spec.obs;
  return d;
}

torch::jit::Module build_module(const rl::LoadedPolicy& policy) {
  if (!policy.student)
    throw InputError("this is a teacher policy: its encoder mu needs privileged information (terrain, friction, "
                     "velocity) that a robot does not measure; export a student ([JT] or [SS])");
  auto& agent = *policy.agent;
  const rl::NetSpec& s = agent.spec();
  torch::jit::Module m("__torch__.ftquad.Policy");
  if (s.normalize) {
    m.register_buffer("obs_mean", agent.obs_norm->mean.detach().clone());
    m.register_buffer("obs_var", agent.obs_norm->var.detach().clone());
  }
  add_tensors(m, "phi", *agent.phi);
  add_tensors(m, "pi", *agent.pi);
  add_info(m, deploy_info(policy.config));
  m.register_attribute("arch", c10::StringType::get(), s.describe());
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

ExportedPolicy::ExportedPolicy(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("policy '" + path + "' does not exist");
  try {
    module_ = torch::jit::load(path);
  } catch (const c10::Error& e) {
    throw InputError("cannot read '" + path + "' as a TorchScript module (export one with `ftquad export`)");
  }
  try {
    if (!module_.hasattr("format") || module_.attr("format").toStringRef() != kFormat)
      throw InputError("'" + path + "' is a TorchScript module but not an ftquad policy export (" + kFormat + ")");
    info_ = read_info(module_);
  } catch (const c10::Error& e) {
    throw InputError("'" + path + "' lacks deployment data: " + e.what_without_backtrace());
  }
  module_.eval();
  // The JIT profiles and optimises the graph on its first calls (tens of ms): pay for that
  // here rather than in the first control ticks.
  std::vector<float> history(static_cast<size_t>(info_.history) * kObsDim), action(kNumJoints);
  for (int k = 0; k < 5; ++k) act(history.data(), action.data());
}

torch::Tensor ExportedPolicy::forward(const torch::Tensor& history) {
  return module_.forward({history}).toTensor();
}

void ExportedPolicy::act(const float* history, float* action) {
  torch::InferenceMode guard;
  const auto in = torch::from_blob(const_cast<float*>(history), {1, info_.history, kObsDim}, torch::kFloat32);
  const auto out = forward(in).contiguous();
  std::copy(out.data_ptr<float>(), out.data_ptr<float>() + kNumJoints, action);
}

}  // namespace ftquad::deploy
