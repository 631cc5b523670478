#pragma once
// `ftquad reproduce`'s runner: the stages of its list (reproduce.cpp) in order, each skipped
// when its outputs are there, with the ETA of the whole reproduction from the stages' costs.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ftquad::eval {

struct Stage {
  std::string what;
  std::vector<std::string> outputs;  // under the folder; all there: the stage is done
  double cost;                       // relative work, for the ETA
  std::function<bool()> run;         // false: stopped before the end
};

// Runs the stages that are not done, in order, in the reproduction's folder `out`; false
// when one stopped before its end.
bool run_stages(const std::vector<Stage>& stages, const std::filesystem::path& out);

}  // namespace ftquad::eval
