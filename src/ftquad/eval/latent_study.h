#pragma once
// The latent protocol: how a student's estimate follows its teacher's latent (docs/results/gap.md).
// On the survival protocol's episodes (one joint fails at a random time) the student acts
// (on its own z_hat, whatever the agent's actor) while its latents are read each control step (rl/runner/latents.h),
// and per terrain it gives the squared error (z - z_hat)^2 of each latent dimension before and after the failure, and
// the failure-detection latency: the time from the failure until z_hat's coordinate along the failed joint's direction
// reaches one half (it has closed half the distance from holding no failure to holding the failure as the teacher does)
// and stays there for kDetectionHeld, within kTraceAfter, with its quartiles per terrain and per joint; a robot not
// detected so (it fell, or s stayed low) counts beyond every finite latency. The same detection in the second before
// the failure is a false alarm. Also that coordinate's quartiles over the robots from 1 s before to 3 s after the
// failure, one robot's z and z_hat there, and each robot's latency and failed joint (per_robot).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "ftquad/env/episodes.h"
#include "ftquad/eval/agent.h"

namespace ftquad::eval {

constexpr double kDetectedAt = 0.5;                      // the coordinate that counts as detected
constexpr double kDetectionHeld = 0.2;                   // s, held so long
constexpr double kTraceBefore = 1.0, kTraceAfter = 3.0;  // s around the failure

// `setups`: `instances` episodes of each of `terrains` in turn, each with one failure.
// Throws InputError for an agent without latents.
nlohmann::json latent_study(const EvaluatedAgent& agent, const EnvSpec& spec, const std::vector<EpisodeSetup>& setups,
                            const std::vector<std::string>& terrains, int instances, int threads, unsigned long seed,
                            EpisodeRunStats* stats, const StepObserver& observe);

}  // namespace ftquad::eval
