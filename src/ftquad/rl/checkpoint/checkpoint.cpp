#include "ftquad/rl/checkpoint/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/env/env_config.h"
#include "ftquad/rl/algorithm/method.h"
#include "ftquad/rl/checkpoint/archive_check.h"

namespace ftquad::rl {

namespace {

const char* kCheckpointFormat = "ftquad-checkpoint-1";
const char* kPolicyFormat = "ftquad-policy-1";

// What the deployable policy needs: the student's phi or the teacher's mu, and pi.
std::vector<std::string> deploy_parts(bool student) {
  if (student) return {"obs_norm", "phi", "pi"};
  return {"obs_norm", "priv_norm", "mu", "pi"};
}

std::string read_string(torch::serialize::InputArchive& a, const std::string& key, const std::string& path) {
  c10::IValue v;
  if (!a.try_read(key, v) || !v.isString())
    throw InputError("'" + path + "' is not an ftquad checkpoint or policy (no " + key + ")");
  return v.toStringRef();
}

void open(torch::serialize::InputArchive& a, const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError("checkpoint '" + path + "' does not exist");
  const std::vector<uint64_t> tensor_records = check_archive(path);
  try {
    a.load_from(path);
  } catch (const c10::Error& e) {
    throw InputError("cannot read '" + path + "' (truncated or not a LibTorch archive): " + e.what_without_backtrace());
  } catch (const std::exception& e) {  // a damaged archive's code fails TorchScript's parser (jit::ErrorReport)
    const std::string what = e.what();
    throw InputError("cannot read '" + path + "' (a damaged LibTorch archive): " + what.substr(0, what.find('\n')));
  }
  check_tensors(a, tensor_records, path);
}

// Keys added since files first stored their config, each with the value under which a
// config without it was trained: such a file is read with that value, so an older policy
// is measured on the reward it learned (reward.overspeed_slope's default, 1, came later), and
// on the collider it learned on (2.2.2's libccd: env.nativeccd false).
const std::pair<const char*, const char*> kAddedKeys[] = {
    {"reward.overspeed_slope", "0"},          {"obs.angular_velocity", "false"},
    {"reward.scales.joint_limits", "0"},      {"reward.soft_joint_limit", "0.9"},
    {"train.jt.criterion.return_share", "0"}, {"terrain.height_map", "sampled"},
    {"train.ss.rollouts", "student"},         {"env.nativeccd", "false"},
    {"ppo.phi_max_grad_norm", "0"},           {"ppo.kl_stop", "0"},
    {"train.jt.regularization.weight", "0"},  {"train.jt.regularization.ramp_end_fraction", "0.5"},
    {"train.jt.dagger_every", "0"},           {"train.jt.teacher", "''"}};

bool has_key(const YAML::Node& root, const std::string& dotted) {
  YAML::Node node;
  node.reset(root);  // a handle to walk with (Node's operator= would write through)
  std::stringstream parts(dotted);
  for (std::string part; std::getline(parts, part, '.');) {
    if (!node.IsMap()) return false;
    const YAML::Node child = static_cast<const YAML::Node&>(node)[part];  // const: looks, never adds
    if (!child) return false;
    node.reset(child);
  }
  return true;
}

// The file's training config.
Config read_config(torch::serialize::InputArchive& a, const std::string& path) {
  const std::string text = read_string(a, "config", path);
  Config cfg = Config::parse(text, "the config stored in '" + path + "'");
  const YAML::Node stored = YAML::Load(text);  // parsed above: it loads
  for (const auto& [key, before] : kAddedKeys)
    if (!has_key(stored, key)) cfg.set(std::string(key) + "=" + before);
  return cfg;
}

// The architecture the file's config builds, checked against the line stored beside the weights.
NetSpec spec_of(torch::serialize::InputArchive& a, const std::string& path, Config& cfg) {
  cfg = read_config(a, path);
  const NetSpec spec = NetSpec::from_config(cfg, EnvSpec::from_config(cfg));
  const std::string stored = read_string(a, "arch", path);
  if (stored != spec.describe())
    throw InputError("'" + path + "' holds networks (" + stored + ") that its config does not build (" +
                     spec.describe() + ")");
  return spec;
}

void save_atomic(torch::serialize::OutputArchive& a, const std::string& path) {
  const std::string tmp = path + ".tmp";
  a.save_to(tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

void write_meta(torch::serialize::OutputArchive& a, const char* format, Agent agent, const std::string& config_yaml,
                const std::string& mujoco) {
  a.write("format", c10::IValue(std::string(format)));
  a.write("mujoco", c10::IValue(mujoco));
  a.write("arch", c10::IValue(agent->spec().describe()));
  a.write("config", c10::IValue(config_yaml));
}

void save_optimizer(torch::serialize::OutputArchive& a, const std::string& key, torch::optim::Adam& opt) {
  torch::serialize::OutputArchive sub;
  opt.save(sub);
  a.write(key, sub);
}

void load_optimizer(torch::serialize::InputArchive& a, const std::string& key, torch::optim::Adam& opt) {
  torch::serialize::InputArchive sub;
  a.read(key, sub);
  opt.load(sub);
}

int64_t read_int(torch::serialize::InputArchive& a, const std::string& key) {
  torch::Tensor t;
  a.read(key, t);
  return t.item<int64_t>();
}

double read_double(torch::serialize::InputArchive& a, const std::string& key) {
  torch::Tensor t;
  a.read(key, t);
  return t.item<double>();
}

// The MuJoCo the file was trained under; a file from another version than this build's is
// said once a process, in one line: it loads, but its figures here are not its figures there.
std::string trained_mujoco(torch::serialize::InputArchive& a, const std::string& path) {
  c10::IValue v;
  const std::string version = a.try_read("mujoco", v) && v.isString() ? v.toStringRef() : kMujocoUnrecorded;
  static std::mutex mutex;
  static std::set<std::string> said;
  const std::lock_guard<std::mutex> lock(mutex);
  if (version != mujoco_version() && said.insert(path).second)
    std::cerr << "note: '" << path << "' was trained under MuJoCo " << version << "; this ftquad runs MuJoCo "
              << mujoco_version() << "\n";
  return version;
}

// Checkpoints written before the curriculum was saved hold none: those runs start at level 0.
std::vector<int> read_terrain_levels(torch::serialize::InputArchive& a) {
  torch::Tensor t;
  if (!a.try_read("state/terrain_levels", t)) return {};
  const auto v = t.to(torch::kInt64).contiguous();
  return std::vector<int>(v.data_ptr<int64_t>(), v.data_ptr<int64_t>() + v.numel());
}

}  // namespace

void save_checkpoint(const std::string& path, Agent agent, torch::optim::Adam& optimizer,
                     torch::optim::Adam& adaptor_optimizer, const TrainState& s, const std::string& config_yaml) {
  torch::serialize::OutputArchive a;
  write_meta(a, kCheckpointFormat, agent, config_yaml, s.mujoco.empty() ? mujoco_version() : s.mujoco);
  agent->save_parts(a, AgentImpl::all_parts());
  save_optimizer(a, "optimizer", optimizer);
  save_optimizer(a, "adaptor_optimizer", adaptor_optimizer);
  a.write("state/iteration", torch::tensor(s.iteration, torch::kInt64));
  a.write("state/frames", torch::tensor(s.frames, torch::kInt64));
  a.write("state/wall_s", torch::tensor(s.wall_s, torch::kFloat64));
  a.write("state/learning_rate", torch::tensor(s.learning_rate, torch::kFloat64));
  a.write("state/schedule_held", torch::tensor(static_cast<int64_t>(s.schedule_held), torch::kInt64));
  a.write("state/schedule_ramp", torch::tensor(static_cast<int64_t>(s.schedule_ramp), torch::kInt64));
  a.write("state/schedule_ramp_start", torch::tensor(s.schedule_ramp_start, torch::kInt64));
  a.write("state/curriculum_frames", torch::tensor(s.curriculum_frames, torch::kInt64));
  a.write("state/rng", s.rng);
  a.write("state/terrain_levels",
          torch::tensor(std::vector<int64_t>(s.terrain_levels.begin(), s.terrain_levels.end()), torch::kInt64));
  save_atomic(a, path);
}

TrainState load_checkpoint(const std::string& path, Agent& agent, torch::optim::Adam& optimizer,
                           torch::optim::Adam& adaptor_optimizer) {
  torch::serialize::InputArchive a;
  open(a, path);
  if (read_string(a, "format", path) != kCheckpointFormat)
    throw InputError("'" + path + "' is not a training checkpoint");
  if (read_string(a, "arch", path) != agent->spec().describe())
    throw InputError("checkpoint '" + path + "' holds networks (" + read_string(a, "arch", path) +
                     ") unlike the config's (" + agent->spec().describe() + ")");
  TrainState s;
  s.mujoco = trained_mujoco(a, path);
  try {
    agent->load_parts(a, AgentImpl::all_parts());
    load_optimizer(a, "optimizer", optimizer);
    load_optimizer(a, "adaptor_optimizer", adaptor_optimizer);
    s.iteration = read_int(a, "state/iteration");
    s.frames = read_int(a, "state/frames");
    s.wall_s = read_double(a, "state/wall_s");
    s.learning_rate = read_double(a, "state/learning_rate");
    s.schedule_held = static_cast<int>(read_int(a, "state/schedule_held"));
    s.schedule_ramp = static_cast<int>(read_int(a, "state/schedule_ramp"));
    s.schedule_ramp_start = read_int(a, "state/schedule_ramp_start");
    a.read("state/rng", s.rng);
  } catch (const c10::Error& e) {
    throw InputError("checkpoint '" + path + "' is incomplete: " + e.what_without_backtrace());
  }
  s.terrain_levels = read_terrain_levels(a);
  torch::Tensor curriculum_frames;
  if (a.try_read("state/curriculum_frames", curriculum_frames)) s.curriculum_frames = curriculum_frames.item<int64_t>();
  return s;
}

TrainState load_teacher(const std::string& path, Agent& agent, torch::optim::Adam* optimizer) {
  torch::serialize::InputArchive a;
  open(a, path);
  if (read_string(a, "format", path) != kCheckpointFormat)
    throw InputError("'" + path + "' is not a training checkpoint");
  const Config cfg = read_config(a, path);
  if (method_of(cfg) != Method::kTeacher) throw InputError("'" + path + "' is not a teacher's ([T]) checkpoint");
  TrainState s;
  s.mujoco = trained_mujoco(a, path);
  try {
    agent->load_parts(a, {"obs_norm", "priv_norm", "mu", "pi", "critic", "log_std"});
    if (optimizer) load_optimizer(a, "optimizer", *optimizer);
    s.iteration = read_int(a, "state/iteration");
    s.frames = read_int(a, "state/frames");
    s.wall_s = read_double(a, "state/wall_s");
    s.learning_rate = read_double(a, "state/learning_rate");
  } catch (const c10::Error& e) {
    throw InputError("teacher checkpoint '" + path +
                     "' does not fit this run's networks: " + e.what_without_backtrace());
  }
  s.terrain_levels = read_terrain_levels(a);  // phase 2 starts where the teacher's curriculum was
  return s;
}

void save_policy(const std::string& path, Agent agent, bool student, const std::string& config_yaml) {
  torch::serialize::OutputArchive a;
  write_meta(a, kPolicyFormat, agent, config_yaml, mujoco_version());
  a.write("deploy", c10::IValue(std::string(student ? "student" : "teacher")));
  agent->save_parts(a, deploy_parts(student));
  save_atomic(a, path);
}

Config stored_config(const std::string& path) {
  torch::serialize::InputArchive a;
  open(a, path);
  return read_config(a, path);
}

LoadedPolicy load_policy(const std::string& path) {
  torch::serialize::InputArchive a;
  open(a, path);
  const std::string format = read_string(a, "format", path);
  LoadedPolicy p;
  p.agent = Agent(spec_of(a, path, p.config));
  p.mujoco = trained_mujoco(a, path);
  if (format == kCheckpointFormat) {
    p.student = trains_student(method_of(p.config));
    p.has_teacher = true;
    p.trained_frames = read_int(a, "state/frames");
    p.agent->load_parts(a, AgentImpl::all_parts());
  } else if (format == kPolicyFormat) {
    p.student = read_string(a, "deploy", path) == "student";
    p.has_teacher = !p.student;
    p.agent->load_parts(a, deploy_parts(p.student));
  } else {
    throw InputError("'" + path + "' has unknown format '" + format + "'");
  }
  p.agent->eval();
  return p;
}

}  // namespace ftquad::rl
