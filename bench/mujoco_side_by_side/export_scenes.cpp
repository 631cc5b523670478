// Writes one terrain's scene as ftquad builds it, for step_bench.c to load under any MuJoCo:
//   OUT/scene.xml  the scene file as Scene writes it (it includes OUT/robot.xml, the robot as
//                  MuJoCo saved it); its heightfield has no elevations in it: Scene writes
//                  them into the model after loading, and so does step_bench.c;
//   OUT/scene.bin  timestep, the heightfield's elevations, the motors of the 12 joints, and
//                  segments: a start state of a robot in motion, the torques the env applied
//                  over the next L control steps, and the qpos this build's MuJoCo (Debian's
//                  2.2.2) reaches after each of those steps when the torques are replayed with
//                  bare mj_step from that state (the reference the other version is held to).
// The segments come as `ftquad bench env` makes its replays (physics_bench.cpp): a VecEnv of
// FailureEnvs (configs/env/failure.yaml) on this terrain, stepped with uniform random actions
// in [-1, 1] (falls, resets and joint locks included), each env's state copied, the torques
// of each control step's last substep recorded and replayed for all `decimation` substeps on
// the scene's own (unrandomised) model.
//
// Usage: export_scenes TERRAIN OUT_DIR [ENVS ROUNDS STEPS]   (defaults 64 4 50)
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/common/rng.h"
#include "ftquad/env/scene.h"
#include "ftquad/env/vec_env.h"

using namespace ftquad;

namespace {

void put(FILE* f, const void* p, size_t bytes) {
  if (fwrite(p, 1, bytes, f) != bytes) throw std::runtime_error("short write");
}
template <class T>
void put1(FILE* f, T v) {
  put(f, &v, sizeof(v));
}

// The state step_bench.c sets; everything else starts from mj_resetData.
struct State {
  double time;
  std::vector<double> qpos, qvel, act, qacc_warmstart;
};

State grab(const mjModel* m, const mjData* d) {
  State s;
  s.time = d->time;
  s.qpos.assign(d->qpos, d->qpos + m->nq);
  s.qvel.assign(d->qvel, d->qvel + m->nv);
  s.act.assign(d->act, d->act + m->na);
  s.qacc_warmstart.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
  return s;
}

void apply(const mjModel* m, mjData* d, const State& s) {
  mj_resetData(m, d);
  d->time = s.time;
  std::memcpy(d->qpos, s.qpos.data(), sizeof(double) * m->nq);
  std::memcpy(d->qvel, s.qvel.data(), sizeof(double) * m->nv);
  if (m->na) std::memcpy(d->act, s.act.data(), sizeof(double) * m->na);
  std::memcpy(d->qacc_warmstart, s.qacc_warmstart.data(), sizeof(double) * m->nv);
}

// OUT/robot.xml and OUT/scene.xml: the scene file as Scene writes it (scene_file).
bool write_scene_xml(const std::string& robot_model, const Terrain& terrain, const std::filesystem::path& out) {
  char error[1024] = "";
  mjModel* bare = mj_loadXML(robot_model.c_str(), nullptr, error, sizeof(error));
  if (!bare || !mj_saveLastXML((out / "robot.xml").c_str(), bare, error, sizeof(error))) {
    std::cerr << "robot model '" << robot_model << "': " << error << "\n";
    return false;
  }
  mj_deleteModel(bare);
  std::ofstream((out / "scene.xml").string()) << scene_file(terrain).xml;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: export_scenes TERRAIN OUT_DIR [ENVS ROUNDS STEPS]\n";
    return 2;
  }
  const std::string terrain = argv[1];
  const std::filesystem::path out = argv[2];
  const int envs = argc > 3 ? std::stoi(argv[3]) : 64;
  const int rounds = argc > 4 ? std::stoi(argv[4]) : 4;
  const int steps = argc > 5 ? std::stoi(argv[5]) : 50;
  std::filesystem::create_directories(out);

  Config cfg = Config::load(Config::config_dir() + "/env/failure.yaml");
  cfg.set("terrain.types", YAML::Node(std::vector<std::string>{terrain}));
  VecEnv env(EnvSpec::from_config(cfg), envs, 1, 1);
  const mjModel* m = env.scene().model();
  const RobotIndex& robot = env.scene().robot();
  const int decimation = env.spec().task.decimation;

  // The scene file as Scene writes it, checked below to give bit-identical trajectories to
  // Scene's own model (Scene also drops a robot's missing visual meshes, which this does not).
  if (!write_scene_xml(env.spec().robot.model, env.terrain(), out)) return 1;

  // Actions as bench_env draws them: 64 frames of uniform [-1, 1], cycled; 50 steps of warm-up.
  const size_t frame = static_cast<size_t>(envs) * kNumJoints;
  constexpr int kActionFrames = 64;
  std::vector<float> actions(kActionFrames * frame);
  Rng rng(1, 999);
  for (auto& a : actions) a = static_cast<float>(rng.uniform(-1, 1));
  long k = 0;
  auto step_env = [&] { env.step(actions.data() + (k++ % kActionFrames) * frame); };
  for (int w = 0; w < 50; ++w) step_env();

  std::vector<State> starts;
  std::vector<std::vector<float>> torques;  // per segment, [steps, 12]
  for (int r = 0; r < rounds; ++r) {
    const size_t first = starts.size();
    for (int i = 0; i < envs; ++i) {
      starts.push_back(grab(m, env.data(i)));
      torques.emplace_back();
    }
    for (int s = 0; s < steps; ++s) {
      step_env();
      for (int i = 0; i < envs; ++i)
        torques[first + i].insert(torques[first + i].end(), env.torques() + i * kNumJoints,
                                  env.torques() + (i + 1) * kNumJoints);
    }
  }

  FILE* f = fopen((out / "scene.bin").c_str(), "wb");
  if (!f) {
    std::cerr << "cannot write " << (out / "scene.bin") << "\n";
    return 1;
  }
  const int32_t segments = static_cast<int32_t>(starts.size());
  put(f, "FTQS", 4);
  put1<int32_t>(f, 1);  // format version
  put1<int32_t>(f, m->nq);
  put1<int32_t>(f, m->nv);
  put1<int32_t>(f, m->na);
  put1<int32_t>(f, m->nu);
  put1<int32_t>(f, segments);
  put1<int32_t>(f, steps);
  put1<int32_t>(f, decimation);
  put1<int32_t>(f, m->nhfield ? m->hfield_nrow[0] * m->hfield_ncol[0] : 0);
  put1<int32_t>(f, robot.root_qpos);
  put1<double>(f, m->opt.timestep);
  for (int j = 0; j < kNumJoints; ++j) {
    if (robot.actuator[j] < 0) {
      std::cerr << "joint " << j << " has no motor; step_bench.c writes torques to ctrl only\n";
      return 1;
    }
    put1<int32_t>(f, robot.actuator[j]);
  }
  if (m->nhfield) put(f, m->hfield_data + m->hfield_adr[0], sizeof(float) * m->hfield_nrow[0] * m->hfield_ncol[0]);

  // Reference: the torques replayed with bare mj_step on a copy of the scene's model; the
  // same replay on OUT/scene.xml loaded afresh must give the same numbers to the bit.
  ModelPtr model = env.scene().copy_model();
  char error[1024] = "";
  ModelPtr reloaded(mj_loadXML((out / "scene.xml").c_str(), nullptr, error, sizeof(error)));
  if (!reloaded) {
    std::cerr << "cannot load the written scene: " << error << "\n";
    return 1;
  }
  reloaded->opt.timestep = m->opt.timestep;
  if (m->nhfield) std::memcpy(reloaded->hfield_data, m->hfield_data, sizeof(float) * m->nhfielddata);
  DataPtr d(mj_makeData(model.get())), d2(mj_makeData(reloaded.get()));
  std::vector<double> ref(static_cast<size_t>(steps) * m->nq);
  long contacts = 0, mismatches = 0;
  for (int s = 0; s < segments; ++s) {
    const State& st = starts[s];
    put1<double>(f, st.time);
    put(f, st.qpos.data(), sizeof(double) * m->nq);
    put(f, st.qvel.data(), sizeof(double) * m->nv);
    if (m->na) put(f, st.act.data(), sizeof(double) * m->na);
    put(f, st.qacc_warmstart.data(), sizeof(double) * m->nv);
    put(f, torques[s].data(), sizeof(float) * steps * kNumJoints);
    apply(model.get(), d.get(), st);
    apply(reloaded.get(), d2.get(), st);
    for (int c = 0; c < steps; ++c) {
      for (int j = 0; j < kNumJoints; ++j) {
        robot.set_torque(d.get(), j, torques[s][c * kNumJoints + j]);
        robot.set_torque(d2.get(), j, torques[s][c * kNumJoints + j]);
      }
      for (int sub = 0; sub < decimation; ++sub) {
        mj_step(model.get(), d.get());
        mj_step(reloaded.get(), d2.get());
        contacts += d->ncon;
      }
      std::memcpy(ref.data() + static_cast<size_t>(c) * m->nq, d->qpos, sizeof(double) * m->nq);
      if (std::memcmp(d->qpos, d2->qpos, sizeof(double) * m->nq) != 0) ++mismatches;
    }
    put(f, ref.data(), sizeof(double) * ref.size());
  }
  fclose(f);
  std::cout << "{\"terrain\": \"" << terrain << "\", \"mujoco\": \"" << mj_versionString()
            << "\", \"segments\": " << segments << ", \"control_steps\": " << steps
            << ", \"decimation\": " << decimation << ", \"timestep\": " << m->opt.timestep
            << ", \"nhfielddata\": " << m->nhfielddata << ", \"mean_contacts\": "
            << static_cast<double>(contacts) / (static_cast<double>(segments) * steps * decimation)
            << ", \"written_scene_mismatched_steps\": " << mismatches << "}\n";
  if (mismatches) std::cerr << "the written scene does not step as Scene's model does\n";
  return mismatches ? 1 : 0;
}
