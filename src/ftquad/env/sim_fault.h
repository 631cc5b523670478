#pragma once
// Ways a physics step can go wrong. Any of them ends the env's episode like a fall (the state
// can no longer be trusted: MuJoCo resets a bad qpos, qvel or qacc to the model's rest pose by
// itself, and a full contact list drops contacts) and is counted by cause, so that training
// and evaluation go on and a run says how often its simulation misbehaved.
#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <optional>

namespace ftquad {

enum class SimFault : int {
  kNonFiniteAction,  // the learner's action (never reaches the physics)
  kNonFiniteState,   // qpos or qvel not finite after the step
  kBadState,         // MuJoCo found a bad qpos, qvel, qacc or ctrl and reset the state
  kSingularInertia,  // MuJoCo's mjWARN_INERTIA
  kContactsFull,     // more contacts than the scene's nconmax: some were dropped
  kConstraintsFull,  // more constraint rows than njmax: some were dropped
  kMujocoError,      // mju_error (e.g. its stack overflowed), caught instead of exiting
  kCount
};
constexpr int kNumSimFaults = static_cast<int>(SimFault::kCount);
const char* sim_fault_name(SimFault f);

using SimFaultCounts = std::array<int64_t, kNumSimFaults>;

// MuJoCo's process-wide handlers, installed once by the first Scene (so for every user of
// the library, the CLI and the Python module alike): errors become catchable by guarded()
// in every thread (one outside guarded() still ends the process, with MuJoCo's message), and
// warnings are read per env from mjData (step_fault) instead of printed.
void install_mujoco_handlers();

// Runs fn (mj_step, mj_forward) with mju_error caught: false where it was raised, and d is
// then inconsistent until mj_resetData.
bool guarded(void (*fn)(const mjModel*, mjData*), const mjModel* m, mjData* d);

// Clears d's warning counters, so that the next step's own can be read.
void clear_warnings(mjData* d);
// What went wrong in the step just taken (`completed`: guarded() returned true), if anything.
std::optional<SimFault> step_fault(const mjModel* m, const mjData* d, bool completed);

}  // namespace ftquad
