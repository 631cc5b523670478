#pragma once
// The failure model (paper, section II-A). Per env and episode: failure time
// T_f ~ U(T_min, T_max), joint J_f ~ U{1..12}, tolerance theta_tol ~ N(0, theta_max^2).
// At T_f a locked joint's current angle becomes the centre theta_bar and its range is
// overwritten with [theta_bar - |theta_tol|, theta_bar + |theta_tol|]; its motor keeps
// applying torque. Beyond the paper: free-swinging joints (motor torque zero, range
// unchanged), softlocks (the paper's physical-test strategy: the controller clamps the
// joint's PD target into the failure range; the joint itself stays free), several joints at
// once, and explicit schedules for tests and evaluation.
#include <array>
#include <string>
#include <vector>

#include "ftquad/common/config.h"
#include "ftquad/common/rng.h"
#include "ftquad/robot/robot.h"

namespace ftquad {

enum class FailureKind { kLock, kFreeSwing, kSoftLock };
const char* failure_kind_name(FailureKind kind);  // "lock", "free_swing", "softlock"
FailureKind parse_failure_kind(const std::string& name);

enum class Placement { kAny, kSameLeg, kAcrossLegs };

struct FailureEvent {
  int joint = 0;  // 0-based index in the robot's joint order (the flag shows joint + 1)
  FailureKind kind = FailureKind::kLock;
  double time = 0;       // s into the episode
  double tolerance = 0;  // theta_tol, rad (its magnitude sets the half-width of the range)
};

struct FailureSpec {
  bool enabled{};                 // FailureEnv (true) or BaseEnv (false): random failures each episode
  double time_min{}, time_max{};  // T_f range, s
  double theta_max{};             // std of theta_tol, rad
  int count{};                    // joints failing together
  Placement placement{};
  double free_swing_probability{};      // chance that a sampled failure swings free instead of locking
  double softlock_probability{};        // chance that a sampled lock is a softlock (0: the paper's hardlocks)
  std::array<double, 2> lock_solref{};  // stiffer limit for a locked joint (MuJoCo's default is soft)
  std::array<double, 5> lock_solimp{};
  std::vector<FailureEvent> schedule;  // when non-empty, used every episode instead of sampling

  static FailureSpec from_config(const Config& cfg, const RobotSpec& robot);
};

// The failures of one env in the current episode.
struct FailureState {
  static constexpr int kMax = kNumJoints;
  std::array<FailureEvent, kMax> events{};
  std::array<bool, kMax> active{};
  std::array<double, kMax> center{};  // theta_bar, set when the event fires
  int count = 0;
  int flag = 0;  // f_t: 0 until the first failure fires, then its J_f (1-based)

  void clear() { *this = FailureState(); }
  // Fires the events whose time has come; `q` holds the current joint angles.
  void update(double t, const double* q);
  bool free_swinging(int joint) const;
  // When the first of the events fires or fired (s; -1: there are none).
  double first_time() const;
  // The PD target of `joint` after any active softlock clamped it into its failure range.
  double softlock_target(int joint, double target) const;
};

// Distinct joints for `count` failures, drawn uniformly under the placement rule.
std::vector<int> draw_failure_joints(Placement placement, int count, Rng& rng);
// The most joints `placement` allows to fail together (same_leg 3, across_legs 4, any 12).
int max_failure_count(Placement placement);
Placement parse_placement(const std::string& name);  // any, same_leg, across_legs

// "JOINT@TIME[:TOL]" (TOL only for locks and softlocks), as given to the command-line
// option `flag`; throws InputError naming the flag and the text.
FailureEvent parse_failure_event(const std::string& flag, const std::string& text, FailureKind kind,
                                 const RobotSpec& robot);

// Draws this episode's failures (the schedule if one is given; none when disabled).
void sample_failures(const FailureSpec& spec, Rng& rng, FailureState& state);

}  // namespace ftquad
