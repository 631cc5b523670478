#include "ftquad/env/physics_bench.h"

#include <algorithm>
#include <chrono>

namespace ftquad {
namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

mjtNum now_us() { return now() * 1e6; }

// MuJoCo's timers by the stage names of the breakdown (mjTIMER_* in mjdata.h).
const std::vector<std::pair<mjtTimer, const char*>> kStages = {
    {mjTIMER_STEP, "step"},
    {mjTIMER_POS_KINEMATICS, "kinematics"},
    {mjTIMER_POS_INERTIA, "inertia"},
    {mjTIMER_POS_COLLISION, "collision"},
    {mjTIMER_POS_MAKE, "make_constraints"},
    {mjTIMER_POS_PROJECT, "project_constraints"},
    {mjTIMER_VELOCITY, "velocity"},
    {mjTIMER_ACTUATION, "actuation"},
#if mjVERSION_HEADER >= 300  // MuJoCo 3 and 4 time the integrator instead of the acceleration
    {mjTIMER_ADVANCE, "advance"},
#else
    {mjTIMER_ACCELERATION, "acceleration"},
#endif
    {mjTIMER_CONSTRAINT, "constraint_solver"},
};

// The constraint solver's iterations in the last step (MuJoCo 3 and 4 count them per island).
int solver_iterations(const mjData* d) {
#if mjVERSION_HEADER >= 300
  int n = 0;
  for (int i = 0; i < std::max(1, d->nisland); ++i) n += d->solver_niter[i];
  return n;
#else
  return d->solver_iter;
#endif
}

// What a robot geom touching the ground is for: feet (contacts), thighs and calves (the
// collision term), the trunk (termination), the rest (hips).
const char* ground_pair(const RobotIndex& r, int robot_geom) {
  if (r.geom_foot[robot_geom] >= 0) return "foot-ground";
  if (r.geom_role[robot_geom] & kRoleCollision) return "thigh_calf-ground";
  if (r.geom_role[robot_geom] & kRoleTerminate) return "trunk-ground";
  return "other-ground";
}

// Replays `steps` control steps of `torques` from the states in `start`, one env after
// another with MuJoCo's timers on, and sums each terrain type's figures.
std::vector<PhysicsBreakdown> breakdown(const VecEnv& env, const std::vector<DataPtr>& start,
                                        const std::vector<float>& torques, long steps) {
  const int n = env.num_envs(), decimation = env.spec().task.decimation;
  const mjModel* m = env.scene().model();
  const RobotIndex& robot = env.scene().robot();
  const auto& types = env.spec().terrain.types;
  std::vector<PhysicsBreakdown> out(types.size());
  for (size_t c = 0; c < types.size(); ++c) out[c].terrain = tile_type_name(types[c]);
  const mjfTime saved = mjcb_time;
  mjcb_time = now_us;  // MuJoCo times its stages only with a clock installed
  DataPtr d(mj_makeData(m));
  for (int i = 0; i < n; ++i) {
    PhysicsBreakdown& b = out[static_cast<size_t>(env.tile(i)[1])];
    mj_copyData(d.get(), m, start[static_cast<size_t>(i)].get());
    for (auto& t : d->timer) t = {0, 0};
    for (long s = 0; s < steps; ++s) {
      for (int j = 0; j < kNumJoints; ++j) robot.set_torque(d.get(), j, torques[(s * n + i) * kNumJoints + j]);
      for (int sub = 0; sub < decimation; ++sub) {
        mj_step(m, d.get());
        b.contacts += d->ncon;
        b.constraints += d->nefc;
        b.solver_iterations += solver_iterations(d.get());
        for (int c = 0; c < d->ncon; ++c) {
          const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
          const bool ground1 = robot.geom_role[g1] & kRoleGround;
          b.contacts_by_pair[ground1 ? ground_pair(robot, g2) : ground_pair(robot, g1)] += 1;
        }
      }
    }
    b.steps += steps * decimation;
    for (const auto& [timer, name] : kStages) b.us_per_step[name] += d->timer[timer].duration;
  }
  mjcb_time = saved;
  for (auto& b : out) {
    const double k = b.steps > 0 ? 1.0 / b.steps : 0;
    for (auto& [name, us] : b.us_per_step) us *= k;
    for (auto& [pair, count] : b.contacts_by_pair) count *= k;
    b.contacts *= k, b.constraints *= k, b.solver_iterations *= k;
  }
  return out;
}

}  // namespace

EnvBenchResult bench_env(VecEnv& env, int threads, double seconds, unsigned long seed) {
  const int n = env.num_envs();
  const int decimation = env.spec().task.decimation;
  const RobotIndex& robot = env.scene().robot();
  const size_t frame_size = static_cast<size_t>(n) * kNumJoints;
  constexpr int kActionFrames = 64;
  std::vector<float> actions(kActionFrames * frame_size);
  Rng rng(seed, 999);
  for (auto& a : actions) a = static_cast<float>(rng.uniform(-1, 1));
  long k = 0;
  auto step_env = [&] { env.step(actions.data() + (k++ % kActionFrames) * frame_size); };
  for (int w = 0; w < 50; ++w) step_env();  // warm-up: robots in motion

  ThreadPool pool(threads);
  std::vector<ModelPtr> models;
  for (int w = 0; w < threads; ++w) models.push_back(env.scene().copy_model());
  std::vector<DataPtr> raw;
  for (int i = 0; i < n; ++i) raw.emplace_back(mj_makeData(env.scene().model()));
  std::vector<float> torques;
  std::vector<DataPtr> start_of_last_round;
  for (int i = 0; i < n; ++i) start_of_last_round.emplace_back(mj_makeData(env.scene().model()));

  // Each round: copy the envs' states, step the env for a slice of time while recording
  // the torques it applied, then replay those torques with bare mj_step from the copies.
  // Both sides then simulate the same motions; only the env's own work differs.
  constexpr int kRounds = 6;
  const double slice = seconds / (2 * kRounds);
  double env_time = 0, raw_time = 0;
  long env_steps = 0, raw_steps = 0;
  for (int round = 0; round < kRounds; ++round) {
    for (int i = 0; i < n; ++i) mj_copyData(raw[i].get(), env.scene().model(), env.data(i));
    if (round + 1 == kRounds)
      for (int i = 0; i < n; ++i) mj_copyData(start_of_last_round[i].get(), env.scene().model(), env.data(i));
    torques.clear();
    const double start = now();
    long steps = 0;
    while (now() - start < slice) {
      const double t0 = now();
      step_env();
      env_time += now() - t0;
      torques.insert(torques.end(), env.torques(), env.torques() + frame_size);
      ++steps;
    }
    env_steps += steps;

    const double t0 = now();
    for (long s = 0; s < steps; ++s) {
      const float* tau = torques.data() + s * frame_size;
      pool.parallel_for(n, [&](int begin, int end, int worker) {
        for (int i = begin; i < end; ++i) {
          mjData* d = raw[i].get();
          for (int j = 0; j < kNumJoints; ++j) robot.set_torque(d, j, tau[i * kNumJoints + j]);
          for (int sub = 0; sub < decimation; ++sub) mj_step(models[worker].get(), d);
        }
      });
    }
    raw_time += now() - t0;
    raw_steps += steps;
  }
  EnvBenchResult r;
  // The last round again, from its start, for where the time went.
  r.breakdown = breakdown(env, start_of_last_round, torques, static_cast<long>(torques.size() / frame_size));
  r.env_steps_per_s = env_steps * n / env_time;
  r.raw_physics_steps_per_s = raw_steps * n * decimation / raw_time;
  r.decimation = decimation;
  r.threads = threads;
  r.envs = n;
  return r;
}

}  // namespace ftquad
