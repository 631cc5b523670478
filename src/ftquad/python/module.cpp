// The `ftquad` Python package's C++ part (`ftquad._ftquad`): the vectorised env (BaseEnv or FailureEnv, by its config)
// with gymnasium.vector.VectorEnv's calls and return tuples, written against that interface
// without depending on gymnasium. Every array it returns views the env's own buffers: the
// env's next step shows through it (copy an array to keep a step's values). They stay valid
// as long as they exist (each holds the env's buffers alive); `reset(seed=...)` builds a new
// env, so arrays taken before it keep showing the old one.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>

#include "ftquad/common/config.h"
#include "ftquad/common/error.h"
#include "ftquad/common/thread_pool.h"
#include "ftquad/env/layout.h"
#include "ftquad/env/vec_env.h"

namespace py = pybind11;

namespace ftquad::python {
namespace {

// The env and the buffers derived from its own (terminated = done and not timed out).
struct Core {
  Core(const EnvSpec& spec, int envs, int threads, unsigned long seed)
      : env(spec, envs, threads, seed), terminated(static_cast<size_t>(envs)) {}
  VecEnv env;
  std::vector<uint8_t> terminated;
  std::mutex stepping;  // one step at a time, whichever Python thread calls
};

// A read-only array over `data` (strides in elements; empty: C order) that keeps `core` alive.
py::array view(const std::shared_ptr<Core>& core, const py::dtype& dtype, const void* data,
               std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides = {}) {
  const auto item = dtype.itemsize();
  if (strides.empty()) {
    strides.resize(shape.size());
    py::ssize_t s = 1;
    for (size_t k = shape.size(); k-- > 0;) strides[k] = s, s *= shape[k];
  }
  for (auto& s : strides) s *= item;
  py::capsule owner(new std::shared_ptr<Core>(core), [](void* p) { delete static_cast<std::shared_ptr<Core>*>(p); });
  py::array a(dtype, shape, strides, data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

// JSON is YAML's flow syntax: {"terrain.types": ["flat"]} becomes terrain.types=["flat"].
Config load_config(const std::string& file, const py::object& overrides) {
  Config cfg = file.empty() ? Config() : Config::load(file);
  if (overrides.is_none()) return cfg;
  if (!py::isinstance<py::dict>(overrides)) throw py::type_error("overrides must be a dict of config keys to values");
  const py::object dumps = py::module_::import("json").attr("dumps");
  for (const auto& [key, value] : overrides.cast<py::dict>())
    cfg.set(py::str(key).cast<std::string>() + "=" + dumps(value).cast<std::string>());
  return cfg;
}

class PyVecEnv {
 public:
  PyVecEnv(const std::string& config, const py::object& overrides, int num_envs, int threads, unsigned long seed)
      : spec_(EnvSpec::from_config(load_config(config, overrides))), num_envs_(num_envs), threads_(threads) {
    if (num_envs < 1) throw InputError("num_envs must be at least 1, got " + std::to_string(num_envs));
    if (threads < 0) throw InputError("threads must be 0 (every core) or more, got " + std::to_string(threads));
    build(seed);
  }

  int num_envs() const { return num_envs_; }
  const VecEnv& env() const { return core_->env; }

  py::tuple reset(const py::object& seed, const py::object& /*options*/) {
    if (!seed.is_none()) {
      build(seed.cast<unsigned long>());
    } else {
      std::lock_guard<std::mutex> lock(core_->stepping);
      core_->env.reset();
    }
    return py::make_tuple(obs(), info());
  }

  py::tuple step(const py::array_t<float, py::array::c_style | py::array::forcecast>& actions) {
    const int a = env().action_dim();
    if (actions.ndim() != 2 || actions.shape(0) != num_envs_ || actions.shape(1) != a) {
      std::string got;
      for (py::ssize_t k = 0; k < actions.ndim(); ++k) got += (k ? ", " : "") + std::to_string(actions.shape(k));
      throw InputError("actions must be [" + std::to_string(num_envs_) + ", " + std::to_string(a) +
                       "] (envs x joints), got [" + got + "]");
    }
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(core_->stepping);
      core_->env.step(actions.data());
      for (int i = 0; i < num_envs_; ++i) core_->terminated[i] = env().done()[i] && !env().timeout()[i];
    }
    const py::dtype boolean("bool");
    return py::make_tuple(obs(), view(core_, py::dtype::of<float>(), env().reward(), {num_envs_}),
                          view(core_, boolean, core_->terminated.data(), {num_envs_}),
                          view(core_, boolean, env().timeout(), {num_envs_}), info());
  }

  py::array obs() const { return view(core_, py::dtype::of<float>(), env().obs(), {num_envs_, env().obs_dim()}); }

  // The step's other buffers. history: valid until the next step (the ring moves on).
  py::dict info() const {
    const auto f = py::dtype::of<float>();
    const int p = env().privileged_dim();
    const HistoryView h = env().history();
    py::dict d;
    d["history"] = view(core_, f, h.data, {num_envs_, h.length, h.dim}, {h.env_stride, h.step_stride, 1});
    d["privileged"] = view(core_, f, env().privileged(), {num_envs_, p});
    d["failure_flag"] = view(core_, f, env().privileged() + p - 1, {num_envs_}, {p});
    d["reward_terms"] = view(core_, f, env().reward_terms(), {num_envs_, kNumRewardTerms});
    d["forward_velocity"] = view(core_, f, env().forward_velocity(), {num_envs_});
    d["torques"] = view(core_, f, env().torques(), {num_envs_, env().action_dim()});
    d["episode_return"] = view(core_, f, env().episode_return(), {num_envs_});
    d["episode_length"] = view(core_, py::dtype::of<int>(), env().episode_length(), {num_envs_});
    d["episode_forward_velocity"] = view(core_, f, env().episode_forward_velocity(), {num_envs_});
    return d;
  }

  // Pins env i's failures for its next resets ("JOINT@TIME[:TOL]" each; all empty: back to
  // the config's draw).
  void set_failures(int i, const std::vector<std::string>& locks, const std::vector<std::string>& free_swings,
                    const std::vector<std::string>& softlocks) {
    check_env(i);
    std::vector<FailureEvent> events;
    for (const auto& t : locks) events.push_back(parse_failure_event("locks", t, FailureKind::kLock, spec_.robot));
    for (const auto& t : free_swings)
      events.push_back(parse_failure_event("free_swings", t, FailureKind::kFreeSwing, spec_.robot));
    for (const auto& t : softlocks)
      events.push_back(parse_failure_event("softlocks", t, FailureKind::kSoftLock, spec_.robot));
    std::lock_guard<std::mutex> lock(core_->stepping);
    core_->env.set_failures(i, events);
  }

  void set_tile(int i, int level, int column) {
    check_env(i);
    std::lock_guard<std::mutex> lock(core_->stepping);
    core_->env.set_tile(i, level, column);
  }

  // Env i's failures in its current episode.
  py::list failures(int i) const {
    check_env(i);
    const FailureState& s = env().failures(i);
    py::list out;
    for (int k = 0; k < s.count; ++k) {
      const FailureEvent& e = s.events[k];
      py::dict d;
      d["joint"] = spec_.robot.joints[e.joint];
      d["kind"] = failure_kind_name(e.kind);
      d["time"] = e.time;
      d["tolerance"] = std::abs(e.tolerance);
      d["fired"] = static_cast<bool>(s.active[k]);
      out.append(d);
    }
    return out;
  }

  double episode_time(int i) const {
    check_env(i);
    return env().episode_time(i);
  }

  // The layout `ftquad info` prints, and what a learner's own reward and time limit need.
  py::dict spec() const {
    py::dict d = py::module_::import("json").attr("loads")(describe_env(spec_).dump());
    d["episode_length_s"] = spec_.task.episode_length_s;
    d["action_clip"] = spec_.task.action_clip;
    d["reward_scales"] = spec_.reward.scales;
    d["reward_clip_negative"] = spec_.reward.clip_negative;
    return d;
  }

  // Random first time limits (`ftquad train`'s train.stagger_episodes), so time-outs spread out.
  void stagger_episodes() {
    std::lock_guard<std::mutex> lock(core_->stepping);
    core_->env.stagger_episodes();
  }

 private:
  void build(unsigned long seed) {
    py::gil_scoped_release release;
    core_ = std::make_shared<Core>(spec_, num_envs_, resolve_threads(threads_), seed);
  }
  void check_env(int i) const {
    if (i < 0 || i >= num_envs_)
      throw InputError("env index " + std::to_string(i) + " out of range (0.." + std::to_string(num_envs_ - 1) + ")");
  }

  EnvSpec spec_;
  int num_envs_, threads_;
  std::shared_ptr<Core> core_;
};

}  // namespace
}  // namespace ftquad::python

PYBIND11_MODULE(_ftquad, m) {
  using ftquad::InputError;
  using ftquad::python::PyVecEnv;
  m.doc() = "ftquad's vectorised quadruped env with joint failures (gymnasium.vector.VectorEnv's calls)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());  // the CLI's message, word for word
    }
  });
  m.def("config_dir", &ftquad::Config::config_dir,
        "the folder of defaults.yaml and the presets (env/, train/, robots/)");
  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::string&, const py::object&, int, int, unsigned long>(), py::arg("config") = "",
           py::arg("overrides") = py::none(), py::arg("num_envs") = 1, py::arg("threads") = 1, py::arg("seed") = 1,
           "config: a YAML file (empty: configs/defaults.yaml); overrides: {key: value} as --set")
      .def("reset", &PyVecEnv::reset, py::arg("seed") = py::none(), py::arg("options") = py::none(),
           "every env; -> (obs, info). A seed builds the env anew with it")
      .def("step", &PyVecEnv::step, py::arg("actions"),
           "actions [N, 12] -> (obs, rewards, terminations, truncations, info); envs that ended are reset already")
      .def("set_failures", &PyVecEnv::set_failures, py::arg("env"), py::arg("locks") = std::vector<std::string>{},
           py::arg("free_swings") = std::vector<std::string>{}, py::arg("softlocks") = std::vector<std::string>{},
           "pin env's failures (JOINT@TIME[:TOL]) from its next reset on; none: back to the config's draw")
      .def("set_tile", &PyVecEnv::set_tile, py::arg("env"), py::arg("level"), py::arg("column"),
           "pin env's spawn tile from its next reset on (-1: back to the draw)")
      .def("failures", &PyVecEnv::failures, py::arg("env"), "env's failures in its current episode")
      .def("episode_time", &PyVecEnv::episode_time, py::arg("env"), "seconds into env's current episode")
      .def("spec", &PyVecEnv::spec,
           "dimensions, names and the privileged layout, as `ftquad info`; episode length, action clip, reward scales")
      .def("stagger_episodes", &PyVecEnv::stagger_episodes, "random first time limits for the current episodes")
      .def("close", [](PyVecEnv&) {})
      .def_property_readonly("num_envs", &PyVecEnv::num_envs)
      .def_property_readonly("observations", &PyVecEnv::obs, "[N, 42], the env's buffer");
}
