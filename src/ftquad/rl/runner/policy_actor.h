#pragma once
// A trained policy as the episode runner's actor (env/episodes.h): its deterministic
// actions, after a check that it fits the env it acts in.
#include "ftquad/env/episodes.h"
#include "ftquad/rl/checkpoint/checkpoint.h"

namespace ftquad::rl {

// Acts as `policy.student` says: on z_hat (the student's adaptor) or on the teacher's z.
// Throws InputError when the policy's inputs do not match what the env gives.
Actor policy_actor(const LoadedPolicy& policy);

}  // namespace ftquad::rl
