#include "ftquad/env/sim_fault.h"

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <mutex>

namespace ftquad {
namespace {

thread_local std::jmp_buf* t_on_error = nullptr;

// mju_error must not return (MuJoCo would go on with a broken state): jump back into
// guarded(), whose frames up to mj_step are C and own nothing to destroy.
void on_mujoco_error(const char* message) {
  if (t_on_error) std::longjmp(*t_on_error, 1);
  std::fprintf(stderr, "ftquad: MuJoCo error: %s\n", message);
  std::exit(1);
}

// MuJoCo's warnings also land in mjData::warning, per env, where step_fault() reads them.
void quiet_warning(const char*) {}

}  // namespace

const char* sim_fault_name(SimFault f) {
  switch (f) {
    case SimFault::kNonFiniteAction:
      return "non_finite_action";
    case SimFault::kNonFiniteState:
      return "non_finite_state";
    case SimFault::kBadState:
      return "bad_state_reset_by_mujoco";
    case SimFault::kSingularInertia:
      return "singular_inertia";
    case SimFault::kContactsFull:
      return "contacts_full";
    case SimFault::kConstraintsFull:
      return "constraints_full";
    case SimFault::kMujocoError:
      return "mujoco_error";
    case SimFault::kCount:
      break;
  }
  return "?";
}

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_mujoco_error;
    mju_user_warning = quiet_warning;
  });
}

bool guarded(void (*fn)(const mjModel*, mjData*), const mjModel* m, mjData* d) {
  std::jmp_buf here;
  std::jmp_buf* const outer = t_on_error;
  t_on_error = &here;
  if (setjmp(here) == 0) {
    fn(m, d);
    t_on_error = outer;
    return true;
  }
  t_on_error = outer;
  return false;
}

void clear_warnings(mjData* d) {
  for (int w = 0; w < mjNWARNING; ++w) d->warning[w].number = 0;
}

std::optional<SimFault> step_fault(const mjModel* m, const mjData* d, bool completed) {
  if (!completed) return SimFault::kMujocoError;
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) return SimFault::kNonFiniteState;
  for (int i = 0; i < m->nv; ++i)
    if (!std::isfinite(d->qvel[i])) return SimFault::kNonFiniteState;
  const auto raised = [&](int w) { return d->warning[w].number > 0; };
  if (raised(mjWARN_BADQPOS) || raised(mjWARN_BADQVEL) || raised(mjWARN_BADQACC) || raised(mjWARN_BADCTRL))
    return SimFault::kBadState;
  if (raised(mjWARN_INERTIA)) return SimFault::kSingularInertia;
  if (raised(mjWARN_CONTACTFULL)) return SimFault::kContactsFull;
  if (raised(mjWARN_CNSTRFULL)) return SimFault::kConstraintsFull;
  return std::nullopt;
}

}  // namespace ftquad
