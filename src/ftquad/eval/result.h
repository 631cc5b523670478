#pragma once
// The schema of the protocol result files (`ftquad eval --protocol ... --json`): the fields
// every result opens with, written by eval/protocols.cpp and read by the report
// (eval/report_*.cpp) through these structs. The figures under them are survival_summary's
// (eval/survival.h) and the return rows of run_protocol.
//
// Version 2 (this one) writes "version" and the agent's budget as frame counts. A file
// without "version" is version 1, whose agent's "frames" was text ("4M", "2M+2M").
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "ftquad/eval/protocol_kind.h"
#include "ftquad/robot/robot.h"

namespace ftquad::eval {

constexpr int kResultVersion = 2;

// The agent a result measured: how it was trained and what it is.
struct AgentInfo {
  std::string checkpoint;
  std::string policy;       // teacher | student | standing
  std::string method;       // train.method (teacher | jt | ss), or standing
  std::string adaptor;      // cnn | tcn, for a student ("" else)
  std::string trained_env;  // base | failure
  std::vector<std::string> trained_terrains;
  long train_seed = 0;
  std::string jt_ramp;         // [JT]'s train.jt.ramp ("" else)
  double jt_return_share = 0;  // [JT]'s train.jt.criterion.return_share (0: none)
  int64_t frames = 0;          // the budget: train.frames, or [SS]'s phase 1
  int64_t phase2_frames = 0;   // [SS]'s phase 2 (0 else)
  // Frames the evaluated checkpoint had trained (0: unknown, a policy.pt): below the budget
  // for a checkpoint taken on the way (the report's series against B).
  int64_t trained_frames = 0;
  std::string trained_mujoco = "";  // the MuJoCo it trained under ("": the standing controller)

  std::string budget_text() const;  // "4M", "2M+2M" ([SS]), "0" (standing)
  nlohmann::json to_json() const;
  // Fields a file lacks keep their defaults; one of the wrong type throws InputError.
  static AgentInfo from_json(const nlohmann::json& j, int version);
};

// The fields before the figures.
struct ResultHeader {
  int version = kResultVersion;
  Protocol protocol = Protocol::kSurvival;
  std::string label;
  AgentInfo agent;
  unsigned long seed = 0;
  long terrain_seed = 0, trained_terrain_seed = 0;
  int instances = 0;
  std::string study;  // "" (not written): the paper's tables; "budget": the series against B
  // The MuJoCo that ran the evaluation; a file without it came from 2.2.2 (robot.h).
  std::string mujoco = kMujocoUnrecorded;

  nlohmann::json to_json() const;
  static ResultHeader from_json(const nlohmann::json& j);
};

// A result's version: 1 without the field; InputError if it is not a whole number from 1
// to kResultVersion (a newer file needs a newer ftquad).
int result_version(const nlohmann::json& j);

}  // namespace ftquad::eval
