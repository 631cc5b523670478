#pragma once
// A trained policy as the episode runner's actor (env/episodes.h): its deterministic
// actions, after a check that it fits the env it acts in.
#include "ftquad/env/episodes.h"
#include "ftquad/rl/checkpoint/checkpoint.h"
#include "ftquad/rl/runner/latents.h"

namespace ftquad::rl {

// Acts as `policy.student` says: on z_hat (the student's adaptor) or on the teacher's z.
// Throws InputError when the policy's inputs do not match what the env gives.
Actor policy_actor(const LoadedPolicy& policy);

// The student's latents (latents.h) of a file with both mu and phi: a [JT] or [SS] training
// checkpoint. InputError for any other.
LatentProbe latent_probe(const LoadedPolicy& policy);

// The student with its failure detection taken from the truth: before the failure pi acts
// on z_hat, from it on z_hat + (1 - s) u, z_hat with its coordinate along the failed joint's
// direction set to the teacher's (latents.h). What it gains over the student is what late or
// missed detection costs. Needs what latent_probe needs.
Actor true_failure_actor(const LoadedPolicy& policy);

}  // namespace ftquad::rl
