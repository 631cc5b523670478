#pragma once
// The adaptor between rl's policies and eval's agents: the one part of eval that sees
// LibTorch (load_agent in eval/agent.h is defined here too).
#include "ftquad/eval/agent.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace ftquad::eval {

// `policy` as eval's agent: it acts as policy.student says; a student with its teacher
// loaded has that teacher beside it.
EvaluatedAgent agent_of(const rl::LoadedPolicy& policy);

}  // namespace ftquad::eval
