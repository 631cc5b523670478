#pragma once
// The paper's section III experiments as evaluation protocols on paired seeds:
//   survival   (Table II): one joint fails at a random time; velocity before and after,
//              survival and walking survival (eval/survival.h) as % of the window S.
//   return     (Table I): mean episode return in BaseEnv or FailureEnv, beside the return
//              of the teacher stored in the same checkpoint (the report's Table I divides
//              by the independent [T] teacher of the same env instead).
//   multi:     K joints fail at once, on one leg or across legs; survival and heading drift.
//   lock_modes (Table III in simulation): softlock (the PD target clamped into the failure
//              range) and hardlock (the joint's range, as in training) per joint type.
//   tracking:  a policy trained with task.commands: a grid of commands, one per robot, held
//              for the episode; mean |error| of vx, vy and the yaw rate before and after
//              one failure (--env failure) or over --after seconds without (--env base).
//   latent:    the survival protocol's episodes with a student's z_hat read against its
//              teacher's z: the error per latent dimension and the failure-detection latency
//              (eval/latent_study.h).
// With task.commands on, survival, multi and lock_modes ask every robot to walk forward at
// reward.target_velocity holding its initial heading (the yaw rate from the heading error).
// Everything random (spawn tiles, failures through the env's sampler, randomised dynamics)
// follows from the seed alone, and the terrain from the evaluation's terrain seed, so every
// agent meets the same episodes. The tiles are laid out as lanes (terrain/terrain.h): a
// robot that walks on leaves its level only by turning off its lane.
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/eval/agent.h"
#include "ftquad/eval/protocol_kind.h"
#include "ftquad/eval/result.h"
#include "ftquad/eval/survival.h"

namespace ftquad::eval {

struct ProtocolOptions {
  Protocol protocol = Protocol::kSurvival;
  std::vector<std::string> terrains;  // empty: the protocol's default
  int instances = 1500;               // per terrain (and, for lock_modes, per row)
  SurvivalRule survival;              // S (the window after the failure) and the stall rule
  unsigned long seed = 1;
  long terrain_seed = -1;  // the evaluation terrain's seed (-1: kHeldOutTerrainSeed)
  int threads = 1;
  std::string env = "failure";            // return and tracking: base | failure
  int joints = 2;                         // multi: K
  std::string placement = "across_legs";  // multi: same_leg | across_legs
  std::string label;                      // the agent's name in reports ("": from its config)
  // Evaluation lanes of this many tiles (terrain.lane_tiles); -1: long enough that a robot
  // walking kLaneSpeed from its spawn to the episode's last moment stays on its level, and
  // wide enough (terrain.lane_width) for it to drift kLaneDriftDeg off its heading.
  int lane_tiles = -1;
  std::string study;  // "": the paper's tables; "budget": the report's series against B
};

constexpr double kLaneSpeed = 1.0;      // m/s, twice the target velocity
constexpr double kLaneDriftDeg = 30.0;  // the agents' heading drifts 24-60 degrees in 20 s

// The default evaluation terrain seed: no preset trains on it (they use terrain.seed 1).
constexpr long kHeldOutTerrainSeed = 1001;

std::vector<std::string> default_terrains(Protocol protocol);

// Runs the protocol for `agent` in the env of `env_cfg` (its failure settings give the
// failure distributions; terrain types come from the options). Throws InputError on bad
// options. `stats` (optional) receives the env steps and time taken; `observe` sees every
// control step of every batch.
nlohmann::json run_protocol(const EvaluatedAgent& agent, const std::string& checkpoint, const Config& env_cfg,
                            const ProtocolOptions& o, EpisodeRunStats* stats = nullptr,
                            const StepObserver& observe = {});

}  // namespace ftquad::eval
