#pragma once
// LibTorch's own profiler around a piece of work, summed per operator: self time (the
// operator's time less the operators it called), calls, share of the total. For `bench
// learn --profile`, to see which operators a training iteration spends its time in.
#include <nlohmann/json.hpp>

#include <functional>

namespace ftquad::cli {

// Runs `work` with the profiler on and returns {"ops": the `top` operators by self time,
// [{"op", "self_s", "calls", "share"}, ...] and an "other" row, "op_total_s": the time
// inside LibTorch operators (the rest of the wall time is the env and plain C++)}.
nlohmann::json profile_ops(const std::function<void()>& work, int top = 12);

}  // namespace ftquad::cli
