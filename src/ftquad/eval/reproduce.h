#pragma once
// `ftquad reproduce`: trains every variant the paper compares ([T] at B and B/2, [JT] CNN
// and TCN at B, [SS] CNN and TCN at B/2+B/2 and B+B, on BaseEnv and FailureEnv; [JT] CNN
// under both alpha ramps), evaluates them all on paired seeds, draws gait diagrams and
// writes the report. A stage is done when its outputs are there; a second call skips done
// stages and resumes a stopped training run from its newest checkpoint.
//
// [T] B and [JT] CNN (both ramps) are trained once per seed of `seeds`
// (runs/<agent>_seed<k>/ for those other than `seed`): Table I's cells over seeds, and
// Table II's intervals over seeds for the [JT] CNN of the preset's ramp. In FailureEnv,
// [T] and [JT] CNN are also trained to 4B with every seed, with returns at B/2, B, 2B and
// 4B: the report's ratio against the budget. Last, the student's gap study (docs/results/gap.md):
// the split's evaluations, the blind teacher, the teacher-rollout [SS] and the field's gap
// closers (FailureEnv, every seed), in study "gap".
//
// Folder: runs/<agent>/ (run folders, large), results/<agent>.<protocol>.json, gait/*.svg,
// curves/<agent>.jsonl (what the report draws of each run), teachers/<agent>.pt (the [T]
// checkpoints [SS] distils), budget/<agent>_at_<frames>M.pt (the series' checkpoints on the
// way, which only their evaluations read), report.html, report.md. All but runs/ and
// budget/ is small: a copy of it in a fresh folder resumes the reproduction where it was,
// less the run in progress.
#include <atomic>
#include <string>
#include <vector>

namespace ftquad::eval {

struct Scale {
  std::string name;
  double budget = 0;              // B, frames
  std::string presets;            // folder of the training presets, under configs/
  std::vector<std::string> sets;  // key=value overrides for every run
  int instances = 0;              // evaluation episodes per terrain
  double after = 20;              // S, s
};
const Scale& scale_named(const std::string& name);  // tiny | small | paper; InputError otherwise

struct ReproduceOptions {
  std::string scale = "small", out;
  int threads = 0;  // 0: every core
  unsigned long seed = 1;
  std::vector<unsigned long> seeds = {1, 2, 3};  // training seeds of [T] B and [JT] CNN
};

// "1,2,3" -> {1, 2, 3}; InputError naming --seeds when empty or not a list of numbers.
std::vector<unsigned long> parse_seeds(const std::string& text);

// Returns false when `stop` ended it early (everything finished so far is kept).
bool reproduce(const ReproduceOptions& o, const std::atomic<bool>& stop);

}  // namespace ftquad::eval
